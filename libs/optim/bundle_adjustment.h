// Bundle adjustment for the monocular SLAM (local BA over keyframes and map
// points) and motion-only pose optimization (tracking), on Ceres Solver.
//
// Frames and units: poses are T_cw, world -> camera, with the camera in the
// optical frame (x right, y down, z forward); points are in metres in the
// world frame; pixels are undistorted (undistort before calling). A point
// p_w projects to u = fx * x / z + cx, v = fy * y / z + cy with
// (x, y, z) = T_cw * p_w.
//
// Errors are whitened by the observation's sigma_px, so the chi2 of one
// observation is |uv - project(p)|^2 / sigma_px^2 (2 degrees of freedom) and
// the Huber threshold is in units of sigma (pixels when sigma_px = 1), as in
// ORB-SLAM (sqrt(5.991) = 2.447).
//
// Thread safety: the functions keep no state; calls on different problems may
// run concurrently. A problem is modified in place by one call at a time.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "absl/status/statusor.h"

namespace signmap::optim {

// Pinhole intrinsics [px] of undistorted images.
struct BaCamera {
  double fx, fy, cx, cy;
};

// A camera pose to be estimated (or held constant when `fixed`).
struct BaPose {
  Eigen::Isometry3d T_cw;  // world -> camera (optical frame)
  bool fixed = false;
};

// A 3-D point to be estimated (or held constant when `fixed`, e.g. map points
// in localization mode).
struct BaPoint {
  Eigen::Vector3d p_w;  // [m], world frame
  bool fixed = false;
};

// Point `point` seen by pose `pose` at pixel `uv` [px] with standard
// deviation sigma_px [px] per image axis (ORB-SLAM: 1.2^octave).
struct BaObservation {
  int pose;
  int point;
  Eigen::Vector2d uv;
  double sigma_px = 1.0;
};

// An absolute prior on a pose, e.g. from wheel odometry (fixes the gauge and
// the monocular scale without holding the pose constant). The error is
// [angle-axis of R_cw * R_prior^T (rad); t_cw - t_prior (m)], both parts of
// T_cw (world -> camera), weighted by `information` (order: rotation xyz,
// translation xyz; inverse covariance, symmetric positive definite).
struct BaPosePrior {
  int pose = 0;
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
};

// A relative-pose measurement between two poses, e.g. the wheel-odometry
// increment between consecutive keyframes (metric, no visual scale drift).
// T_ab is pose b's camera frame in pose a's camera frame (T_ca_cb); the
// estimate is T_cw_a · T_cw_b⁻¹. The error is E = T_ab⁻¹ · T_cw_a · T_cw_b⁻¹,
// residual [angle-axis of R_E (rad); t_E (m)] (in frame b) weighted by
// `information` (order: rotation xyz, translation xyz; symmetric positive
// definite). Either pose may be fixed.
struct BaRelativePose {
  int pose_a = 0, pose_b = 0;
  Eigen::Isometry3d T_ab = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
};

struct BaProblem {
  BaCamera camera;
  std::vector<BaPose> poses;
  std::vector<BaPoint> points;
  std::vector<BaObservation> observations;
  std::vector<BaPosePrior> pose_priors;  // optional
  std::vector<BaRelativePose> relative_poses;  // optional
};

struct BaOptions {
  // Levenberg–Marquardt iterations per round (see outlier_rounds).
  int max_iterations = 10;
  // Huber threshold on the whitened error [sigma]; <= 0 disables the robust
  // loss. sqrt(chi2_2dof(95 %)) = 2.447, as ORB-SLAM.
  double huber_px = 2.447;
  int num_threads = 1;  // Ceres threads (>= 1)
  // Chi2 threshold of the inlier test (2 dof, 95 %).
  double inlier_chi2 = 5.991;
  // After the first round, observations failing the chi2 test (or behind the
  // camera) are left out and the problem is solved again (ORB-SLAM's local
  // BA does one such round). 0 = a single solve with the robust loss only.
  int outlier_rounds = 1;
};

struct BaSummary {
  // RMSE of the reprojection error norm |uv - project(p)| [px] over the
  // observations that are inliers after optimization, before and after.
  double initial_rmse_px = 0, final_rmse_px = 0;
  int iterations = 0;         // LM iterations over all rounds
  std::vector<bool> inlier;   // per observation: chi2 <= inlier_chi2 and in front, after optimization
  int num_inliers = 0;
  double initial_cost = 0, final_cost = 0;  // Ceres cost (robustified 0.5 * sum chi2) of the first / last round
};

// Validates `problem`, then refines the free poses and points in place. Points
// observed by no usable observation and poses without observations stay as
// they are. Observations of a point behind the camera at the start are left
// out (and reported as outliers).
//
// Gauge: the problem must hold at least one fixed pose, a pose prior, or three
// fixed observed points; otherwise INVALID_ARGUMENT. (With a single fixed pose
// the monocular scale is only held by the damping; fix two poses or add a
// prior to pin it.)
//
// Errors: INVALID_ARGUMENT naming the field, e.g.
// "observations[12].point: 57 out of range [0, 40)", for non-finite values,
// out-of-range indices, sigma_px <= 0, non-positive focal lengths, a
// non-positive-definite prior information, a missing gauge or bad options;
// INTERNAL if Ceres fails.
absl::StatusOr<BaSummary> BundleAdjust(BaProblem& problem, const BaOptions& options = {});

// One 2D–3D correspondence for motion-only BA: world point p_w [m] (held
// constant) seen at pixel uv with sigma_px [px].
struct PoseObservation {
  Eigen::Vector3d p_w;
  Eigen::Vector2d uv;
  double sigma_px = 1.0;
};

struct PoseOptions {
  // ORB-SLAM's PoseOptimization: 4 rounds of 10 iterations; after each round
  // the chi2 test re-classifies every correspondence (outliers may come back)
  // and the next round uses only the inliers; the last round drops the
  // robust loss.
  int rounds = 4;
  int iterations_per_round = 10;
  double huber_px = 2.447;   // [sigma]; <= 0 disables
  double inlier_chi2 = 5.991;
};

struct PoseResult {
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();  // optimized world -> camera
  std::vector<bool> inlier;  // per correspondence, after the last round
  int num_inliers = 0;
  double initial_rmse_px = 0, final_rmse_px = 0;  // over the final inliers
};

// Motion-only BA of one camera pose from 2D–3D correspondences, starting at
// T_cw_initial. Errors: INVALID_ARGUMENT for fewer than 3 correspondences,
// non-finite values, sigma_px <= 0, bad camera or options. A result with
// few inliers is not an error: the caller judges num_inliers.
absl::StatusOr<PoseResult> OptimizePose(const BaCamera& camera, const Eigen::Isometry3d& T_cw_initial,
                                        const std::vector<PoseObservation>& observations,
                                        const PoseOptions& options = {});

}  // namespace signmap::optim
