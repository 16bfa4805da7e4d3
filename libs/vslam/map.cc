#include "libs/vslam/map.h"

#include <algorithm>
#include <unordered_map>

#include "absl/strings/str_cat.h"

namespace signmap::vslam {

int KeyFrame::NumTrackedPoints(int min_observations) const {
  int n = 0;
  for (int64_t id : map_points) {
    if (id < 0 || map == nullptr) continue;
    const MapPoint* p = map->point(id);
    if (p != nullptr && static_cast<int>(p->observations.size()) >= min_observations) ++n;
  }
  return n;
}

KeyFrame& Map::AddKeyFrame(const Frame& frame, const Pose2D& odometry) {
  KeyFrame kf;
  kf.id = next_keyframe_id_++;
  kf.frame_index = frame.index;
  kf.stamp_s = frame.stamp_s;
  kf.T_cw = frame.T_cw;
  kf.keypoints = frame.keypoints;
  kf.uv = frame.uv;
  kf.descriptors = frame.descriptors.clone();
  kf.pyramid = frame.pyramid;
  kf.map_points.assign(frame.keypoints.size(), -1);
  kf.odometry = odometry;
  kf.bow = frame.bow;
  kf.bow_features = frame.bow_features;
  kf.map = this;
  return keyframes_.emplace(kf.id, std::move(kf)).first->second;
}

MapPoint& Map::AddMapPoint(const Eigen::Vector3d& p_w, const cv::Mat& descriptor,
                           int64_t first_keyframe) {
  MapPoint p;
  p.id = next_point_id_++;
  p.p_w = p_w;
  p.descriptor = descriptor.clone();
  p.first_keyframe = first_keyframe;
  return points_.emplace(p.id, std::move(p)).first->second;
}

void Map::AddObservation(int64_t point_id, int64_t keyframe_id, int keypoint_index) {
  MapPoint* p = point(point_id);
  KeyFrame* kf = keyframe(keyframe_id);
  if (p == nullptr || kf == nullptr || keypoint_index < 0 ||
      keypoint_index >= static_cast<int>(kf->map_points.size()))
    return;
  const int64_t old = kf->map_points[keypoint_index];
  if (old >= 0 && old != point_id) {
    MapPoint* o = point(old);
    if (o != nullptr) o->observations.erase(keyframe_id);
  }
  auto it = p->observations.find(keyframe_id);
  if (it != p->observations.end() && it->second != keypoint_index)
    kf->map_points[it->second] = -1;
  p->observations[keyframe_id] = keypoint_index;
  kf->map_points[keypoint_index] = point_id;
}

void Map::EraseObservation(int64_t point_id, int64_t keyframe_id) {
  MapPoint* p = point(point_id);
  if (p == nullptr) return;
  auto it = p->observations.find(keyframe_id);
  if (it != p->observations.end()) {
    KeyFrame* kf = keyframe(keyframe_id);
    if (kf != nullptr && kf->map_points[it->second] == point_id) kf->map_points[it->second] = -1;
    p->observations.erase(it);
  }
  if (p->observations.empty()) ErasePoint(point_id);
}

void Map::ErasePoint(int64_t point_id) {
  MapPoint* p = point(point_id);
  if (p == nullptr) return;
  for (const auto& [kf_id, idx] : p->observations) {
    KeyFrame* kf = keyframe(kf_id);
    if (kf != nullptr && kf->map_points[idx] == point_id) kf->map_points[idx] = -1;
  }
  points_.erase(point_id);
}

void Map::UpdatePoint(int64_t point_id) {
  MapPoint* p = point(point_id);
  if (p == nullptr || p->observations.empty()) return;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::vector<const uint8_t*> descs;
  const KeyFrame* ref = keyframe(p->observations.begin()->first);
  int ref_idx = p->observations.begin()->second;
  for (const auto& [kf_id, idx] : p->observations) {
    const KeyFrame* kf = keyframe(kf_id);
    if (kf == nullptr) continue;
    normal += (p->p_w - kf->CameraCentre()).normalized();
    descs.push_back(kf->descriptors.ptr<uint8_t>(idx));
    if (kf_id == p->first_keyframe) {
      ref = kf;
      ref_idx = idx;
    }
  }
  if (normal.norm() > 0) p->normal = normal.normalized();
  if (ref != nullptr) {
    const double dist = (p->p_w - ref->CameraCentre()).norm();
    const int level = ref->keypoints[ref_idx].octave;
    const double level_scale = ref->pyramid.Scale(level);
    p->max_distance_m = dist * level_scale;
    p->min_distance_m = p->max_distance_m / ref->pyramid.Scale(ref->pyramid.num_levels - 1);
  }
  if (descs.size() < 2) {
    if (!descs.empty()) p->descriptor = cv::Mat(1, 32, CV_8UC1, const_cast<uint8_t*>(descs[0])).clone();
    return;
  }
  // The descriptor with the least median distance to the others (ORB-SLAM).
  const size_t n = descs.size();
  int best = 0, best_median = 1 << 30;
  std::vector<int> row(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) row[j] = DescriptorDistance(descs[i], descs[j]);
    std::nth_element(row.begin(), row.begin() + (n - 1) / 2, row.end());
    const int median = row[(n - 1) / 2];
    if (median < best_median) {
      best_median = median;
      best = static_cast<int>(i);
    }
  }
  p->descriptor = cv::Mat(1, 32, CV_8UC1, const_cast<uint8_t*>(descs[best])).clone();
}

