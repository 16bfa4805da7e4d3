// The monocular visual odometry driver: feed (stamp, image, wheel odometry)
// frame by frame, get the camera pose T_map_camera, the tracking state (with
// a reason when not OK) and whether a keyframe was made.
//
//  * Initialization: a reference frame is kept until the odometry says the
//    robot moved init_min_baseline_m; the two frames then go through the
//    two-view initializer (initializer.h). The result must agree with the
//    odometry's rotation (within init_max_rotation_error_deg); the
//    translation is scaled to the odometry's camera displacement (metric
//    scale from the wheels through T_base_camera).
//  * Frame `map`: the odometry frame at the first initialization (the first
//    keyframe is placed at T_odom_base · T_base_camera), so the estimate is
//    metric and directly comparable with odometry. After a reset (too many
//    LOST frames) the new map is anchored at the pose predicted by odometry,
//    keeping `map` continuous.
//  * Tracking: the odometry increment since the previous frame predicts the
//    pose (motion prior); local-map points (the reference keyframe and its
//    covisible keyframes) are projected and matched in a window;
//    cv::solvePnPRansac gives a robust pose, then motion-only LM with Huber
//    (pose_optimizer.h) refines it; a second, narrow search adds matches and
//    the pose is refined again.
//  * Keyframes: keyframe_policy.h; each keyframe goes through local mapping
//    (local_mapping.h: observations, culling, triangulation, local BA).
//  * Bag of words (when a vocabulary is given): every keyframe gets its BoW
//    vector and direct index (KeyFrame::bow, bow_features) and is indexed in
//    the tracker's bow::KeyframeDatabase (keyframe_database(); keyframe id =
//    database id; keyframes that leave the map are erased from it).
//  * Relocalization (relocalizer.h, needs the vocabulary): when tracking with
//    the odometry prior fails, the frame is relocalized against the keyframe
//    database; TrackResult::relocalized_keyframe_id names the keyframe. The
//    map is reset only after relocalization_max_lost_frames LOST frames
//    (lost_frames_before_reset without a vocabulary).
//  * Localization-only mode (options.localization_only, Create with a Map):
//    tracks against the given map without inserting keyframes or changing
//    points (not even their visible/found counters); no initialization —
//    every frame is relocalized until one succeeds; never resets.
//
// Bad input (empty image, wrong size or type, stamp not increasing, NaN/Inf
// odometry) gives INVALID_ARGUMENT and leaves the state untouched. Not
// thread-safe: one instance per camera stream.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/bow/keyframe_database.h"
#include "libs/bow/vocabulary.h"
#include "libs/common/sensor_types.h"
#include "libs/vision/orb_extractor.h"
#include "libs/vslam/camera.h"
#include "libs/vslam/frame.h"
#include "libs/vslam/initializer.h"
#include "libs/vslam/keyframe_policy.h"
#include "libs/vslam/local_mapping.h"
#include "libs/vslam/map.h"
#include "libs/vslam/relocalizer.h"
#include "libs/vslam/motion_model.h"
#include "libs/vslam/pose_optimizer.h"

namespace signmap::vslam {

struct VisualOdometryOptions {
  CameraIntrinsics intrinsics;
  // Camera optical frame in base_link (sim::CameraPoseInMap(Pose2D{}, mount)).
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  vision::OrbExtractorOptions orb = vision::IOrbExtractorOptions();
  // Points with parallax >= 1.5 deg are kept at initialization (more points
  // to track from; local BA refines them).
  InitializerOptions initializer = [] {
    InitializerOptions o;
    o.min_point_parallax_deg = 1.5;
    return o;
  }();
  KeyframePolicyOptions keyframes;
  LocalMappingOptions mapping;
  // Without wheel odometry (motion_model.h): constant-velocity prior,
  // initialization by parallax, scale from the initial median depth; the
  // odometry argument of Track is then ignored (pass Pose2D{}).
  VisualOnlyOptions visual_only;

  double init_min_baseline_m = 0.25;  // camera displacement by odometry before trying
  int init_max_frames = 30;           // a reference older than this is replaced
  int init_min_matches = 100;
  // With odometry: points the two-view initialization must triangulate.
  // Fewer: the reference is kept and a later frame (more baseline) tried.
  // (100, ORB-SLAM's figure, kept `loop` at 320x240 / 600 features from
  // initializing for 146 frames; see weak_tracking_points instead.)
  int init_min_points = 50;
  // A frame tracking fewer points than this (and more than
  // keyframes.min_tracked) is made a keyframe at once (reported as
  // kTrackedRatio), so that its new points keep tracking alive. On `loop` at
  // 320x240 / 600 features the map had 48 points after initialization; the
  // next frames tracked 59, 44 (0.92 of the reference, no keyframe by the
  // standard rule), 19: LOST, relocalization failed, three resets.
  int weak_tracking_points = 50;
  double init_max_rotation_error_deg = 3.0;  // vision vs odometry
  double init_max_direction_error_deg = 30.0;

