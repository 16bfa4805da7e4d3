// Whether a LOCALIZATION session's camera can use a visual map stored in
// map-service. The stored keypoints are raw pixels and the ORB descriptors
// were extracted at the mapping camera's resolution, so they only mean
// something with that camera's intrinsics: the session's camera must have
// the same image size and (within small tolerances) the same focal lengths,
// principal point and distortion as every stored visual keyframe.
//
// Scaled intrinsics are NOT accepted: a 320×240 camera whose intrinsics are
// exactly half those of a 640×480 mapping camera sees the same rays, but its
// keypoints would be detected on other pyramid levels and its descriptors
// computed over patches of another size, so matching against the stored
// descriptors degrades; the check says so and asks for the mapping
// resolution (or a new map).
//
// The camera id (Keyframe.camera_id, CameraDescription.camera_id) is
// compared only when the session sets one: by default it is
// "<robot_id>/camera", and another robot of the same model may use the map.
//
// Pure functions, no gRPC; thread-compatible.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "libs/common/sensor_types.h"

namespace signmap::slam_service {

// The camera of a group of stored visual keyframes (MapClient collects one
// per distinct camera id + intrinsics).
struct StoredCamera {
  std::string camera_id;          // Keyframe.camera_id; empty = unknown
  bool intrinsics_known = false;  // false: stored without KeyframeCamera
  CameraIntrinsics intrinsics;    // valid when intrinsics_known
  int64_t first_keyframe_id = 0;  // smallest keyframe id with this camera
  int64_t keyframes = 0;          // visual keyframes with this camera
};

// How far a session's intrinsics may be from the stored ones and still
// match (a recalibration of the same camera moves them a little). At
// 640 px, a 0.1 % focal-length difference moves an image-edge keypoint by
// ~0.3 px, below the ~1 px precision of an octave-0 ORB keypoint.
struct CameraMatchTolerance {
  double focal_relative = 1e-3;  // |Δf| / f for fx and fy
  double principal_px = 0.5;     // |Δc| for cx and cy [px]
  double distortion = 1e-3;      // |Δk| for each plumb_bob coefficient
};

// OK when `session` (and `session_camera_id` if non-empty) matches every
// entry of `stored`; an empty `stored` is OK (no visual map: the caller
// refuses that separately). Otherwise FAILED_PRECONDITION
// "session.camera: …" (or "session.camera.camera_id: …") naming the map,
// the first differing keyframe and what differs, e.g.
// "session.camera: does not match the camera of the visual map stored in
// maps/hotel5 (keyframe 3 onwards, camera 'robot-a/camera'): fx_px 600 vs
// stored 525 …".
absl::Status CheckCameraMatchesStoredMap(const CameraIntrinsics& session,
                                         const std::string& session_camera_id,
                                         const std::string& map_id,
                                         const std::vector<StoredCamera>& stored,
                                         const CameraMatchTolerance& tolerance = {});

}  // namespace signmap::slam_service
