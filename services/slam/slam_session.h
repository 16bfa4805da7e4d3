// SlamSession — the state of one robot's laser SLAM session, without gRPC:
// the session's laser geometry, an odometry buffer (pose priors interpolated
// to scan stamps), LaserSlam2D (MAPPING) or LaserLocalizer (LOCALIZATION),
// the CorridorTracker for place classes and door-area events, the
// trajectory and the keyframe selection; with a camera, a CameraStream
// (camera_stream.h: monocular visual SLAM with this odometry as the motion
// prior, the camera trajectory, place recognition, the visual map export).
//
// Frames (REP-105): odometry is T_odom_base; results are T_map_base; the
// laser sits at laser.T_base_laser in base_link. Stamps are int64
// nanoseconds since the Unix epoch; inside the session they are turned into
// seconds since the session's first input (doubles stay exact there).
//
// Input checking (everything a robot can get wrong; the state is unchanged
// by a rejected message, so a bad scan never reaches the grid):
//   scan:     beam count must equal laser.num_beams(); ranges must not be
//             NaN or negative (REP-117 ±inf and legacy out-of-range finite
//             codes are accepted); intensities empty or one per beam, finite;
//             stamp strictly after the previous scan's.
//   odometry: pose (and twist) finite; stamp strictly after the previous
//             reading's.
//   camera:   the session must have a camera; the image (decoded by the
//             adapter) has the camera's size; stamp strictly after the
//             previous camera frame's (scans and frames are ordered
//             independently).
// A scan or camera frame needs odometry at or before its stamp
// (FAILED_PRECONDITION otherwise) and no further than
// max_odometry_extrapolation_s past the last reading.
//
// Thread safety: every method may be called from any thread; one mutex per
// session serialises them (a scan takes a few ms). The camera has its own
// mutex (a frame takes tens of ms), taken before the session's, so
// GetSession and scans do not wait for visual tracking. Sessions are
// independent.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "libs/common/sensor_types.h"
#include "libs/datasets/occupancy_map_io.h"
#include "libs/laser/corridor_tracker.h"
#include "libs/laser/laser_localizer.h"
#include "libs/laser/laser_slam_2d.h"
#include "services/slam/camera_stream.h"