  // With odometry: the motion-only refinement of every frame gets a prior,
  // the pose of the last keyframe (as local BA and loop correction left it)
  // or relocalized frame moved by the wheel-odometry increment since, with
  // local BA's odometry noise model (mapping.ba.odometry_noise, planar
  // sigmas). It is dropped for a frame whose visual pose disagrees with it
  // by more than odometry_pose_prior_max_chi2 (6 dof). Off by default: with
  // it on, LoopClosingTest's drive (loop, 2 laps, 320x240, 600 features)
  // lost 11 frames after the features dropped to 171-250 per frame, closed
  // no loop and ended at 12.1 m keyframe ATE; with it off the same drive
  // loses none and closes the loop (0.190 -> 0.118 m, odometry 0.398 m).
  // Cause (measured with the scale window on, signmap-eval-vslam --world
  // loop --laps 2 --distance_m 76 --speed_m_s 1 --half_resolution 1
  // --num_features 600 --loop_closing 1 --odometry_pose_prior 1): the prior
  // is over-confident against the visual pose. Its chi² against the
  // visual-only pose of the same frame averaged 12.7 over the first 357
  // frames (6 dof: 6 expected), 86 frames above the 95 % gate 12.59, 5 above
  // 100; in the low-texture stretch before the loss (frames 340-361) up to
  // 246, the disagreement lying along the monocular yaw/lateral ambiguity
  // (rotation about camera y 0.005-0.08 rad with camera-x translation
  // 0.02-0.07 m), while the wheels' own per-frame heading error there is
  // <= 0.004 rad. With the gate at 100 these priors are all used and pull
  // the pose off the points: tracked points 143 -> 51 over frames 350-361
  // (without the prior 138 -> 68), fewer new points, 0 matches at frame 362,
  // 33 LOST frames and a reset. With odometry_pose_prior_max_chi2 = 12.59 the
  // drive loses no frame and closes the loop, but its frame ATE is 0.165 m
  // against 0.095 m without the prior, so the prior stays off.
  bool odometry_pose_prior = false;
  double odometry_pose_prior_max_chi2 = 100.0;

  int min_features = 100;    // fewer: "textureless image"
  int min_tracked = 20;      // inliers after pose refinement, else LOST
  double search_radius_px = 15.0;
  int local_keyframes = 10;  // reference + covisible keyframes searched
  int lost_frames_before_reset = 5;
  // PnP: RANSAC reprojection threshold [px], iterations.
  double pnp_threshold_px = 4.0;
  int pnp_iterations = 100;

  // Bag of words. `vocabulary` wins over `vocabulary_path` (a .bowv or DBoW3
  // file, keyframe_bow.h; the simulator one is SimVocabularyPath()). Neither:
  // no BoW, no relocalization (LOST frames count towards a reset).
  std::shared_ptr<const bow::Vocabulary> vocabulary;
  std::string vocabulary_path;
  int bow_direct_index_levels_up = 2;  // direct index this many levels above the words
  RelocalizerOptions relocalization;
  // With a vocabulary: LOST frames (relocalization failing) before the map
  // is reset. Ignored in localization-only mode (never resets).
  int relocalization_max_lost_frames = 30;
  // A frame tracked with fewer inliers than this fraction of the previous
  // frame's is checked by relocalization (a kidnap onto a look-alike place
  // can "track" at the wrong place); the relocalized pose replaces the
  // tracked one when it has more inliers. 0 = off.
  double relocalization_check_ratio = 0.3;
  // Track against a fixed map (Create(options, map)); needs a vocabulary.
  bool localization_only = false;

  absl::Status Validate() const;  // INVALID_ARGUMENT naming the field
};

enum class TrackingState { kNotInitialized, kOk, kLost };
const char* TrackingStateName(TrackingState s);

struct TrackResult {
  int64_t frame_index = 0;
  double stamp_s = 0.0;
  TrackingState state = TrackingState::kNotInitialized;
  std::string reason;  // why not OK (empty when OK)
  // Camera optical frame in `map`. Before the first initialization and while
  // LOST: the odometry prediction.
  Eigen::Isometry3d T_map_camera = Eigen::Isometry3d::Identity();
  bool keyframe_inserted = false;
  KeyframeReason keyframe_reason = KeyframeReason::kNone;
  bool initialized_now = false;
  int num_features = 0;
  int num_tracked = 0;  // map points matched and inlier after refinement
  // Relocalization: attempted this frame, and the keyframe it relocalized
  // against (-1 = none); when it failed, `reason` starts with
  // "relocalization failed: ".
  bool relocalization_attempted = false;
  int64_t relocalized_keyframe_id = -1;
  int64_t reference_keyframe_id = -1;  // the tracker's reference keyframe (OK frames)
  LocalMappingStats mapping;  // when keyframe_inserted
};

class VisualOdometry {
 public:
  static absl::StatusOr<std::unique_ptr<VisualOdometry>> Create(
      const VisualOdometryOptions& options);
  // Starts from a copy of `map` (e.g. built by map_io.h's BuildMap from stored
  // data, or another tracker's map()): keyframes without a BoW vector get one,
  // all are indexed. Needs a vocabulary; INVALID_ARGUMENT for an empty map.
  // With options.localization_only the map is never changed.
  static absl::StatusOr<std::unique_ptr<VisualOdometry>> Create(
      const VisualOdometryOptions& options, const Map& map);

