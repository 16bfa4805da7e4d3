// KeyframeAnchoredTrajectory — the camera trajectory of one session, each
// frame's pose kept relative to a keyframe of the visual map (ORB-SLAM's
// way of writing its trajectory: T_kf_camera with the frame's reference
// keyframe), so that when local bundle adjustment or a loop closure moves
// the keyframes, the past frames move with them.
//
// Frames: the tracker's own frame `vmap` (vslam::Map, keyframe poses
// T_cw = T_camera_vmap); the session's `map` = T_map_vmap · vmap
// (CameraStream). Entries are read in `map`: T_map_camera = T_map_vmap ·
// T_vmap_kf · T_kf_camera, T_map_base = T_map_camera · T_base_camera⁻¹ [m].
//
// Anchors:
//  * a frame that made a keyframe: that keyframe, T_kf_camera = identity
//    (its pose is the keyframe's, as stored in map-service);
//  * a frame tracked OK: the tracker's reference keyframe
//    (vslam::TrackResult::reference_keyframe_id), T_kf_camera from the
//    frame's pose and the keyframe's pose at that moment;
//  * a LOST frame after an initialization: the last anchored frame's
//    keyframe (its pose is the odometry prediction from the previous frame,
//    which was relative to that keyframe);
//  * before the first initialization: none — the pose (the odometry
//    prediction) stays as reported.
// A keyframe that leaves the map (vslam's map never reuses an id): its
// frames are re-anchored on the surviving keyframe with the nearest id at
// their current pose (Sync); after a map reset (vslam::VisualOdometry::
// Reset clears the map) there is none in the same map, and they keep the
// pose they had (frozen, no anchor).
//
// Cost: Sync is O(anchor keyframes) per frame (a map lookup each); a
// re-anchoring O(its frames). Memory ~450 B per frame (three poses).
//
// Not thread-safe: CameraStream serialises the calls.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "libs/vslam/map.h"

namespace signmap::slam_service {

struct CameraTrajectoryEntry {
  int64_t stamp_ns = 0;
  Eigen::Isometry3d T_map_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();
  bool ok = false;        // tracked OK
  bool keyframe = false;  // made a keyframe
};

class KeyframeAnchoredTrajectory {
 public:
  // `T_base_camera`: the camera's mount (base_link → optical frame).
  explicit KeyframeAnchoredTrajectory(const Eigen::Isometry3d& T_base_camera)
      : T_base_camera_(T_base_camera) {}

  // Appends a frame: `reported` as the stream reported it (in `map`),
  // `T_vmap_camera` the same pose in `vmap`, `anchor_keyframe` the vslam id
  // of the keyframe to express it in (-1 = none: the pose stays as
  // reported; an id not in `map` counts as none). Returns its index.
  int64_t Append(const CameraTrajectoryEntry& reported, const Eigen::Isometry3d& T_vmap_camera,
                 int64_t anchor_keyframe, const vslam::Map& map);
  // Anchors entry `index` on keyframe `keyframe_id` (in `map`) with
  // T_kf_camera = identity: the frame that made that keyframe (e.g. the
  // first keyframe of an initialization, made from an earlier frame).
  // Marks the entry as a keyframe. Ignored for a bad index or keyframe.
  void AnchorOnKeyframe(int64_t index, int64_t keyframe_id, const vslam::Map& map);
  // After every tracker call: re-anchors (or, with `map_reset` or when no
  // keyframe is left, freezes) the frames of keyframes that left `map`, and
  // records the anchors' current poses (needed when they leave later).
  void Sync(const vslam::Map& map, bool map_reset);

  // Entry `index` (0 <= index < size()) at the current keyframe poses, in
  // `map` (T_map_vmap · vmap).
  CameraTrajectoryEntry Entry(int64_t index, const vslam::Map& map,
                              const Eigen::Isometry3d& T_map_vmap) const;
  // The entry with this stamp, if any (binary search: stamps increase).
  std::optional<int64_t> IndexOfStamp(int64_t stamp_ns) const;
  // The keyframe the last anchored frame was expressed in (-1 = none).
  int64_t last_anchor_keyframe() const { return last_anchor_; }
  int64_t size() const { return static_cast<int64_t>(entries_.size()); }
  // Indices of the entries that made a keyframe, ascending.
  const std::vector<int64_t>& keyframe_index() const { return keyframe_entries_; }

 private:
  struct Stored {
    CameraTrajectoryEntry entry;  // as reported; for no anchor, the final pose
    int64_t anchor = -1;          // vslam keyframe id; -1 = none
    // With an anchor: T_kf_camera; frozen: T_vmap_camera.
    Eigen::Isometry3d T_kf_camera = Eigen::Isometry3d::Identity();
    bool frozen = false;  // its anchor left the map with no keyframe to move to
  };
  void Attach(int64_t index, int64_t keyframe_id, const Eigen::Isometry3d& T_kf_camera,
              const vslam::Map& map);
  void Detach(int64_t index);

  Eigen::Isometry3d T_base_camera_;
  std::vector<Stored> entries_;
  std::vector<int64_t> keyframe_entries_;
  // Per anchor keyframe: its entries and its last seen pose T_vmap_kf.
  struct AnchorInfo {
    std::vector<int64_t> entries;
    Eigen::Isometry3d T_vmap_kf = Eigen::Isometry3d::Identity();
  };
  std::map<int64_t, AnchorInfo> anchors_;
  int64_t last_anchor_ = -1;
};

}  // namespace signmap::slam_service