namespace signmap::slam_service {

enum class SessionMode { kMapping, kLocalization };
enum class TrackingState { kInitializing, kOk, kLost };

// The fixed geometry of the session's laser (sensor_msgs/LaserScan's
// constant fields) and its mount.
struct LaserGeometry {
  double angle_min_rad = 0.0;
  double angle_max_rad = 0.0;
  double angle_increment_rad = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  Pose2D T_base_laser;
  // round((max − min) / increment) + 1.
  int num_beams() const;
  // INVALID_ARGUMENT "laser.<field>: …".
  absl::Status Validate() const;
};

struct SessionConfig {
  std::string session_id;
  std::string robot_id;
  SessionMode mode = SessionMode::kMapping;
  LaserGeometry laser;
  std::string map_id;         // map-service map ("office", not "maps/office")
  Pose2D initial_T_map_base;  // LOCALIZATION start
  int64_t create_time_ns = 0;
  std::optional<CameraGeometry> camera;  // none = laser only
  // CameraDescription.camera_id; empty = not given ("<robot_id>/camera" is
  // stored, and LOCALIZATION compares only the intrinsics).
  std::string camera_id;
};

struct SessionOptions {
  laser::LaserSlam2DOptions slam;          // T_base_laser is taken from the laser
  laser::LaserLocalizerOptions localizer;  // likewise
  laser::CorridorTrackerOptions tracker;
  // A MAPPING scan becomes a keyframe when the robot moved / turned this
  // much since the last keyframe (the first accepted scan is one too).
  double keyframe_distance_m = 0.5;
  double keyframe_angle_rad = 0.35;  // ~20°
  // MAPPING: consecutive unmatched scans before LOST (localization uses
  // localizer.lost_after_scans).
  int mapping_lost_after_scans = 20;
  // Longest extrapolation of odometry past its last reading [s] (with the
  // reading's twist when given, else holding the pose).
  double max_odometry_extrapolation_s = 0.5;
  // Trajectory poses kept per session (~80 B each); older scans are then
  // refused with RESOURCE_EXHAUSTED (end the session and start a new one).
  int64_t max_trajectory_poses = 2'000'000;
  // The visual SLAM (sessions with a camera); intrinsics and T_base_camera
  // come from the session's camera; `visual.vocabulary` (shared, may be
  // null) enables BoW keyframes, relocalization and place recognition.
  vslam::VisualOdometryOptions visual;
  // MAPPING sessions with a camera: close loops (vslam loop_closing.h: BoW
  // detection, SE(3) verification, pose-graph correction of the visual
  // map). Needs `visual.vocabulary` (without one it is off). This replaces
  // visual.mapping.loop_closing.enabled; LOCALIZATION never closes loops
  // (it must not change the stored map). On by default: a robot mapping a
  // loop otherwise stores the drifted map.
  bool camera_loop_closing = true;
  absl::Status Validate() const;
};

// One odometry reading as the session receives it.
struct OdometryInput {
  int64_t stamp_ns = 0;
  Pose2D T_odom_base;
  bool has_twist = false;
  double vx_m_s = 0, vy_m_s = 0, wz_rad_s = 0;  // in base_link
};

// One scan as the session receives it; its geometry is the session's laser.
struct ScanInput {
  int64_t stamp_ns = 0;
  std::vector<float> ranges_m;
  std::vector<float> intensities;
};

struct DoorAreaEvent {
  laser::DoorEvent event;  // center_odom is in `map` here; stamp_s relative
  int64_t stamp_ns = 0;    // stamp of the scan nearest to the door
};

struct ScanOutcome {
  int64_t stamp_ns = 0;
  TrackingState state = TrackingState::kInitializing;
  std::string reason;
  Pose2D T_map_base, T_map_odom;
  double match_score = 0.0;
  bool matched = false;
  std::optional<Eigen::Matrix3d> covariance;  // when matching ran
  bool inserted = false;
  bool keyframe = false;
  bool features_ok = false;          // corridor features were computed
  laser::CorridorFeatures features;  // valid when features_ok
  std::vector<DoorAreaEvent> door_events;
};

struct TrajectoryEntry {
  int64_t stamp_ns = 0;
  Pose2D T_map_base;
  double match_score = 0.0;
  bool matched = false;
  int64_t keyframe_id = 0;  // > 0 when the scan is a keyframe
};

// A snapshot of the session's counters for GetSession / ListSessions.
struct SessionState {
  SessionConfig config;
  TrackingState state = TrackingState::kInitializing;
  std::string reason;
  bool has_pose = false;
  Pose2D T_map_base;
  int64_t last_scan_stamp_ns = 0;
  int64_t scan_count = 0, matched_count = 0, rejected_count = 0, door_event_count = 0;
  int64_t keyframe_count = 0, stored_keyframe_count = 0, grid_version = 0;
  bool streaming = false;
  // Camera (zero / unset without one).
  int64_t camera_frame_count = 0, camera_tracked_count = 0;
  CameraState camera_state = CameraState::kInitializing;
  std::string camera_reason;
  std::optional<Eigen::Isometry3d> T_map_camera;  // latest
  int64_t visual_keyframe_count = 0, map_point_count = 0;
  int64_t stored_visual_keyframe_count = 0, stored_map_point_count = 0;
  int64_t loop_closure_count = 0;  // loops the visual SLAM closed
};

// What a MAPPING session has not stored in map-service yet.
struct PendingResults {
  datasets::OccupancyGrid grid;            // the whole current grid
  std::vector<TrajectoryEntry> keyframes;  // not yet stored, in order
  int64_t keyframes_end = 0;               // index after the last one (for MarkStored)
};

class SlamSession {
 public:
  // MAPPING. `first_keyframe_id` (> 0) is the id of the session's first
  // keyframe (laser or visual); later ones count up. `first_map_point_id`
  // (> 0) likewise for the visual map's points. INVALID_ARGUMENT for a bad
  // laser, camera or options.
  static absl::StatusOr<std::unique_ptr<SlamSession>> CreateMapping(
      const SessionConfig& config, const SessionOptions& options, int64_t first_keyframe_id,
      int64_t first_map_point_id = 1);
  // LOCALIZATION against `map` (version `map_version`), starting at
  // config.initial_T_map_base. Errors of LaserLocalizer::Create. With a
  // camera, `visual_map` is the stored visual map the camera localizes in
  // (CameraStream::CreateLocalization; in `map`, stored ids): required —
  // FAILED_PRECONDITION "session.camera: …" when null or empty, or without
  // options.visual.vocabulary. It is never changed.
  static absl::StatusOr<std::unique_ptr<SlamSession>> CreateLocalization(
      const SessionConfig& config, const SessionOptions& options,
      const datasets::OccupancyGrid& map, int64_t map_version,
      const vslam::MapData* visual_map = nullptr);

