// Motion-only refinement of one camera pose from 3D–2D correspondences:
// Levenberg–Marquardt on the reprojection error (undistorted pixels), each
// residual weighted by the inverse variance of its keypoint's pyramid level,
// with a Huber kernel at √5.991 (χ² 2 dof, 95 %). As in ORB-SLAM, the
// optimisation runs in rounds; after each round the correspondences whose χ²
// exceeds 5.991 are marked outliers and left out of the next round (they can
// come back when the pose moves). Map points are fixed.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "libs/vslam/camera.h"

namespace signmap::vslam {

struct PoseObservation {
  Eigen::Vector3d p_w;   // map point [m, map]
  Eigen::Vector2d uv;    // measurement [undistorted px]
  double inv_sigma2 = 1.0;  // 1 / level variance [1/px²]
};

// An optional Gaussian prior on the pose, e.g. the wheel-odometry increment
// since the last keyframe applied to that keyframe's pose. Error
// E = T_cw_prior · T_cw⁻¹ (a motion of the camera frame), residual
// [angle-axis of R_E (rad); t_E (m)] weighted by `information` (order:
// rotation xyz, translation xyz; symmetric positive semi-definite). Not
// robustified; it does not take part in the inlier test.
struct PosePrior {
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
};

struct PoseRefineOptions {
  int rounds = 4;
  int iterations_per_round = 10;
  double chi2_threshold = 5.991;
};

struct PoseRefineResult {
  int inliers = 0;
  std::vector<bool> inlier;  // per observation
  double rmse_px = 0.0;      // over the inliers, final pose
};

// Refines *T_cw (map → camera) in place; `prior` (may be null) adds its
// term to every round.
PoseRefineResult RefinePose(const PinholeCamera& camera, const std::vector<PoseObservation>& obs,
                            Eigen::Isometry3d* T_cw, const PoseRefineOptions& options = {},
                            const PosePrior* prior = nullptr);

}  // namespace signmap::vslam
