#include "libs/vslam/camera.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <string>

#include "absl/strings/str_cat.h"

namespace signmap::vslam {

Eigen::Isometry3d IsometryFromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Re;
  T.translation() = te;
  return T;
}

absl::StatusOr<PinholeCamera> PinholeCamera::Create(const CameraIntrinsics& k) {
  if (!(k.fx > 0.0) || !std::isfinite(k.fx))
    return absl::InvalidArgumentError("camera: intrinsics.fx must be finite and > 0");
  if (!(k.fy > 0.0) || !std::isfinite(k.fy))
    return absl::InvalidArgumentError("camera: intrinsics.fy must be finite and > 0");
  if (!std::isfinite(k.cx) || !std::isfinite(k.cy))
    return absl::InvalidArgumentError("camera: intrinsics.cx/cy must be finite");
  for (double d : {k.k1, k.k2, k.p1, k.p2, k.k3}) {
    if (!std::isfinite(d))
      return absl::InvalidArgumentError("camera: distortion k1..k3/p1/p2 must be finite");
  }
  if (k.width_px < 64 || k.width_px > 8192 || k.height_px < 64 || k.height_px > 8192) {
    return absl::InvalidArgumentError(absl::StrCat("camera: image size ", k.width_px, "x",
                                                   k.height_px, " outside [64, 8192] px"));
  }
  PinholeCamera cam;
  cam.intrinsics_ = k;
  const double w = k.width_px, h = k.height_px;
  if (!k.HasDistortion()) {
    cam.min_x_ = 0;
    cam.max_x_ = w;
    cam.min_y_ = 0;
    cam.max_y_ = h;
    return cam;
  }
  // The undistorted border: undistort points along the four image edges.
  std::vector<cv::Point2f> edge;
  for (int i = 0; i <= 20; ++i) {
    const float a = static_cast<float>(i * w / 20.0), b = static_cast<float>(i * h / 20.0);
    edge.push_back({a, 0.f});
    edge.push_back({a, static_cast<float>(h)});
    edge.push_back({0.f, b});
    edge.push_back({static_cast<float>(w), b});
  }
  const std::vector<Eigen::Vector2d> u = cam.Undistort(edge);
  cam.min_x_ = cam.min_y_ = 1e9;
  cam.max_x_ = cam.max_y_ = -1e9;
  for (const Eigen::Vector2d& p : u) {
    cam.min_x_ = std::min(cam.min_x_, p.x());
    cam.max_x_ = std::max(cam.max_x_, p.x());
    cam.min_y_ = std::min(cam.min_y_, p.y());
    cam.max_y_ = std::max(cam.max_y_, p.y());
  }
  return cam;
}

cv::Mat PinholeCamera::K() const {
  return (cv::Mat_<double>(3, 3) << fx(), 0, cx(), 0, fy(), cy(), 0, 0, 1);
}

std::vector<Eigen::Vector2d> PinholeCamera::Undistort(
    const std::vector<cv::Point2f>& raw_px) const {
  std::vector<Eigen::Vector2d> out(raw_px.size());
  if (raw_px.empty()) return out;
  if (!intrinsics_.HasDistortion()) {
    for (size_t i = 0; i < raw_px.size(); ++i) out[i] = {raw_px[i].x, raw_px[i].y};
    return out;
  }
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << intrinsics_.k1, intrinsics_.k2,
                        intrinsics_.p1, intrinsics_.p2, intrinsics_.k3);
  std::vector<cv::Point2f> und;
  // P = K: the output is in undistorted pixels rather than normalized units.
  cv::undistortPoints(raw_px, und, K(), dist, cv::noArray(), K());
  for (size_t i = 0; i < und.size(); ++i) out[i] = {und[i].x, und[i].y};
  return out;
}

}  // namespace signmap::vslam