  // See the file comment. INVALID_ARGUMENT naming the field ("odometry.…").
  absl::Status AddOdometry(const OdometryInput& odometry);
  // See the file comment. INVALID_ARGUMENT naming the field ("scan.…"),
  // FAILED_PRECONDITION without usable odometry.
  absl::StatusOr<ScanOutcome> AddScan(const ScanInput& scan);
  // A camera frame: `grey` CV_8UC1 of the camera's size. INVALID_ARGUMENT
  // naming the field ("camera_frame…") for no camera, a wrong size or a
  // stamp not after the previous frame's; FAILED_PRECONDITION without
  // usable odometry. A rejected frame changes nothing (but the count).
  absl::StatusOr<CameraOutcome> AddCameraFrame(int64_t stamp_ns, const cv::Mat& grey);
  // Place recognition against the visual keyframes (CameraStream::
  // RecognizePlace); FAILED_PRECONDITION without a camera.
  absl::StatusOr<PlaceQueryResult> RecognizePlace(const cv::Mat& grey, int max_results,
                                                  double min_score) const;
  // Camera trajectory, paginated as Trajectory(); empty without a camera.
  // The poses are the current estimates: past frames follow their
  // keyframes when bundle adjustment or a loop closure moves them
  // (camera_trajectory.h).
  std::vector<CameraTrajectoryEntry> CameraTrajectory(int64_t start, int64_t max,
                                                      bool keyframes_only, int64_t* next) const;
  // MAPPING with a camera: the visual map not stored yet, and the record of
  // what was stored (CameraStream::Export / MarkStored).
  VisualMapExport PendingVisualMap();
  void MarkVisualStored(const std::vector<int64_t>& keyframe_ids,
                        const std::vector<int64_t>& point_ids);
  bool has_camera() const { return config_.camera.has_value(); }
  // The camera tracker's map as stored data (CameraStream::MapSnapshot);
  // empty without a camera.
  vslam::MapData VisualMapSnapshot() const;

  // Closes the corridor tracker's open door tracks (end of a stream) and
  // returns the events among them, in the map frame.
  std::vector<DoorAreaEvent> FlushDoors();
  // Counts a message rejected before it reached the session (e.g. a proto
  // that failed to convert).
  void CountRejected();

  SessionState State() const;
  // Poses from index `start`, at most `max`; with keyframes_only, only
  // keyframes (start/next then count keyframes). *next = the index to
  // continue from, or -1 at the end.
  std::vector<TrajectoryEntry> Trajectory(int64_t start, int64_t max, bool keyframes_only,
                                          int64_t* next) const;
  // MAPPING: the grid built so far (empty before the first scan);
  // LOCALIZATION: the loaded map.
  datasets::OccupancyGrid Grid() const;

  // MAPPING persistence bookkeeping: scans accepted since the last
  // MarkStored, what is pending, and what was stored.
  int64_t ScansSinceStored() const;
  PendingResults Pending() const;
  void MarkStored(int64_t grid_version, int64_t keyframes_end);

  // At most one tracking stream: Attach returns false when one is attached.
  // `cancel` is called (under the session's lock) by CancelStream().
  bool AttachStream(std::function<void()> cancel);
  void DetachStream();
  // Cancels the attached stream, if any.
  void CancelStream();

