// The visual-only (odometry-free) mode of the monocular tracker, for cameras
// without wheel odometry such as the hand-held TUM RGB-D sequences:
//
//  * Motion prior: ORB-SLAM's constant-velocity model. After two consecutive
//    frames tracked OK, the last inter-frame motion V = T_map_c(k-1)⁻¹ ·
//    T_map_c(k) is applied again: T_pred(k+1) = T_map_c(k) · V. Without a
//    valid velocity (after initialization's first frame, after a LOST frame)
//    the prediction is the last pose (zero velocity).
//  * Initialization: tried from init_min_frames frames after the reference
//    on; the initializer's parallax and positive-depth tests decide (no
//    odometry baseline, no check against the odometry rotation).
//  * Scale: arbitrary in monocular; the initial map is scaled so that the
//    median depth of the triangulated points in the first keyframe is
//    init_median_depth (ORB-SLAM: 1). Trajectories are compared with Sim(3)
//    alignment.
//  * Frame `map`: the first initialization's reference camera is at the
//    origin (T_map_camera = identity); after a reset the new map is anchored
//    at the last estimated pose (its scale is again set by the initializer).
// Units: translation in map units (metres only in the odometry mode).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "absl/status/status.h"

namespace signmap::vslam {

struct VisualOnlyOptions {
  bool enabled = false;         // false: wheel odometry is the prior and the scale
  int init_min_frames = 5;      // frames between the init reference and the current one
  double init_median_depth = 1.0;  // median depth of the initial points [map units]

  absl::Status Validate() const;  // INVALID_ARGUMENT naming the field
};

// Constant-velocity prediction of the camera pose T_map_camera.
class ConstantVelocityModel {
 public:
  // The predicted pose for the next frame; identity before any Update.
  Eigen::Isometry3d Predict() const;
  // The pose given to the frame just processed, and whether it was tracked
  // (OK). A velocity is kept only between two consecutive OK frames.
  void Update(const Eigen::Isometry3d& T_map_camera, bool tracked);
  void Reset();  // forget the velocity (the last pose stays)
  bool has_velocity() const { return velocity_.has_value(); }

 private:
  std::optional<Eigen::Isometry3d> last_;
  bool last_tracked_ = false;
  std::optional<Eigen::Isometry3d> velocity_;  // T_c(k-1)_c(k)
};

// Scale factor s such that the median z of the selected points × s equals
// median_depth; 1 when no point is selected or the median is not positive.
// points_c: positions in the first camera; selected[i] picks points_c[i].
double MedianDepthScale(const std::vector<Eigen::Vector3d>& points_c,
                        const std::vector<bool>& selected, double median_depth);

}  // namespace signmap::vslam
