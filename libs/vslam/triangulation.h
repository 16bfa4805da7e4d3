// Two-view triangulation (paper 000 eq 16: the least-squares intersection of
// two rays, solved linearly as x1 × (P1 X) = 0, x2 × (P2 X) = 0 by SVD) and
// the checks applied to every new map point: positive depth in both views
// (the cheirality test), reprojection error against the measurement variance
// of the keypoint's pyramid level, and the parallax between the two rays.
// Pixel coordinates are undistorted; poses are T_cw (world → camera).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "libs/vslam/camera.h"

namespace signmap::vslam {

// The 3D point [world, m] whose projections best fit the normalized rays
// x1, x2 (x, y, 1) of cameras T1_cw, T2_cw; false when the linear system is
// degenerate (point at infinity or non-finite).
bool TriangulateDlt(const Eigen::Isometry3d& T1_cw, const Eigen::Isometry3d& T2_cw,
                    const Eigen::Vector3d& x1, const Eigen::Vector3d& x2, Eigen::Vector3d* p_w);

struct TriangulationCheck {
  // Max squared reprojection error in units of the level variance σ² (5.991 =
  // χ²(2 dof) at 95 %).
  double max_chi2 = 5.991;
  // Minimum angle between the two rays [deg]; below it depth is unreliable.
  // 1 deg is about ORB-SLAM's cos-parallax limit 0.9998 (1.15 deg); 2 deg
  // starved the map while the robot turned at the `loop` world's corners
  // (few new points ahead, tracking lost for 17+ frames).
  double min_parallax_deg = 1.0;
};

// Triangulates and checks; returns false when the point fails any test.
// sigma2_* are the measurement variances [px²] of the two keypoints.
bool TriangulateChecked(const PinholeCamera& camera, const Eigen::Isometry3d& T1_cw,
                        const Eigen::Isometry3d& T2_cw, const Eigen::Vector2d& uv1,
                        const Eigen::Vector2d& uv2, double sigma2_1, double sigma2_2,
                        const TriangulationCheck& check, Eigen::Vector3d* p_w,
                        double* parallax_deg = nullptr);

// Parallax angle [deg] at p_w between the rays to the two camera centres.
double ParallaxDeg(const Eigen::Vector3d& p_w, const Eigen::Vector3d& c1,
                   const Eigen::Vector3d& c2);

}  // namespace signmap::vslam