  const SessionConfig& config() const { return config_; }

 private:
  SlamSession(const SessionConfig& config, const SessionOptions& options)
      : config_(config), options_(options) {}
  absl::Status Init(int64_t first_keyframe_id, int64_t first_map_point_id,
                    const datasets::OccupancyGrid* map, int64_t map_version,
                    const vslam::MapData* visual_map);
  // T_odom_base at `stamp_ns`, from the buffer; errors name `field`.
  absl::StatusOr<Pose2D> OdometryAt(int64_t stamp_ns, const std::string& field = "scan.stamp") const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  double RelativeS(int64_t stamp_ns) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  std::vector<DoorAreaEvent> ToEvents(const std::vector<laser::DoorEvent>& events)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status CheckScan(const ScanInput& scan) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const SessionConfig config_;
  const SessionOptions options_;

  // Camera: taken before mu_ when both are needed.
  mutable absl::Mutex cam_mu_ ABSL_ACQUIRED_BEFORE(mu_);
  std::unique_ptr<CameraStream> camera_ ABSL_GUARDED_BY(cam_mu_);

  mutable absl::Mutex mu_;
  // Latest accepted camera frame (odometry older than it may be dropped).
  std::optional<int64_t> last_camera_stamp_ns_ ABSL_GUARDED_BY(mu_);
  int64_t camera_frame_count_ ABSL_GUARDED_BY(mu_) = 0;
  // The camera's counters as of its last frame, for State() without cam_mu_.
  struct CameraSnapshot {
    int64_t tracked = 0;
    CameraState state = CameraState::kInitializing;
    std::string reason = "waiting for the first camera frame";
    std::optional<Eigen::Isometry3d> T_map_camera;
    int64_t keyframes = 0, points = 0, stored_keyframes = 0, stored_points = 0;
    int64_t loop_closures = 0;
  };
  CameraSnapshot camera_snapshot_ ABSL_GUARDED_BY(mu_);
  void UpdateCameraSnapshot() ABSL_EXCLUSIVE_LOCKS_REQUIRED(cam_mu_, mu_);
  std::unique_ptr<laser::LaserSlam2D> slam_ ABSL_GUARDED_BY(mu_);
  std::unique_ptr<laser::LaserLocalizer> localizer_ ABSL_GUARDED_BY(mu_);
  std::optional<laser::CorridorTracker> tracker_ ABSL_GUARDED_BY(mu_);
  datasets::OccupancyGrid fixed_map_ ABSL_GUARDED_BY(mu_);  // LOCALIZATION
  std::deque<OdometryInput> odometry_ ABSL_GUARDED_BY(mu_);
  std::optional<int64_t> t0_ns_ ABSL_GUARDED_BY(mu_);  // first input's stamp
  int64_t last_odometry_ns_ ABSL_GUARDED_BY(mu_) = 0;
  bool has_odometry_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<TrajectoryEntry> trajectory_ ABSL_GUARDED_BY(mu_);
  std::vector<int64_t> keyframe_index_ ABSL_GUARDED_BY(mu_);  // into trajectory_
  int64_t next_keyframe_id_ ABSL_GUARDED_BY(mu_) = 1;
  TrackingState state_ ABSL_GUARDED_BY(mu_) = TrackingState::kInitializing;
  std::string reason_ ABSL_GUARDED_BY(mu_) = "waiting for odometry and the first scan";
  int consecutive_unmatched_ ABSL_GUARDED_BY(mu_) = 0;
  bool ever_matched_ ABSL_GUARDED_BY(mu_) = false;
  int64_t matched_count_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t rejected_count_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t door_event_count_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t stored_keyframes_end_ ABSL_GUARDED_BY(mu_) = 0;  // into keyframe_index_
  int64_t stored_scan_count_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t grid_version_ ABSL_GUARDED_BY(mu_) = 0;
  std::function<void()> cancel_stream_ ABSL_GUARDED_BY(mu_);
  bool streaming_ ABSL_GUARDED_BY(mu_) = false;
};

const char* TrackingStateName(TrackingState s);

}  // namespace signmap::slam_service