MapPoint* Map::point(int64_t id) {
  auto it = points_.find(id);
  return it == points_.end() ? nullptr : &it->second;
}
const MapPoint* Map::point(int64_t id) const {
  auto it = points_.find(id);
  return it == points_.end() ? nullptr : &it->second;
}
KeyFrame* Map::keyframe(int64_t id) {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : &it->second;
}
const KeyFrame* Map::keyframe(int64_t id) const {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : &it->second;
}

std::vector<std::pair<int64_t, int>> Map::Covisible(int64_t keyframe_id, size_t max_count,
                                                    int min_weight) const {
  std::vector<std::pair<int64_t, int>> out;
  const KeyFrame* kf = keyframe(keyframe_id);
  if (kf == nullptr) return out;
  std::unordered_map<int64_t, int> weights;
  for (int64_t pid : kf->map_points) {
    if (pid < 0) continue;
    const MapPoint* p = point(pid);
    if (p == nullptr) continue;
    for (const auto& obs : p->observations) {
      if (obs.first != keyframe_id) ++weights[obs.first];
    }
  }
  for (const auto& [id, w] : weights) {
    if (w >= min_weight) out.emplace_back(id, w);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first > b.first;
  });
  if (max_count > 0 && out.size() > max_count) out.resize(max_count);
  return out;
}

void Map::CopyFrom(const Map& other) {
  if (&other == this) return;
  keyframes_ = other.keyframes_;
  points_ = other.points_;
  for (auto& [id, kf] : keyframes_) {
    kf.descriptors = kf.descriptors.clone();
    kf.map = this;
  }
  for (auto& [id, p] : points_) p.descriptor = p.descriptor.clone();
  next_keyframe_id_ = other.next_keyframe_id_;
  next_point_id_ = other.next_point_id_;
}

absl::Status Map::InsertKeyFrame(KeyFrame keyframe) {
  const std::string where = absl::StrCat("keyframe ", keyframe.id);
  if (keyframe.id < 0) return absl::InvalidArgumentError(absl::StrCat(where, ": id must be >= 0"));
  if (keyframes_.count(keyframe.id))
    return absl::AlreadyExistsError(absl::StrCat(where, ": id already in the map"));
  const size_t n = keyframe.keypoints.size();
  if (keyframe.uv.size() != n || static_cast<size_t>(keyframe.descriptors.rows) != n ||
      keyframe.map_points.size() != n)
    return absl::InvalidArgumentError(absl::StrCat(
        where, ": keypoints (", n, "), uv (", keyframe.uv.size(), "), descriptors rows (",
        keyframe.descriptors.rows, ") and map_points (", keyframe.map_points.size(),
        ") must have the same size"));
  if (n > 0 && (keyframe.descriptors.type() != CV_8UC1 || keyframe.descriptors.cols != 32))
    return absl::InvalidArgumentError(absl::StrCat(where, ": descriptors must be CV_8UC1 x 32"));
  for (int64_t pid : keyframe.map_points)
    if (pid != -1)
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": map_points must be -1 (link with AddObservation)"));
  if (!keyframe.T_cw.matrix().allFinite())
    return absl::InvalidArgumentError(absl::StrCat(where, ": T_cw is not finite"));
  keyframe.descriptors = keyframe.descriptors.clone();
  keyframe.map = this;
  next_keyframe_id_ = std::max(next_keyframe_id_, keyframe.id + 1);
  const int64_t id = keyframe.id;
  keyframes_.emplace(id, std::move(keyframe));
  return absl::OkStatus();
}

absl::Status Map::InsertMapPoint(MapPoint point) {
  const std::string where = absl::StrCat("point ", point.id);
  if (point.id < 0) return absl::InvalidArgumentError(absl::StrCat(where, ": id must be >= 0"));
  if (points_.count(point.id))
    return absl::AlreadyExistsError(absl::StrCat(where, ": id already in the map"));
  if (!point.p_w.allFinite())
    return absl::InvalidArgumentError(absl::StrCat(where, ": p_w is not finite"));
  if (point.descriptor.rows != 1 || point.descriptor.cols != 32 ||
      point.descriptor.type() != CV_8UC1)
    return absl::InvalidArgumentError(absl::StrCat(where, ": descriptor must be 1 x 32 CV_8UC1"));
  point.descriptor = point.descriptor.clone();
  point.observations.clear();
  next_point_id_ = std::max(next_point_id_, point.id + 1);
  const int64_t id = point.id;
  points_.emplace(id, std::move(point));
  return absl::OkStatus();
}

void Map::Clear() {
  keyframes_.clear();
  points_.clear();
}

}  // namespace signmap::vslam
