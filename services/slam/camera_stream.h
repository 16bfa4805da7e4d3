// CameraStream — the camera part of one slam-service session, without gRPC:
// the session's camera (intrinsics and mount), a vslam::VisualOdometry fed
// with the stream's frames and the wheel odometry interpolated to their
// stamps (motion prior and metric scale), the anchoring of the visual map in
// the session's map frame, the keyframe ids it shares with the laser
// keyframes, the camera trajectory, place recognition against the tracker's
// keyframe database, and the export of the visual map for map-service.
//
// Frames: VisualOdometry's own frame `vmap` is the odometry frame (odom); it
// is placed in the session's `map` once, at the first camera frame, by the
// laser's T_map_odom of that moment (T_map_vmap, fixed afterwards). Every
// pose this class returns is in `map`: T_map_camera = T_map_vmap ·
// T_vmap_camera, T_map_base = T_map_camera · T_base_camera⁻¹. The camera's
// optical frame is x right, y down, z forward [m].
//
// Keyframe ids: a new visual keyframe gets its id from the session's counter
// (the callback given to Track), so laser and visual keyframes never share
// an id in map-service. Map point ids are assigned at export, counting up
// from the first id given to Create.
//
// Localization (CreateLocalization): the stored visual map (map-service's
// keyframes with features and its points, in `map`) is rebuilt with
// vslam::BuildMap and tracked by a VisualOdometry in localization_only
// mode: `vmap` is then `map` itself (T_map_vmap = identity), the session's
// ids are the stored ids, the odometry only predicts motion between frames
// (its frame is unknown: the first poses come from relocalization), and
// nothing is added to or changed in the map (loop closing is off).
//
// Loop closing (MAPPING, with a vocabulary and
// options.mapping.loop_closing.enabled): when a new keyframe closes a loop,
// the tracker corrects its map (keyframe poses, points) in place; Track
// reports it (CameraOutcome::loop_closure), and Export / RecognizePlace use
// the corrected poses.
//
// Trajectory (camera_trajectory.h): every frame's pose is kept relative to
// a keyframe (the one it made, else the tracker's reference keyframe), so
// TrajectoryEntry returns the past frames where their keyframes are now:
// after local bundle adjustment and after a loop closure. The outcome of
// Track is the pose as estimated at that frame.
//
// Not thread-safe: SlamSession serialises the calls (its camera mutex).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/bow/bow_vector.h"
#include "libs/bow/vocabulary.h"
#include "libs/common/sensor_types.h"
#include "libs/vision/orb_extractor.h"
#include "libs/vslam/camera.h"
#include "libs/vslam/keyframe_policy.h"
#include "libs/vslam/map_io.h"
#include "libs/vslam/tracker.h"
#include "services/slam/camera_trajectory.h"

