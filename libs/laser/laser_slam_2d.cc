#include "libs/laser/laser_slam_2d.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "libs/laser/scan_points.h"

namespace signmap::laser {

absl::Status LaserSlam2DOptions::Validate() const {
  if (absl::Status st = grid.Validate(); !st.ok()) return st;
  if (absl::Status st = matcher.Validate(); !st.ok()) return st;
  for (auto [name, v] : {std::pair<const char*, double>{"likelihood_sigma_m", likelihood_sigma_m},
                         {"field_radius_m", field_radius_m},
                         {"max_match_range_m", max_match_range_m}}) {
    if (!(std::isfinite(v) && v > 0)) {
      return absl::InvalidArgumentError(absl::StrCat("options.", name, ": must be > 0"));
    }
  }
  if (!(min_match_score >= 0 && min_match_score <= 1)) {
    return absl::InvalidArgumentError("options.min_match_score: must be in [0, 1]");
  }
  if (!(map_update_distance_m >= 0) || !(map_update_angle_rad >= 0)) {
    return absl::InvalidArgumentError("options.map_update_distance_m / angle: must be >= 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<LaserSlam2D>> LaserSlam2D::Create(
    const LaserSlam2DOptions& options, std::unique_ptr<ScanMatcher> matcher) {
  if (absl::Status st = options.Validate(); !st.ok()) return st;
  absl::StatusOr<OccupancyGridMapper> mapper = OccupancyGridMapper::Create(options.grid);
  if (!mapper.ok()) return mapper.status();
  if (!matcher) {
    absl::StatusOr<CorrelativeScanMatcher> m = CorrelativeScanMatcher::Create(options.matcher);
    if (!m.ok()) return m.status();
    matcher = std::make_unique<CorrelativeScanMatcher>(*std::move(m));
  }
  return std::unique_ptr<LaserSlam2D>(
      new LaserSlam2D(options, *std::move(mapper), std::move(matcher)));
}

void LaserSlam2D::RebuildField() {
  const Eigen::Vector2d c(T_map_base_.x_m, T_map_base_.y_m);
  const Eigen::Vector2d r(options_.field_radius_m, options_.field_radius_m);
  field_ = LikelihoodField::FromMapper(mapper_, c - r, c + r, options_.likelihood_sigma_m);
}

absl::StatusOr<SlamUpdate> LaserSlam2D::AddScan(const LaserScan& scan, const Pose2D& T_odom_base) {
  if (absl::Status st = ValidateScan(scan); !st.ok()) return st;
  if (!std::isfinite(T_odom_base.x_m) || !std::isfinite(T_odom_base.y_m) ||
      !std::isfinite(T_odom_base.yaw_rad)) {
    return absl::InvalidArgumentError("T_odom_base: not finite");
  }
  SlamUpdate update;
  const Pose2D& T_bl = options_.T_base_laser;
  Pose2D T_map_base = T_map_odom_ * T_odom_base;
  if (num_scans_ > 0 && field_.num_cells() > 0) {
    if (std::optional<ScanMatchResult> match =
            MatchScan(*matcher_, field_, scan, options_.max_match_range_m, T_map_base * T_bl)) {
      update.match = *match;
      if (AcceptMatch(*match, options_.min_match_score)) {
        T_map_base = match->T_map_laser * T_bl.Inverse();
        update.matched = true;
        ++num_matched_;
      }
    }
  }
  T_map_base_ = T_map_base;
  T_map_odom_ = T_map_base * T_odom_base.Inverse();
  const bool moved =
      !has_insert_ ||
      std::hypot(T_map_base.x_m - last_insert_.x_m, T_map_base.y_m - last_insert_.y_m) >=
          options_.map_update_distance_m ||
      std::abs(Pose2D::NormalizeAngle(T_map_base.yaw_rad - last_insert_.yaw_rad)) >=
          options_.map_update_angle_rad;
  if (moved) {
    if (absl::Status st = mapper_.InsertScan(scan, T_map_base * T_bl); !st.ok()) return st;
    last_insert_ = T_map_base;
    has_insert_ = true;
    update.inserted = true;
    RebuildField();
  }
  ++num_scans_;
  update.T_map_base = T_map_base;
  return update;
}

}  // namespace signmap::laser