  // One frame: `image` CV_8UC1 (or CV_8UC3) of the intrinsics' size,
  // `odometry` base_link in odom at stamp_s. See the file comment for errors.
  absl::StatusOr<TrackResult> Track(double stamp_s, const cv::Mat& image, const Pose2D& odometry);

  const Map& map() const { return map_; }
  // The BoW vocabulary and keyframe database (null without a vocabulary).
  // Database ids are keyframe ids. Query from the tracker's thread (or
  // concurrently: the database is internally locked).
  const std::shared_ptr<const bow::Vocabulary>& vocabulary() const { return vocabulary_; }
  const bow::KeyframeDatabase* keyframe_database() const { return keyframe_db_.get(); }
  int direct_index_level() const { return direct_index_level_; }
  const VisualOdometryOptions& options() const { return options_; }
  int num_resets() const { return resets_; }

 private:
  explicit VisualOdometry(const VisualOdometryOptions& options, PinholeCamera camera,
                          std::unique_ptr<vision::OrbExtractor> extractor);
  // Camera motion T_c1_c2 implied by two odometry poses.
  Eigen::Isometry3d OdometryCameraDelta(const Pose2D& a, const Pose2D& b) const;
  void TryInitialize(Frame& frame, const Pose2D& odometry, const Eigen::Isometry3d& T_map_cam_pred,
                     TrackResult* result);
  void TrackLocalMap(Frame& frame, const Eigen::Isometry3d& T_map_cam_pred, const Pose2D& odometry,
                     TrackResult* result);
  // The odometry prior of the frame at `odometry` (false: none).
  bool OdometryPosePrior(const Pose2D& odometry, PosePrior* prior) const;
  std::vector<int64_t> LocalKeyframes(const Frame& previous) const;
  void InsertKeyframe(Frame& frame, const Pose2D& odometry, TrackResult* result);
  void Reset();
  void SetOdometryPrior(KeyFrame* kf) const;
  // BoW bookkeeping (keyframe_bow.h).
  absl::Status InitBow();
  void IndexKeyFrame(int64_t keyframe_id);
  void SyncKeyframeDatabase();
  // Relocalizes `frame`; on success sets the tracking state from it.
  void TryRelocalize(Frame& frame, const Pose2D& odometry, TrackResult* result);
  void VerifyByRelocalization(Frame& frame, const Pose2D& odometry, TrackResult* result);
  void AcceptRelocalization(Frame& frame, const Pose2D& odometry, const RelocalizationResult& r,
                            TrackResult* result);
  int LostFramesBeforeReset() const;
  void FollowReferenceKeyframe(const Frame& frame);

  VisualOdometryOptions options_;
  PinholeCamera camera_;
  std::unique_ptr<vision::OrbExtractor> extractor_;
  Map map_;
  LocalMapper mapper_;
  std::shared_ptr<const bow::Vocabulary> vocabulary_;
  std::unique_ptr<bow::KeyframeDatabase> keyframe_db_;
  std::set<int64_t> indexed_keyframes_;
  int direct_index_level_ = 0;
  bool need_relocalization_ = false;  // localization mode: no pose yet
  int last_num_tracked_ = 0;          // inliers of the previous frame (0 unless OK)

  int64_t next_index_ = 0;
  std::optional<double> last_stamp_;
  std::optional<Pose2D> last_odometry_;
  Eigen::Isometry3d last_T_map_camera_ = Eigen::Isometry3d::Identity();
  bool initialized_ = false;
  bool ever_initialized_ = false;
  // Initialization reference.
  std::optional<Frame> init_ref_;
  Pose2D init_ref_odometry_;
  Eigen::Isometry3d init_ref_T_map_camera_ = Eigen::Isometry3d::Identity();
  ConstantVelocityModel velocity_model_;  // visual_only prior
  // Tracking.
  std::optional<Frame> last_frame_;
  int64_t last_keyframe_id_ = -1;
  int64_t last_keyframe_index_ = -1;
  int64_t reference_keyframe_id_ = -1;
  int lost_count_ = 0;
  int resets_ = 0;
  // Anchor of the per-frame odometry prior: the last keyframe made here (its
  // current pose) or, after a relocalization, the relocalized frame.
  struct OdometryAnchor {
    bool valid = false;
    int64_t keyframe_id = -1;  // -1: T_cw below
    Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
    Pose2D odometry;
  };
  OdometryAnchor anchor_;
  // The next keyframe starts a new odometry segment (mapping.ba.odometry_breaks).
  bool odometry_break_pending_ = false;
  // `map` ← `odom`, fixed at each initialization (identity at the first).
  Eigen::Isometry3d T_map_odom_ = Eigen::Isometry3d::Identity();
};

}  // namespace signmap::vslam