namespace signmap::slam_service {

// The session's camera: pinhole intrinsics with plumb_bob distortion and the
// mount T_base_camera (optical frame in base_link).
struct CameraGeometry {
  CameraIntrinsics intrinsics;  // width/height [px], fx, fy, cx, cy [px], k1..k3
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  // INVALID_ARGUMENT "camera.<field>: …" (fx/fy > 0, finite values, sizes
  // in [64, 8192], a rigid mount).
  absl::Status Validate() const;
};

// Camera tracking state as the session reports it (vslam's
// kNotInitialized is INITIALIZING).
enum class CameraState { kInitializing, kOk, kLost };

struct VisualKeyframeCreated {
  int64_t keyframe_id = 0;  // the session's id (> 0)
  bool initialization = false;  // one of the two initialization keyframes
  vslam::KeyframeReason reason = vslam::KeyframeReason::kNone;  // otherwise
};

// A loop the visual SLAM closed (vslam::LoopClosureEvent in the session's
// ids and frame). The visual map has been corrected when this is reported.
struct LoopClosure {
  int64_t keyframe_id = 0;       // the new keyframe (session id)
  int64_t loop_keyframe_id = 0;  // the older keyframe it matched (session id)
  int64_t stamp_ns = 0, loop_keyframe_stamp_ns = 0;
  // T_map_new_map_old of keyframe_id (its T_map_camera after = correction ·
  // before), in `map` [m].
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  double correction_m = 0.0;    // displacement of keyframe_id's camera centre [m]
  double correction_deg = 0.0;  // rotation angle of `correction` [deg]
  int inliers = 0;
  double bow_score = 0.0;  // L1, [0, 1]
  int fused_points = 0;
  int graph_keyframes = 0;  // keyframes in the pose graph
};

struct CameraOutcome {
  int64_t stamp_ns = 0;
  CameraState state = CameraState::kInitializing;
  std::string reason;  // empty when OK
  Eigen::Isometry3d T_map_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();
  bool pose_from_odometry = true;  // state not OK
  std::vector<VisualKeyframeCreated> keyframes;
  int feature_count = 0;
  int tracked_point_count = 0;
  int64_t map_point_count = 0;  // in the visual map after the frame
  int64_t keyframe_count = 0;
  int64_t relocalized_keyframe_id = 0;      // session id; 0 = none
  std::optional<LoopClosure> loop_closure;  // the frame's keyframe closed a loop
};

// The visual map in `map`, with the session's ids, for map-service.
struct VisualMapExport {
  struct Keyframe {
    int64_t id = 0;
    int64_t stamp_ns = 0;
    Eigen::Isometry3d T_map_camera = Eigen::Isometry3d::Identity();
    bow::BowVector bow;  // empty without a vocabulary
    // The keyframe's features: keypoints in raw pixels (octave, size,
    // angle as extracted), descriptors (CV_8UC1, one 32-byte row per
    // keypoint), and per keypoint the session id of its point (0 = none).
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    std::vector<int64_t> map_point_ids;
  };
  struct Point {
    int64_t id = 0;
    Eigen::Vector3d p_map = Eigen::Vector3d::Zero();  // [m]
    std::string descriptor;  // 32 bytes (ORB, OpenCV byte order)
    std::vector<int64_t> keyframe_ids;  // session ids of the observing keyframes
  };
  std::vector<Keyframe> keyframes;  // by id
  std::vector<Point> points;        // by id
  std::string camera_id;            // map-service Keyframe.camera_id; empty = unknown
  // The camera's intrinsics, stored with every keyframe (KeyframeCamera);
  // uncalibrated (fx == 0) = not stored.
  CameraIntrinsics intrinsics{0, 0, 0.0, 0.0, 0.0, 0.0};
};

struct PlaceCandidate {
  int64_t keyframe_id = 0;  // session id
  double score = 0.0;       // L1 score in [0, 1]
  Eigen::Isometry3d T_map_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();
  int64_t stamp_ns = 0;
};

struct PlaceQueryResult {
  std::vector<PlaceCandidate> candidates;  // best first
  int feature_count = 0;
  int64_t database_size = 0;
};

class CameraStream {
 public:
  // `options` are the tracker's settings; intrinsics, T_base_camera and the
  // vocabulary (may be null: no BoW, no place recognition) are set here.
  // Loop closing follows options.mapping.loop_closing.enabled, but runs only
  // with a vocabulary (it queries the keyframe database): without one it is
  // switched off. `first_map_point_id` > 0. INVALID_ARGUMENT for a bad
  // camera or options.
  static absl::StatusOr<std::unique_ptr<CameraStream>> Create(
      const CameraGeometry& camera, vslam::VisualOdometryOptions options,
      std::shared_ptr<const bow::Vocabulary> vocabulary, int64_t first_map_point_id);

  // Localization on a stored visual map: `stored` in `map` (T_cw maps `map`
  // into the camera; stamps in seconds since the Unix epoch; ids = the
  // stored ids). INVALID_ARGUMENT for a bad camera; FAILED_PRECONDITION
  // "session.camera: …" without a vocabulary (relocalization needs it),
  // when `stored` has no keyframes, or for data vslam::BuildMap refuses
  // (its message names the element: "keyframes[3].map_points[17]: …").
  static absl::StatusOr<std::unique_ptr<CameraStream>> CreateLocalization(
      const CameraGeometry& camera, vslam::VisualOdometryOptions options,
      std::shared_ptr<const bow::Vocabulary> vocabulary, const vslam::MapData& stored);

  // One frame. `grey` is CV_8UC1 of the camera's size; `stamp_ns` strictly
  // after the previous frame's (checked by the caller, re-checked here);
  // `stamp_s` the same stamp in the session's relative seconds;
  // `T_odom_base` odometry at the stamp; `T_map_odom` the laser's current
  // correction (used at the first frame only); `allocate_keyframe_id` gives
  // the id of each new keyframe. INVALID_ARGUMENT from the tracker.
  absl::StatusOr<CameraOutcome> Track(int64_t stamp_ns, double stamp_s, int64_t t0_ns,
                                      const cv::Mat& grey, const Pose2D& T_odom_base,
                                      const Pose2D& T_map_odom,
                                      const std::function<int64_t()>& allocate_keyframe_id);

