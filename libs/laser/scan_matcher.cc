#include "libs/laser/scan_matcher.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "libs/laser/occupancy_grid_mapper.h"
#include "libs/laser/scan_points.h"

namespace signmap::laser {
namespace {

constexpr int kDefaultPoolRadius = 2;  // matches coarse_factor 4 (±2 cells)

}  // namespace

LikelihoodField LikelihoodField::FromObstacles(const cv::Mat& obstacle_u8,
                                               const Eigen::Vector2d& origin, double res,
                                               double sigma_m) {
  LikelihoodField f;
  f.resolution_m_ = res;
  f.origin_m_ = origin;
  if (obstacle_u8.empty() || cv::countNonZero(obstacle_u8) == 0) return f;
  cv::Mat free_u8 = 255 - obstacle_u8;  // distanceTransform measures to the zero pixels
  cv::Mat dist;
  cv::distanceTransform(free_u8, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const float k = static_cast<float>(-0.5 * res * res / (sigma_m * sigma_m));
  cv::Mat d2 = dist.mul(dist);
  cv::exp(d2 * k, f.values_);
  f.pool_radius_ = kDefaultPoolRadius;
  const int size = 2 * f.pool_radius_ + 1;
  cv::dilate(f.values_, f.pooled_, cv::getStructuringElement(cv::MORPH_RECT, {size, size}));
  return f;
}

LikelihoodField LikelihoodField::FromMapper(const OccupancyGridMapper& grid,
                                            const Eigen::Vector2d& min_map,
                                            const Eigen::Vector2d& max_map, double sigma_m,
                                            double occupied_log_odds) {
  Eigen::Vector2d origin;
  const cv::Mat lo = grid.LogOddsWindow(min_map, max_map, &origin);
  if (lo.empty()) {
    LikelihoodField f;
    f.resolution_m_ = grid.resolution_m();
    return f;
  }
  cv::Mat obstacles;
  cv::threshold(lo, obstacles, occupied_log_odds, 255, cv::THRESH_BINARY);
  obstacles.convertTo(obstacles, CV_8U);
  return FromObstacles(obstacles, origin, grid.resolution_m(), sigma_m);
}

LikelihoodField LikelihoodField::FromOccupancyGrid(const datasets::OccupancyGrid& grid,
                                                   double sigma_m, int occupied_min) {
  cv::Mat obstacles(grid.height, grid.width, CV_8U, cv::Scalar(0));
  for (int r = 0; r < grid.height; ++r) {
    for (int c = 0; c < grid.width; ++c) {
      if (grid.At(c, r) >= occupied_min) obstacles.at<uint8_t>(r, c) = 255;
    }
  }
  return FromObstacles(obstacles, {grid.origin.x_m, grid.origin.y_m}, grid.resolution_m, sigma_m);
}

double LikelihoodField::At(const Eigen::Vector2d& p) const {
  if (values_.empty()) return 0.0;
  const int c = static_cast<int>(std::floor((p.x() - origin_m_.x()) / resolution_m_));
  const int r = static_cast<int>(std::floor((p.y() - origin_m_.y()) / resolution_m_));
  if (c < 0 || r < 0 || c >= values_.cols || r >= values_.rows) return 0.0;
  return values_.at<float>(r, c);
}

double LikelihoodField::Interpolate(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  gradient->setZero();
  if (values_.empty()) return 0.0;
  // Values sit at cell centres.
  const double u = (p.x() - origin_m_.x()) / resolution_m_ - 0.5;
  const double v = (p.y() - origin_m_.y()) / resolution_m_ - 0.5;
  const int c = static_cast<int>(std::floor(u)), r = static_cast<int>(std::floor(v));
  if (c < 0 || r < 0 || c + 1 >= values_.cols || r + 1 >= values_.rows) return 0.0;
  const double fu = u - c, fv = v - r;
  const double v00 = values_.at<float>(r, c), v10 = values_.at<float>(r, c + 1);
  const double v01 = values_.at<float>(r + 1, c), v11 = values_.at<float>(r + 1, c + 1);
  const double bottom = v00 + fu * (v10 - v00), top = v01 + fu * (v11 - v01);
  gradient->x() = ((1 - fv) * (v10 - v00) + fv * (v11 - v01)) / resolution_m_;
  gradient->y() = (top - bottom) / resolution_m_;
  return bottom + fv * (top - bottom);
}

absl::Status CorrelativeScanMatcherOptions::Validate() const {
  auto bad = [](const char* field, const char* msg) {
    return absl::InvalidArgumentError(absl::StrCat("options.", field, ": ", msg));
  };
  if (!(linear_window_m >= 0 && std::isfinite(linear_window_m))) {
    return bad("linear_window_m", "must be >= 0");
  }
  if (!(angular_window_rad >= 0 && angular_window_rad <= M_PI)) {
    return bad("angular_window_rad", "must be in [0, pi]");
  }
  if (!(angular_step_rad > 0 && std::isfinite(angular_step_rad))) {
    return bad("angular_step_rad", "must be > 0");
  }
  if (coarse_factor < 1) return bad("coarse_factor", "must be >= 1");
  if (coarse_candidates < 1) return bad("coarse_candidates", "must be >= 1");
  if (!(translation_prior_stddev_m >= 0) || !(rotation_prior_stddev_rad >= 0)) {
    return bad("translation_prior_stddev_m", "prior stddevs must be >= 0 (0 = off)");
  }
  if (refine_iterations < 0) return bad("refine_iterations", "must be >= 0");
  if (!(point_spacing_m >= 0)) return bad("point_spacing_m", "must be >= 0");
  if (max_points < 3) return bad("max_points", "must be >= 3");
  return absl::OkStatus();
}

absl::StatusOr<CorrelativeScanMatcher> CorrelativeScanMatcher::Create(
    const CorrelativeScanMatcherOptions& o) {
  if (absl::Status st = o.Validate(); !st.ok()) return st;
  return CorrelativeScanMatcher(o);
}

absl::StatusOr<ScanMatchResult> CorrelativeScanMatcher::Match(
    const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points_laser,
    const Pose2D& prior) const {
  const CorrelativeScanMatcherOptions& o = options_;
  if (!std::isfinite(prior.x_m) || !std::isfinite(prior.y_m) || !std::isfinite(prior.yaw_rad)) {
    return absl::InvalidArgumentError("prior_T_map_laser: not finite");
  }
  if (field.num_cells() == 0) {
    return absl::FailedPreconditionError(
        "likelihood field is empty (no obstacles in the map window)");
  }
  std::vector<Eigen::Vector2d> pts = VoxelFilter(points_laser, o.point_spacing_m);
  if (static_cast<int>(pts.size()) > o.max_points) {
    std::vector<Eigen::Vector2d> kept;
    const double step = static_cast<double>(pts.size()) / o.max_points;
    for (int i = 0; i < o.max_points; ++i) kept.push_back(pts[static_cast<size_t>(i * step)]);
    pts.swap(kept);
  }
  if (pts.size() < 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("points_laser: ", pts.size(), " usable points (need >= 3)"));
  }
  const int n = static_cast<int>(pts.size());
  const double res = field.resolution_m();
  const cv::Mat& values = field.values();
  const int cf = o.coarse_factor;
  cv::Mat pooled = field.pooled();
  if (cf / 2 != field.pool_radius_cells()) {
    const int size = 2 * (cf / 2) + 1;
    cv::dilate(values, pooled, cv::getStructuringElement(cv::MORPH_RECT, {size, size}));
  }
  const int L = static_cast<int>(std::ceil(o.linear_window_m / res));
  const int J = static_cast<int>(std::ceil(o.angular_window_rad / o.angular_step_rad));

  // Points rotated by prior yaw + j·step, as integer cells relative to the prior.
  std::vector<std::vector<Eigen::Vector2i>> cells(2 * J + 1);
  auto rotated = [&](int j) -> const std::vector<Eigen::Vector2i>& {
    std::vector<Eigen::Vector2i>& out = cells[j + J];
    if (!out.empty()) return out;
    const double a = prior.yaw_rad + j * o.angular_step_rad;
    const double c = std::cos(a), s = std::sin(a);
    out.resize(n);
    for (int i = 0; i < n; ++i) {
      const double x = prior.x_m + c * pts[i].x() - s * pts[i].y();
      const double y = prior.y_m + s * pts[i].x() + c * pts[i].y();
      out[i] = {static_cast<int>(std::floor((x - field.origin_m().x()) / res)),
                static_cast<int>(std::floor((y - field.origin_m().y()) / res))};
    }
    return out;
  };
  auto score = [&](const cv::Mat& m, const std::vector<Eigen::Vector2i>& cs, int dx, int dy) {
    double sum = 0;
    for (const Eigen::Vector2i& c : cs) {
      const int col = c.x() + dx, row = c.y() + dy;
      if (col >= 0 && row >= 0 && col < m.cols && row < m.rows) sum += m.at<float>(row, col);
    }
    return sum / n;
  };
  auto prior_factor = [&](int j, int dx, int dy) {
    double e = 0;
    if (o.translation_prior_stddev_m > 0) {
      e += (dx * dx + dy * dy) * res * res /
           (o.translation_prior_stddev_m * o.translation_prior_stddev_m);
    }
    if (o.rotation_prior_stddev_rad > 0) {
      const double da = j * o.angular_step_rad / o.rotation_prior_stddev_rad;
      e += da * da;
    }
    return std::exp(-0.5 * e);
  };

  struct Candidate {
    double score;
    int j, dx, dy;
  };
  // Coarse level.
  std::vector<Candidate> coarse;
  const int Lc = (L + cf - 1) / cf, Jc = (J + cf - 1) / cf;
  for (int jc = -Jc; jc <= Jc; ++jc) {
    const int j = std::clamp(jc * cf, -J, J);
    const auto& cs = rotated(j);
    for (int ky = -Lc; ky <= Lc; ++ky) {
      for (int kx = -Lc; kx <= Lc; ++kx) {
        const int dx = std::clamp(kx * cf, -L, L), dy = std::clamp(ky * cf, -L, L);
        coarse.push_back({score(pooled, cs, dx, dy) * prior_factor(j, dx, dy), j, dx, dy});
      }
    }
  }
  const int k = std::min<int>(o.coarse_candidates, static_cast<int>(coarse.size()));
  std::partial_sort(coarse.begin(), coarse.begin() + k, coarse.end(),
                    [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  // Fine level around the best coarse cells.
  Candidate best{-1, 0, 0, 0};
  const int h = cf / 2;
  for (int c = 0; c < k; ++c) {
    const Candidate& cc = coarse[c];
    for (int j = std::max(-J, cc.j - h); j <= std::min(J, cc.j + h); ++j) {
      const auto& cs = rotated(j);
      for (int dy = std::max(-L, cc.dy - h); dy <= std::min(L, cc.dy + h); ++dy) {
        for (int dx = std::max(-L, cc.dx - h); dx <= std::min(L, cc.dx + h); ++dx) {
          const double s = score(values, cs, dx, dy) * prior_factor(j, dx, dy);
          if (s > best.score) best = {s, j, dx, dy};
        }
      }
    }
  }
  ScanMatchResult result;
  result.num_points = n;
  result.prior_score = score(values, rotated(0), 0, 0);
  Pose2D pose{prior.x_m + best.dx * res, prior.y_m + best.dy * res,
              Pose2D::NormalizeAngle(prior.yaw_rad + best.j * o.angular_step_rad)};

  // Gauss–Newton on the interpolated field: minimise Σ (1 − M(T p))².
  auto evaluate = [&](const Pose2D& T, Eigen::Matrix3d* H, Eigen::Vector3d* b) {
    const double c = std::cos(T.yaw_rad), s = std::sin(T.yaw_rad);
    double sum = 0;
    if (H) H->setZero(), b->setZero();
    for (const Eigen::Vector2d& p : pts) {
      Eigen::Vector2d grad;
      const Eigen::Vector2d q(T.x_m + c * p.x() - s * p.y(), T.y_m + s * p.x() + c * p.y());
      const double m = field.Interpolate(q, &grad);
      sum += m;
      if (!H) continue;
      const Eigen::Vector3d g(
          grad.x(), grad.y(),
          grad.x() * (-s * p.x() - c * p.y()) + grad.y() * (c * p.x() - s * p.y()));
      *H += g * g.transpose();
      *b += g * (1.0 - m);
    }
    return sum / n;
  };
  Eigen::Matrix3d H;
  Eigen::Vector3d b;
  double current = evaluate(pose, &H, &b);
  if (o.refine) {
    for (int it = 0; it < o.refine_iterations; ++it) {
      Eigen::Matrix3d Hd = H;
      Hd.diagonal().array() += 1e-6 * std::max(1e-9, H.trace());
      const Eigen::Vector3d delta = Hd.ldlt().solve(b);
      if (!delta.allFinite()) break;
      const Pose2D next{pose.x_m + delta.x(), pose.y_m + delta.y(),
                        Pose2D::NormalizeAngle(pose.yaw_rad + delta.z())};
      Eigen::Matrix3d Hn;
      Eigen::Vector3d bn;
      const double value = evaluate(next, &Hn, &bn);
      // Stay inside the search window: GN must not jump to another basin.
      const bool inside = std::abs(next.x_m - prior.x_m) <= o.linear_window_m + res &&
                          std::abs(next.y_m - prior.y_m) <= o.linear_window_m + res &&
                          std::abs(Pose2D::NormalizeAngle(next.yaw_rad - prior.yaw_rad)) <=
                              o.angular_window_rad + o.angular_step_rad;
      if (!(value > current) || !inside) break;
      pose = next, current = value, H = Hn, b = bn;
      if (delta.head<2>().norm() < 1e-4 && std::abs(delta.z()) < 1e-5) break;
    }
  }
  result.T_map_laser = pose;
  result.score = current;
  double rss = 0;
  {
    const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
    for (const Eigen::Vector2d& p : pts) {
      const double m =
          field.At({pose.x_m + c * p.x() - s * p.y(), pose.y_m + s * p.x() + c * p.y()});
      rss += (1 - m) * (1 - m);
    }
  }
  Eigen::Matrix3d Hd = H;
  Hd.diagonal().array() += 1e-9 + 1e-6 * H.trace();
  result.covariance = Hd.inverse() * (rss / std::max(1, n - 3));
  return result;
}

std::optional<ScanMatchResult> MatchScan(const ScanMatcher& matcher, const LikelihoodField& field,
                                         const LaserScan& scan, double max_range_m,
                                         const Pose2D& prior_T_map_laser) {
  const std::vector<Eigen::Vector2d> points = ScanToPoints(scan, max_range_m);
  if (points.size() < 3) return std::nullopt;
  absl::StatusOr<ScanMatchResult> match = matcher.Match(field, points, prior_T_map_laser);
  if (!match.ok()) return std::nullopt;
  return *match;
}

}  // namespace signmap::laser
