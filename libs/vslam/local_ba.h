// The one adapter between the visual map and bundle adjustment (libs/optim,
// signmap::optim::BundleAdjust, Ceres): local BA over a keyframe and its
// covisible keyframes, ORB-SLAM style. The local keyframes' poses and the
// points they see are free; the other keyframes that see those points are
// held fixed (they fix the gauge and the metric scale: with the 10-keyframe
// window the odometry edges inside it, σ ~1 % of scale over ~2 m, cannot
// move the scale the fixed keyframes hold, and the visual scale drifted 1-2 %
// short on `loop` and office — WindowBundleAdjust below corrects it). With
// wheel odometry, each keyframe also has a weak absolute prior (its odometry
// pose) and relative odometry factors to the keyframes before and after it
// (odometry_edges). After the solve, observations that fail the χ² test are
// removed from the map. GlobalBundleAdjust does the same over the whole map.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/optim/bundle_adjustment.h"
#include "libs/vslam/camera.h"
#include "libs/vslam/map.h"

namespace signmap::vslam {

// Variance model of the wheel odometry increments (the odometry motion model
// of Probabilistic Robotics, the convention of sim::OdometryNoise): over an
// increment of d metres and |Δθ| radians of turning, the heading variance is
// alpha1·|Δθ| + alpha2·d [rad²] and the variance of each horizontal
// translation axis alpha3·d + alpha4·|Δθ| [m²]. The defaults are the
// noise of the simulator's odometry in the drives the evaluation and the
// tests use (sim::OdometryNoise{} × 0.5, SimDriveOptions's default); a real
// robot should set its own calibration. On one lap of `loop` (320×240,
// 1 m/s, odometry edges on, absolute priors off) doubling them (the
// simulator's "medium") cost ~50 % more ATE, five times smaller gained ~7 %.
struct WheelOdometryNoise {
  double alpha1 = 0.001;    // rad² per rad turned
  double alpha2 = 0.00005;  // rad² per m driven
  double alpha3 = 0.00025;  // m² per m driven
  double alpha4 = 0.00005;  // m² per rad turned
  // Floors of the standard deviations (very short increments) [rad, m].
  double min_sigma_rad = 0.002, min_sigma_m = 0.005;
};

struct LocalBaOptions {
  int window_keyframes = 10;   // the keyframe and up to window − 1 covisible ones
  int max_fixed_keyframes = 10;
  int max_iterations = 10;     // Levenberg–Marquardt iterations per round
  // Absolute priors from wheel odometry on the free keyframes (σ of the
  // rotation [rad] and translation [m] parts of T_cw); <= 0 disables (the
  // default). The odometry pose drifts without bound: with 0.05 / 0.05 a
  // full lap of `loop` (640×480, 0.5 m/s) ended at 0.218 m ATE against
  // 0.092 m for odometry alone; the relative odometry edges below carry the
  // wheels' information without the drift.
  double odometry_prior_sigma_rad = 0.0;
  double odometry_prior_sigma_m = 0.0;
  // Relative wheel-odometry factors between consecutive keyframes (by id):
  // the increment T_c1_c2 that the odometry gives through T_base_camera,
  // weighted by `odometry_noise` in base_link. A keyframe next to a free one
  // that is not in the window enters as a fixed pose. They carry the metric
  // scale and the wheels' heading through corners where the images have
  // little parallax. On by default; they once lost tracking with 600
  // features at 320×240 — that was a too-small map after initialization
  // (VisualOdometryOptions::weak_tracking_points), not the edges.
  bool odometry_edges = true;
  // Keyframe ids whose odometry does not continue the previous keyframe's
  // (the first keyframe after a relocalization — a kidnap, or a map built in
  // another session): no odometry edge (local BA, loop correction) ends at
  // them. The tracker fills it.
  std::set<int64_t> odometry_breaks;
  WheelOdometryNoise odometry_noise;
  // Planar motion (ground robot, camera rigidly mounted, flat floor): the
  // odometry increment's roll/pitch and vertical parts are known to be zero
  // with these standard deviations [rad, m]; <= 0: those parts get the
  // heading / horizontal variance instead (no planar assumption). Only used
  // with odometry (never in visual-only mode, which has no odometry edges).
  double planar_sigma_rad = 0.003;
  double planar_sigma_m = 0.01;
  // Camera optical frame in base_link (the tracker sets it from
  // VisualOdometryOptions::T_base_camera).
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
};

struct LocalBaStats {
  int poses = 0, fixed_poses = 0, points = 0, observations = 0;
  int removed_observations = 0;
  double initial_rmse_px = 0, final_rmse_px = 0;
  int iterations = 0;    // LM iterations over all rounds
  double time_ms = 0;    // wall time of the solve
};

// The wheel-odometry increment between two keyframes as a camera motion
// T_c1_c2 (T_base_camera⁻¹ · T_odom_b1⁻¹ · T_odom_b2 · T_base_camera) and its
// information matrix for the error E = T_c1_c2⁻¹ · T_c1_c2(estimate) in
// camera frame c2 (order: rotation xyz [rad], translation xyz [m]; the
// base_link-frame variances of `options` moved through the adjoint of
// T_base_camera).
struct OdometryIncrement {
  Eigen::Isometry3d T_c1_c2 = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
};
OdometryIncrement OdometryCameraIncrement(const Pose2D& a, const Pose2D& b,
                                          const LocalBaOptions& options);

absl::StatusOr<LocalBaStats> LocalBundleAdjust(const PinholeCamera& camera, int64_t keyframe_id,
                                               const LocalBaOptions& options, Map* map);

// BA of `keyframe_id` and the num_keyframes − 1 keyframes before it (by id)
// free, the other keyframes that see their points fixed (at most
// options.max_fixed_keyframes), with the odometry priors and edges of
// `options`. Long enough for the wheel odometry's metric scale to outweigh
// the fixed keyframes' (local_mapping.h, scale window).
absl::StatusOr<LocalBaStats> WindowBundleAdjust(const PinholeCamera& camera, int64_t keyframe_id,
                                                int num_keyframes, const LocalBaOptions& options,
                                                int max_iterations, Map* map);

// A keyframe BA problem copied out of the map, with the map ids of its
// poses, points and observations: it can be solved without the map (the
// deferred scale window solves it on a worker thread, scale_window.h).
struct KeyframeBaProblem {
  optim::BaProblem problem;
  std::vector<int64_t> pose_keyframe;  // per problem pose: keyframe id
  std::vector<int64_t> point_id;       // per problem point: map point id
  std::vector<std::pair<int64_t, int64_t>> observation_link;  // per observation: (point, keyframe)
  LocalBaStats stats;                  // sizes; the solve's figures once solved
  bool solved = false;
  std::vector<bool> inlier;            // per observation, after the solve
};

// The problem of WindowBundleAdjust (same keyframes, fixed keyframes, odometry
// priors and edges) without solving it. NOT_FOUND / INVALID_ARGUMENT as below.
absl::StatusOr<KeyframeBaProblem> BuildWindowProblem(const PinholeCamera& camera,
                                                     int64_t keyframe_id, int num_keyframes,
                                                     const LocalBaOptions& options, const Map& map);
// Solves `problem` in place (max_iterations LM iterations per round, one
// Ceres thread: deterministic); fills stats and inlier. No observations:
// nothing is done (solved stays false).
absl::Status SolveKeyframeProblem(int max_iterations, KeyframeBaProblem* problem);
// Removes from `map` the observations the solve found outliers (those still
// in the map), counting them in problem->stats, and updates the points.
void RemoveOutlierObservations(KeyframeBaProblem* problem, Map* map);

// Full BA: every keyframe but the oldest (which holds the gauge) and every
// point they see, with the same odometry priors and edges as local BA (the
// window options are ignored). Used after a loop correction.
absl::StatusOr<LocalBaStats> GlobalBundleAdjust(const PinholeCamera& camera,
                                                const LocalBaOptions& options, int max_iterations,
                                                Map* map);

}  // namespace signmap::vslam