  // Ranks the keyframes by BoW L1 score against `grey` (CV_8UC1, camera
  // size). FAILED_PRECONDITION without a vocabulary; INVALID_ARGUMENT for
  // max_results < 1 or min_score outside [0, 1].
  absl::StatusOr<PlaceQueryResult> RecognizePlace(const cv::Mat& grey, int max_results,
                                                  double min_score) const;

  // The current visual map minus what MarkStored recorded; assigns ids to
  // points that have none yet (stable across calls). Empty in localization.
  VisualMapExport Export();
  // The tracker's map as stored data (vslam ids, its own frame `vmap`):
  // lets tests check that localization leaves the map unchanged.
  vslam::MapData MapSnapshot() const { return vslam::ExportMapData(vo_->map()); }
  bool localization() const { return localization_; }
  // Records stored keyframes / points (by session id) so Export skips them.
  void MarkStored(const std::vector<int64_t>& keyframe_ids, const std::vector<int64_t>& point_ids);

  // The trajectory: one entry per tracked frame (rejected ones excluded), in
  // stamp order, at the current keyframe poses (see the file comment);
  // `index` in [0, trajectory_size()).
  int64_t trajectory_size() const { return trajectory_.size(); }
  CameraTrajectoryEntry TrajectoryEntry(int64_t index) const;
  // Indices of the entries that made a keyframe, ascending.
  const std::vector<int64_t>& keyframe_trajectory_index() const {
    return trajectory_.keyframe_index();
  }
  std::optional<int64_t> last_stamp_ns() const { return last_stamp_ns_; }
  int64_t tracked_count() const { return tracked_count_; }
  CameraState state() const { return state_; }
  const std::string& reason() const { return reason_; }
  size_t num_keyframes() const { return vo_->map().num_keyframes(); }
  size_t num_points() const { return vo_->map().num_points(); }
  int64_t stored_keyframe_count() const { return static_cast<int64_t>(stored_keyframes_.size()); }
  int64_t stored_point_count() const { return static_cast<int64_t>(stored_points_.size()); }
  // Loops closed so far (0 in localization or with loop closing off).
  int64_t loop_closure_count() const { return loop_closure_count_; }
  bool loop_closing_enabled() const { return loop_closing_enabled_; }
  const CameraGeometry& camera() const { return camera_; }

 private:
  CameraStream() = default;
  int64_t SessionKeyframeId(int64_t vslam_id) const;  // 0 when unknown
  // The tracker's closed-loop event in session ids and `map`.
  LoopClosure ToLoopClosure(const vslam::LoopClosureEvent& event) const;
  // Records the frame of `out` (T_vmap_camera its pose in the tracker's
  // frame) and anchors it and the frames of `new_keyframes` (vslam ids).
  void AppendToTrajectory(const CameraOutcome& out, const Eigen::Isometry3d& T_vmap_camera,
                          int64_t reference_keyframe, const std::vector<int64_t>& new_keyframes);

  CameraGeometry camera_;
  std::unique_ptr<vslam::VisualOdometry> vo_;
  std::unique_ptr<vision::OrbExtractor> query_extractor_;  // place recognition
  std::optional<vslam::PinholeCamera> pinhole_;
  // Set at the first frame (identity from the start in localization).
  std::optional<Eigen::Isometry3d> T_map_vmap_;
  bool localization_ = false;
  int64_t t0_ns_ = 0;
  std::optional<int64_t> last_stamp_ns_;
  KeyframeAnchoredTrajectory trajectory_{Eigen::Isometry3d::Identity()};  // mount set in Create*
  int resets_seen_ = 0;                      // vo_->num_resets() at the last Track
  std::map<int64_t, int64_t> keyframe_ids_;  // vslam id → session id
  std::map<int64_t, int64_t> point_ids_;     // vslam id → session id
  int64_t next_point_id_ = 1;
  std::set<int64_t> stored_keyframes_, stored_points_;  // session ids
  int64_t tracked_count_ = 0;
  bool loop_closing_enabled_ = false;
  int64_t loop_closure_count_ = 0;
  CameraState state_ = CameraState::kInitializing;
  std::string reason_ = "waiting for the first camera frame";
};

const char* CameraStateName(CameraState s);

}  // namespace signmap::slam_service
