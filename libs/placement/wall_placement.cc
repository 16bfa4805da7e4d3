#include "libs/placement/wall_placement.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace signmap::placement {
namespace {

// The unit ray through pixel (u, v) in the optical frame.
Eigen::Vector3d PixelRay(const cv::Point2f& px, const CameraIntrinsics& k) {
  double x = (px.x - k.cx) / k.fx, y = (px.y - k.cy) / k.fy;
  if (k.HasDistortion()) {
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    const std::vector<double> dist = {k.k1, k.k2, k.p1, k.p2, k.k3};
    std::vector<cv::Point2f> in = {px}, out;
    cv::undistortPoints(in, out, K, dist);
    x = out[0].x;
    y = out[0].y;
  }
  return Eigen::Vector3d(x, y, 1.0).normalized();
}

// 2D cross product.
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

cv::Point2f QuadCenter(const std::array<cv::Point2f, 4>& q) {
  return {(q[0].x + q[1].x + q[2].x + q[3].x) / 4.0f, (q[0].y + q[1].y + q[2].y + q[3].y) / 4.0f};
}

absl::StatusOr<WallPlacement> PlaceOnWall(const cv::Point2f& center_px,
                                          const CameraIntrinsics& intrinsics,
                                          const Eigen::Isometry3d& T_map_camera,
                                          const LaserScan& scan, const Pose2D& T_map_laser,
                                          const WallPlacementOptions& options) {
  if (!intrinsics.IsCalibrated()) {
    return absl::InvalidArgumentError("intrinsics: camera is not calibrated (fx, fy must be > 0)");
  }
  if (scan.ranges_m.empty()) return absl::InvalidArgumentError("scan.ranges_m: empty");
  const Eigen::Vector3d d = T_map_camera.linear() * PixelRay(center_px, intrinsics);
  const Eigen::Vector3d o = T_map_camera.translation();
  const Eigen::Vector2d o2 = o.head<2>(), d2 = d.head<2>();
  if (d2.norm() < 1e-6) return absl::NotFoundError(absl::StrCat(kNoWallHit, ": vertical ray"));

  // Scan points in map; NaN marks an invalid beam (REP-117 ±inf, NaN, or
  // outside [range_min, range_max]).
  const size_t n = scan.ranges_m.size();
  std::vector<Eigen::Vector2d> pts(n);
  std::vector<bool> valid(n, false);
  for (size_t i = 0; i < n; ++i) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r) || r < scan.range_min_m || r > scan.range_max_m) continue;
    const double a = scan.BeamAngle(i);
    pts[i] = T_map_laser.Apply(Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
    valid[i] = true;
  }
  // A full 360° scan closes on itself.
  const bool closed =
      std::abs(scan.angle_increment_rad * n - 2 * M_PI) < 1.5 * scan.angle_increment_rad;
  // The nearest crossing of the ray o2 + t·d2 (t > 0) with a segment between
  // adjacent valid beams: the range at the ray's bearing, linearly
  // interpolated between the two beams around it.
  double best_t = std::numeric_limits<double>::infinity();
  size_t best_i = 0;
  double best_s = 0;
  const size_t segments = closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const size_t j = (i + 1) % n;
    if (!valid[i] || !valid[j]) continue;
    const Eigen::Vector2d e = pts[j] - pts[i];
    if (e.norm() > options.max_point_gap_m) continue;
    const double den = Cross(d2, e);
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = pts[i] - o2;
    const double t = Cross(w, e) / den;   // along the ray
    const double s = Cross(w, d2) / den;  // along the segment, [0, 1] inside
    if (t > 0 && s >= 0 && s <= 1 && t < best_t) {
      best_t = t;
      best_i = i;
      best_s = s;
    }
  }
  if (!std::isfinite(best_t)) {
    return absl::NotFoundError(
        absl::StrCat(kNoWallHit, ": the ray crosses no joined scan segment"));
  }
  const Eigen::Vector2d hit = o2 + best_t * d2;
  const double range = best_t * d2.norm();
  if (range > options.max_range_m || range < options.min_range_m) {
    return absl::NotFoundError(absl::StrFormat("%s: wall at %.2f m", kOutOfRange, range));
  }
  WallPlacement out;
  out.range_m = range;
  out.position_m = Eigen::Vector3d(hit.x(), hit.y(), o.z() + best_t * d.z());

  // Line fit (PCA) to the contiguous valid points around the hit.
  std::vector<Eigen::Vector2d> fit;
  auto collect = [&](long start, int step) {
    for (long k = start, count = 0; count < static_cast<long>(n); k += step, ++count) {
      const size_t idx = static_cast<size_t>(((k % static_cast<long>(n)) + n) % n);
      if (!valid[idx] || (pts[idx] - hit).norm() > options.normal_fit_radius_m) break;
      if (!closed && (k < 0 || k >= static_cast<long>(n))) break;
      fit.push_back(pts[idx]);
    }
  };
  collect(static_cast<long>(best_i), -1);
  collect(static_cast<long>(best_i) + 1, +1);
  Eigen::Vector2d tangent = pts[(best_i + 1) % n] - pts[best_i];
  if (fit.size() >= 3) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : fit) mean += p;
    mean /= fit.size();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : fit) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    tangent = es.eigenvectors().col(1);  // largest eigenvalue: along the wall
    const Eigen::Vector2d nrm(-tangent.y(), tangent.x());
    double ss = 0;
    for (const auto& p : fit) ss += std::pow((p - mean).dot(nrm), 2);
    out.fit_rms_m = std::sqrt(ss / fit.size());
  }
  (void)best_s;
  out.fit_points = static_cast<int>(fit.size());
  Eigen::Vector2d nrm = Eigen::Vector2d(-tangent.y(), tangent.x()).normalized();
  if (nrm.dot(o2 - hit) < 0) nrm = -nrm;
  out.normal = Eigen::Vector3d(nrm.x(), nrm.y(), 0.0);
  return out;
}

}  // namespace signmap::placement
