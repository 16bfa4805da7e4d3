#include "libs/semantic_map/validation.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"

namespace signmap::semantic_map {
namespace {

absl::Status Invalid(absl::string_view field, absl::string_view problem) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", problem));
}

absl::Status CheckFinite(const std::string& field, double value) {
  return std::isfinite(value) ? absl::OkStatus() : Invalid(field, "not finite");
}

// "<prefix>.x_m" etc. for a point with metre components.
absl::Status CheckPoint(const std::string& prefix, const Eigen::Vector3d& p) {
  RETURN_IF_ERROR(CheckFinite(prefix + ".x_m", p.x()));
  RETURN_IF_ERROR(CheckFinite(prefix + ".y_m", p.y()));
  return CheckFinite(prefix + ".z_m", p.z());
}

absl::Status CheckPose(const std::string& prefix, Pose3D* pose) {
  RETURN_IF_ERROR(CheckPoint(prefix + ".position", pose->position_m));
  Eigen::Quaterniond& q = pose->orientation;
  RETURN_IF_ERROR(CheckFinite(prefix + ".orientation.w", q.w()));
  RETURN_IF_ERROR(CheckFinite(prefix + ".orientation.x", q.x()));
  RETURN_IF_ERROR(CheckFinite(prefix + ".orientation.y", q.y()));
  RETURN_IF_ERROR(CheckFinite(prefix + ".orientation.z", q.z()));
  if (q.norm() < 1e-9) return Invalid(prefix + ".orientation", "zero quaternion");
  q.normalize();
  return absl::OkStatus();
}

absl::Status CheckBatchSize(absl::string_view field, size_t size, int max_batch_size) {
  if (size == 0) return Invalid(field, "empty batch");
  if (size > static_cast<size_t>(max_batch_size)) {
    return Invalid(field, absl::StrCat(size, " items exceed the limit of ", max_batch_size));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateMapId(absl::string_view id, absl::string_view field) {
  if (id.empty()) return Invalid(field, "empty");
  if (id.size() > 63) return Invalid(field, "longer than 63 characters");
  if (!(id[0] >= 'a' && id[0] <= 'z')) return Invalid(field, "must start with a-z");
  for (const char c : id) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) {
      return Invalid(field, "only a-z, 0-9 and '-' are allowed");
    }
  }
  if (id.back() == '-') return Invalid(field, "must not end with '-'");
  return absl::OkStatus();
}

absl::Status ValidateRequestId(absl::string_view request_id) {
  if (request_id.size() > 128) return Invalid("request_id", "longer than 128 characters");
  for (const char c : request_id) {
    if (c < 0x21 || c > 0x7e) return Invalid("request_id", "only printable ASCII is allowed");
  }
  return absl::OkStatus();
}

absl::Status ValidateTextObservations(std::vector<TextObservation>* observations,
                                      int max_batch_size) {
  RETURN_IF_ERROR(CheckBatchSize("observations", observations->size(), max_batch_size));
  for (size_t i = 0; i < observations->size(); ++i) {
    TextObservation& o = (*observations)[i];
    const std::string at = absl::StrCat("observations[", i, "]");
    if (o.text.empty()) return Invalid(at + ".text", "empty");
    if (o.text.size() > 1000) return Invalid(at + ".text", "longer than 1000 bytes");
    if (!(o.confidence >= 0.0 && o.confidence <= 1.0)) {
      return Invalid(at + ".confidence", absl::StrCat("must be in [0, 1], got ", o.confidence));
    }
    RETURN_IF_ERROR(CheckPoint(at + ".position", o.position_m));
    RETURN_IF_ERROR(CheckPose(at + ".camera_pose", &o.camera_pose));
    RETURN_IF_ERROR(CheckFinite(at + ".normal.x", o.normal.x()));
    RETURN_IF_ERROR(CheckFinite(at + ".normal.y", o.normal.y()));
    RETURN_IF_ERROR(CheckFinite(at + ".normal.z", o.normal.z()));
    if (o.normal.norm() > 1e-9) o.normal.normalize();
    if (o.source_keyframe_id < 0) return Invalid(at + ".source_keyframe_id", "negative");
  }
  return absl::OkStatus();
}

namespace {

// One keyframe's features, "<at>.features[j].<field>: …".
absl::Status CheckFeatures(const std::string& at, const std::vector<KeyframeFeature>& features) {
  if (features.size() > kMaxKeyframeFeatures) {
    return Invalid(at + ".features", absl::StrCat(features.size(), " items exceed the limit of ",
                                                  kMaxKeyframeFeatures));
  }
  constexpr double kMaxPx = 1e6;
  for (size_t j = 0; j < features.size(); ++j) {
    const KeyframeFeature& f = features[j];
    const std::string fa = absl::StrCat(at, ".features[", j, "]");
    if (!(std::isfinite(f.x_px) && std::abs(f.x_px) <= kMaxPx)) {
      return Invalid(fa + ".x_px", "must be finite, in [-1e6, 1e6]");
    }
    if (!(std::isfinite(f.y_px) && std::abs(f.y_px) <= kMaxPx)) {
      return Invalid(fa + ".y_px", "must be finite, in [-1e6, 1e6]");
    }
    if (f.octave < 0 || f.octave > 31) {
      return Invalid(fa + ".octave", absl::StrCat("must be in [0, 31], got ", f.octave));
    }
    if (!(std::isfinite(f.size_px) && f.size_px >= 0.0f)) {
      return Invalid(fa + ".size_px", "must be finite and >= 0");
    }
    if (!(f.angle_deg == -1.0f || (f.angle_deg >= 0.0f && f.angle_deg < 360.0f))) {
      return Invalid(fa + ".angle_deg", "must be in [0, 360) or -1");
    }
    if (f.descriptor.size() != kKeyframeDescriptorBytes) {
      return Invalid(fa + ".feature_descriptor",
                     absl::StrCat(f.descriptor.size(), " bytes; must be ",
                                  kKeyframeDescriptorBytes, " (a 256-bit binary descriptor)"));
    }
    if (f.map_point_id < 0) return Invalid(fa + ".map_point_id", "must be >= 0 (0 = none)");
  }
  return absl::OkStatus();
}

// A keyframe's camera intrinsics, "<at>.camera.<field>: …". All zeros =
// unknown (allowed).
absl::Status CheckCamera(const std::string& at, const KeyframeCamera& c) {
  const bool all_zero = c.width_px == 0 && c.height_px == 0 && c.fx_px == 0 && c.fy_px == 0 &&
                        c.cx_px == 0 && c.cy_px == 0 && c.distortion.empty();
  if (all_zero) return absl::OkStatus();
  const std::string ca = at + ".camera";
  constexpr uint32_t kMaxSide = 65536;
  if (c.width_px < 1 || c.width_px > kMaxSide) {
    return Invalid(ca + ".width_px", absl::StrCat("must be in [1, 65536], got ", c.width_px));
  }
  if (c.height_px < 1 || c.height_px > kMaxSide) {
    return Invalid(ca + ".height_px", absl::StrCat("must be in [1, 65536], got ", c.height_px));
  }
  if (!(std::isfinite(c.fx_px) && c.fx_px > 0)) return Invalid(ca + ".fx_px", "must be finite and > 0");
  if (!(std::isfinite(c.fy_px) && c.fy_px > 0)) return Invalid(ca + ".fy_px", "must be finite and > 0");
  if (!std::isfinite(c.cx_px)) return Invalid(ca + ".cx_px", "must be finite");
  if (!std::isfinite(c.cy_px)) return Invalid(ca + ".cy_px", "must be finite");
  if (!c.distortion.empty() && c.distortion.size() != 5) {
    return Invalid(ca + ".distortion",
                   absl::StrCat(c.distortion.size(), " values; must be empty or k1, k2, p1, p2, k3"));
  }
  for (size_t d = 0; d < c.distortion.size(); ++d) {
    if (!std::isfinite(c.distortion[d])) {
      return Invalid(absl::StrCat(ca, ".distortion[", d, "]"), "must be finite");
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateKeyframes(std::vector<Keyframe>* keyframes, int max_batch_size) {
  RETURN_IF_ERROR(CheckBatchSize("keyframes", keyframes->size(), max_batch_size));
  std::set<int64_t> ids;
  for (size_t i = 0; i < keyframes->size(); ++i) {
    Keyframe& k = (*keyframes)[i];
    const std::string at = absl::StrCat("keyframes[", i, "]");
    if (k.id <= 0) return Invalid(at + ".id", "must be > 0");
    if (!ids.insert(k.id).second) return Invalid(at + ".id", absl::StrCat("duplicate id ", k.id));
    RETURN_IF_ERROR(CheckPose(at + ".pose", &k.pose));
    if (!(k.scene_activity >= 0.0 && k.scene_activity <= 1.0)) {
      return Invalid(at + ".scene_activity", "must be in [0, 1]");
    }
    if (k.camera_id.size() > 256) return Invalid(at + ".camera_id", "longer than 256 bytes");
    RETURN_IF_ERROR(CheckFeatures(at, k.features));
    RETURN_IF_ERROR(CheckCamera(at, k.camera));
    std::sort(k.bow_vector.begin(), k.bow_vector.end());
    for (size_t w = 0; w < k.bow_vector.size(); ++w) {
      const std::string word = absl::StrCat(at, ".bow_vector[", w, "]");
      if (!(std::isfinite(k.bow_vector[w].second) && k.bow_vector[w].second >= 0.0)) {
        return Invalid(word + ".weight", "must be finite and >= 0");
      }
      if (w > 0 && k.bow_vector[w].first == k.bow_vector[w - 1].first) {
        return Invalid(word + ".word_id", absl::StrCat("duplicate word ", k.bow_vector[w].first));
      }
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateMapPoints(const std::vector<MapPoint>& points, int max_batch_size) {
  RETURN_IF_ERROR(CheckBatchSize("map_points", points.size(), max_batch_size));
  std::set<int64_t> ids;
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string at = absl::StrCat("map_points[", i, "]");
    if (points[i].id <= 0) return Invalid(at + ".map_point_id", "must be > 0");
    if (!ids.insert(points[i].id).second) return Invalid(at + ".map_point_id", "duplicate id");
    RETURN_IF_ERROR(CheckPoint(at + ".position", points[i].position_m));
    const size_t bytes = points[i].descriptor.size();
    if (bytes != 0 && bytes != kMapPointDescriptorBytes) {
      return Invalid(at + ".feature_descriptor",
                     absl::StrCat(bytes, " bytes; must be empty or ", kMapPointDescriptorBytes,
                                  " (a 256-bit binary descriptor)"));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateOccupancyGrid(const OccupancyGrid& grid, int64_t max_cells) {
  if (grid.width <= 0) return Invalid("grid.width", "must be > 0");
  if (grid.height <= 0) return Invalid("grid.height", "must be > 0");
  const int64_t cells = int64_t{grid.width} * grid.height;
  if (cells > max_cells) {
    return Invalid("grid", absl::StrCat(cells, " cells exceed the limit of ", max_cells));
  }
  if (static_cast<int64_t>(grid.cells.size()) != cells) {
    return Invalid("grid.cells",
                   absl::StrCat("has ", grid.cells.size(), " cells, width × height = ", cells));
  }
  if (!(std::isfinite(grid.resolution_m) && grid.resolution_m > 0.0)) {
    return Invalid("grid.resolution_m", "must be finite and > 0");
  }
  RETURN_IF_ERROR(CheckFinite("grid.origin.x_m", grid.origin.x_m));
  RETURN_IF_ERROR(CheckFinite("grid.origin.y_m", grid.origin.y_m));
  RETURN_IF_ERROR(CheckFinite("grid.origin.yaw_rad", grid.origin.yaw_rad));
  for (size_t i = 0; i < grid.cells.size(); ++i) {
    if (grid.cells[i] < -1 || grid.cells[i] > 100) {
      return Invalid(absl::StrCat("grid.cells[", i, "]"), "must be -1 or in [0, 100]");
    }
  }
  return absl::OkStatus();
}

}  // namespace signmap::semantic_map
