#include "libs/vslam/map_io.h"

#include <unordered_set>
#include <utility>

#include "absl/strings/str_cat.h"

namespace signmap::vslam {

MapData ExportMapData(const Map& map) {
  MapData data;
  data.keyframes.reserve(map.num_keyframes());
  for (const auto& [id, kf] : map.keyframes()) {
    StoredKeyFrame s;
    s.id = id;
    s.stamp_s = kf.stamp_s;
    s.T_cw = kf.T_cw;
    s.keypoints = kf.keypoints;
    s.descriptors = kf.descriptors.clone();
    s.map_points = kf.map_points;
    s.odometry = kf.odometry;
    data.keyframes.push_back(std::move(s));
  }
  data.points.reserve(map.num_points());
  for (const auto& [id, p] : map.points()) {
    data.points.push_back({id, p.p_w, p.descriptor.clone()});
  }
  return data;
}

absl::StatusOr<std::unique_ptr<Map>> BuildMap(const PinholeCamera& camera, const MapData& data) {
  auto map = std::make_unique<Map>();
  for (size_t i = 0; i < data.points.size(); ++i) {
    const StoredMapPoint& s = data.points[i];
    MapPoint p;
    p.id = s.id;
    p.p_w = s.p_w;
    p.descriptor = s.descriptor;
    if (absl::Status st = map->InsertMapPoint(std::move(p)); !st.ok())
      return absl::Status(st.code(), absl::StrCat("points[", i, "]: ", st.message()));
  }
  for (size_t i = 0; i < data.keyframes.size(); ++i) {
    const StoredKeyFrame& s = data.keyframes[i];
    const std::string where = absl::StrCat("keyframes[", i, "]");
    const size_t n = s.keypoints.size();
    if (static_cast<size_t>(s.descriptors.rows) != n || s.map_points.size() != n)
      return absl::InvalidArgumentError(
          absl::StrCat(where, ".descriptors / map_points: ", s.descriptors.rows, " rows and ",
                       s.map_points.size(), " associations for ", n, " keypoints"));
    KeyFrame kf;
    kf.id = s.id;
    kf.frame_index = -1;
    kf.stamp_s = s.stamp_s;
    kf.T_cw = s.T_cw;
    kf.keypoints = s.keypoints;
    std::vector<cv::Point2f> raw;
    raw.reserve(n);
    for (const cv::KeyPoint& k : s.keypoints) raw.push_back(k.pt);
    kf.uv = camera.Undistort(raw);
    kf.descriptors = s.descriptors;
    kf.map_points.assign(n, -1);
    kf.odometry = s.odometry;
    for (const cv::KeyPoint& k : s.keypoints) {
      if (k.octave < 0 || k.octave >= kf.pyramid.num_levels)
        return absl::InvalidArgumentError(
            absl::StrCat(where, ".keypoints: octave ", k.octave, " outside the pyramid"));
    }
    if (absl::Status st = map->InsertKeyFrame(std::move(kf)); !st.ok())
      return absl::Status(st.code(), absl::StrCat(where, ": ", st.message()));
    for (size_t k = 0; k < n; ++k) {
      const int64_t pid = s.map_points[k];
      if (pid < 0) continue;
      if (map->point(pid) == nullptr)
        return absl::InvalidArgumentError(
            absl::StrCat(where, ".map_points[", k, "]: unknown point ", pid));
      map->AddObservation(pid, s.id, static_cast<int>(k));
    }
  }
  // Points nobody observes carry no information for tracking: dropped.
  std::vector<int64_t> orphans;
  for (const auto& [id, p] : map->points())
    if (p.observations.empty()) orphans.push_back(id);
  for (int64_t id : orphans) map->ErasePoint(id);
  for (auto& [id, p] : map->mutable_points()) {
    const cv::Mat stored = p.descriptor.clone();
    p.first_keyframe = p.observations.begin()->first;
    map->UpdatePoint(id);
    p.descriptor = stored;
  }
  return map;
}

}  // namespace signmap::vslam
