// The pinhole camera model of the visual SLAM front end: CameraIntrinsics
// (plumb_bob) turned into an undistortion of keypoints and a projection of
// camera-frame points to UNDISTORTED pixels. Everything downstream of Frame
// (initializer, tracking, triangulation, bundle adjustment) works in
// undistorted pixel coordinates with the ideal pinhole K = [fx 0 cx; 0 fy cy;
// 0 0 1]. Camera optical frame: x right, y down, z forward [m].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"

namespace signmap::vslam {

// The transform of an OpenCV (rvec, tvec) pair, as cv::solvePnP returns it
// (Rodrigues rotation vector, translation [m]; both 3x1 CV_64F): x_c = R x_w + t.
Eigen::Isometry3d IsometryFromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec);

class PinholeCamera {
 public:
  // INVALID_ARGUMENT naming the field for an uncalibrated camera (fx or fy
  // <= 0), a non-finite parameter, or an image size outside [64, 8192] px.
  static absl::StatusOr<PinholeCamera> Create(const CameraIntrinsics& intrinsics);

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  double fx() const { return intrinsics_.fx; }
  double fy() const { return intrinsics_.fy; }
  double cx() const { return intrinsics_.cx; }
  double cy() const { return intrinsics_.cy; }
  // The 3x3 ideal pinhole matrix (CV_64F).
  cv::Mat K() const;

  // Raw (distorted) pixel positions → undistorted pixels (identity without
  // distortion).
  std::vector<Eigen::Vector2d> Undistort(const std::vector<cv::Point2f>& raw_px) const;

  // A camera-frame point [m] → undistorted pixel; z must be > 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_c) const {
    return {fx() * p_c.x() / p_c.z() + cx(), fy() * p_c.y() / p_c.z() + cy()};
  }
  // Undistorted pixel → normalized ray (x, y, 1).
  Eigen::Vector3d Unproject(const Eigen::Vector2d& uv) const {
    return {(uv.x() - cx()) / fx(), (uv.y() - cy()) / fy(), 1.0};
  }
  // Bounds of the undistorted image [px] (the undistorted image border).
  bool InImage(const Eigen::Vector2d& uv) const {
    return uv.x() >= min_x_ && uv.x() < max_x_ && uv.y() >= min_y_ && uv.y() < max_y_;
  }
  double min_x() const { return min_x_; }
  double max_x() const { return max_x_; }
  double min_y() const { return min_y_; }
  double max_y() const { return max_y_; }

 private:
  CameraIntrinsics intrinsics_;
  double min_x_ = 0, max_x_ = 0, min_y_ = 0, max_y_ = 0;
};

}  // namespace signmap::vslam
