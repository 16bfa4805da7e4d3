#include "services/slam/visual_map_check.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace signmap::slam_service {
namespace {

std::string Size(const CameraIntrinsics& k) { return absl::StrCat(k.width_px, "x", k.height_px); }

// The differences of `s` (session) from `m` (stored map), "" when none.
std::vector<std::string> Differences(const CameraIntrinsics& s, const CameraIntrinsics& m,
                                     const CameraMatchTolerance& tol) {
  std::vector<std::string> out;
  if (s.width_px != m.width_px || s.height_px != m.height_px) {
    std::string d = absl::StrCat("image size ", Size(s), " px vs stored ", Size(m), " px");
    // Say so when the session's camera is the map's camera at another
    // resolution: the user may simply send images of the mapping size.
    const double scale = static_cast<double>(s.width_px) / m.width_px;
    const bool scaled = std::abs(s.height_px - scale * m.height_px) < 1.0 &&
                        std::abs(s.fx - scale * m.fx) <= tol.focal_relative * s.fx &&
                        std::abs(s.fy - scale * m.fy) <= tol.focal_relative * s.fy;
    if (scaled) {
      absl::StrAppend(&d, " (the stored intrinsics scaled by ", scale,
                      " would fit, but a visual map is only usable at the resolution it was "
                      "mapped at: send ",
                      Size(m), " images, or map again at this resolution)");
    }
    out.push_back(d);
  }
  auto focal = [&](const char* name, double a, double b) {
    if (!(std::abs(a - b) <= tol.focal_relative * std::abs(b))) {
      out.push_back(absl::StrCat(name, " ", a, " vs stored ", b));
    }
  };
  auto principal = [&](const char* name, double a, double b) {
    if (!(std::abs(a - b) <= tol.principal_px)) {
      out.push_back(absl::StrCat(name, " ", a, " vs stored ", b));
    }
  };
  focal("fx_px", s.fx, m.fx);
  focal("fy_px", s.fy, m.fy);
  principal("cx_px", s.cx, m.cx);
  principal("cy_px", s.cy, m.cy);
  const double sd[5] = {s.k1, s.k2, s.p1, s.p2, s.k3};
  const double md[5] = {m.k1, m.k2, m.p1, m.p2, m.k3};
  static const char* const kNames[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) {
    if (!(std::abs(sd[i] - md[i]) <= tol.distortion)) {
      out.push_back(absl::StrCat("distortion ", kNames[i], " ", sd[i], " vs stored ", md[i]));
    }
  }
  return out;
}

}  // namespace

absl::Status CheckCameraMatchesStoredMap(const CameraIntrinsics& session,
                                         const std::string& session_camera_id,
                                         const std::string& map_id,
                                         const std::vector<StoredCamera>& stored,
                                         const CameraMatchTolerance& tolerance) {
  for (const StoredCamera& c : stored) {
    const std::string where =
        absl::StrCat("the visual map stored in maps/", map_id, " (", c.keyframes,
                     " keyframes from keyframe ", c.first_keyframe_id, ", camera '", c.camera_id,
                     "')");
    if (!session_camera_id.empty() && session_camera_id != c.camera_id) {
      return absl::FailedPreconditionError(absl::StrCat(
          "session.camera.camera_id: '", session_camera_id, "' is not the camera of ", where,
          "; leave camera_id empty to compare only the intrinsics"));
    }
    if (!c.intrinsics_known) {
      return absl::FailedPreconditionError(absl::StrCat(
          "session.camera: cannot be checked against ", where,
          ": its keyframes were stored without camera intrinsics (before map-service kept "
          "them); map the area again with a MAPPING session"));
    }
    const std::vector<std::string> diffs = Differences(session, c.intrinsics, tolerance);
    if (!diffs.empty()) {
      return absl::FailedPreconditionError(
          absl::StrCat("session.camera: does not match the camera of ", where, ": ",
                       absl::StrJoin(diffs, "; "),
                       " (keypoints are only meaningful with the mapping camera's intrinsics)"));
    }
  }
  return absl::OkStatus();
}

}  // namespace signmap::slam_service
