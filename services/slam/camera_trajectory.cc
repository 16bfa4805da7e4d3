#include "services/slam/camera_trajectory.h"

#include <algorithm>
#include <iterator>

namespace signmap::slam_service {

int64_t KeyframeAnchoredTrajectory::Append(const CameraTrajectoryEntry& reported,
                                           const Eigen::Isometry3d& T_vmap_camera,
                                           int64_t anchor_keyframe, const vslam::Map& map) {
  const int64_t index = size();
  entries_.push_back({reported, -1, Eigen::Isometry3d::Identity(), false});
  if (reported.keyframe) keyframe_entries_.push_back(index);
  if (const vslam::KeyFrame* kf = map.keyframe(anchor_keyframe); kf != nullptr) {
    Attach(index, anchor_keyframe, kf->T_cw * T_vmap_camera, map);
  }
  return index;
}

void KeyframeAnchoredTrajectory::AnchorOnKeyframe(int64_t index, int64_t keyframe_id,
                                                  const vslam::Map& map) {
  if (index < 0 || index >= size() || map.keyframe(keyframe_id) == nullptr) return;
  Detach(index);
  Attach(index, keyframe_id, Eigen::Isometry3d::Identity(), map);
  if (!entries_[index].entry.keyframe) {
    entries_[index].entry.keyframe = true;
    keyframe_entries_.insert(
        std::upper_bound(keyframe_entries_.begin(), keyframe_entries_.end(), index), index);
  }
}

void KeyframeAnchoredTrajectory::Attach(int64_t index, int64_t keyframe_id,
                                        const Eigen::Isometry3d& T_kf_camera,
                                        const vslam::Map& map) {
  Stored& s = entries_[index];
  s.anchor = keyframe_id;
  s.T_kf_camera = T_kf_camera;
  s.frozen = false;
  AnchorInfo& a = anchors_[keyframe_id];
  a.entries.push_back(index);
  a.T_vmap_kf = map.keyframe(keyframe_id)->T_cw.inverse();
  last_anchor_ = keyframe_id;
}

void KeyframeAnchoredTrajectory::Detach(int64_t index) {
  Stored& s = entries_[index];
  if (s.anchor < 0) return;
  auto it = anchors_.find(s.anchor);
  if (it != anchors_.end()) {
    std::vector<int64_t>& v = it->second.entries;
    v.erase(std::remove(v.begin(), v.end(), index), v.end());
    if (v.empty()) anchors_.erase(it);
  }
  s.anchor = -1;
}

void KeyframeAnchoredTrajectory::Sync(const vslam::Map& map, bool map_reset) {
  std::vector<int64_t> gone;
  for (auto& [id, a] : anchors_) {
    const vslam::KeyFrame* kf = map.keyframe(id);
    if (kf == nullptr || map_reset) {
      gone.push_back(id);
    } else {
      a.T_vmap_kf = kf->T_cw.inverse();
    }
  }
  for (int64_t id : gone) {
    AnchorInfo info = std::move(anchors_[id]);
    anchors_.erase(id);
    // The surviving keyframe with the nearest id (the nearest in time), in
    // the same map: none after a reset.
    const vslam::KeyFrame* next = nullptr;
    if (!map_reset && !map.keyframes().empty()) {
      auto after = map.keyframes().lower_bound(id);
      if (after == map.keyframes().end()) {
        next = &std::prev(after)->second;
      } else if (after == map.keyframes().begin()) {
        next = &after->second;
      } else {
        auto before = std::prev(after);
        next = id - before->first <= after->first - id ? &before->second : &after->second;
      }
    }
    for (int64_t index : info.entries) {
      Stored& s = entries_[index];
      const Eigen::Isometry3d T_vmap_camera = info.T_vmap_kf * s.T_kf_camera;
      s.anchor = -1;
      if (next != nullptr) {
        Attach(index, next->id, next->T_cw * T_vmap_camera, map);
      } else {
        // Frozen where it is, in `vmap` (Entry applies T_map_vmap).
        s.T_kf_camera = T_vmap_camera;
        s.frozen = true;
      }
    }
    if (last_anchor_ == id) last_anchor_ = next != nullptr ? next->id : -1;
  }
}

CameraTrajectoryEntry KeyframeAnchoredTrajectory::Entry(int64_t index, const vslam::Map& map,
                                                        const Eigen::Isometry3d& T_map_vmap) const {
  const Stored& s = entries_[index];
  CameraTrajectoryEntry e = s.entry;
  const vslam::KeyFrame* kf = s.anchor >= 0 ? map.keyframe(s.anchor) : nullptr;
  if (kf != nullptr) {
    e.T_map_camera = T_map_vmap * kf->T_cw.inverse() * s.T_kf_camera;
  } else if (s.frozen) {
    e.T_map_camera = T_map_vmap * s.T_kf_camera;  // see Sync
  } else {
    return e;  // never anchored: as reported
  }
  e.T_map_base = e.T_map_camera * T_base_camera_.inverse();
  return e;
}

std::optional<int64_t> KeyframeAnchoredTrajectory::IndexOfStamp(int64_t stamp_ns) const {
  auto it = std::lower_bound(entries_.begin(), entries_.end(), stamp_ns,
                             [](const Stored& s, int64_t t) { return s.entry.stamp_ns < t; });
  if (it == entries_.end() || it->entry.stamp_ns != stamp_ns) return std::nullopt;
  return static_cast<int64_t>(it - entries_.begin());
}

}  // namespace signmap::slam_service
