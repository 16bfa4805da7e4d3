#include "libs/laser/laser_localizer.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "libs/laser/scan_points.h"

namespace signmap::laser {
namespace {

bool Finite(const Pose2D& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad);
}

}  // namespace

absl::Status LaserLocalizerOptions::Validate() const {
  if (absl::Status st = matcher.Validate(); !st.ok()) return st;
  if (!Finite(T_base_laser)) return absl::InvalidArgumentError("options.T_base_laser: not finite");
  for (auto [name, v] : {std::pair<const char*, double>{"likelihood_sigma_m", likelihood_sigma_m},
                         {"max_match_range_m", max_match_range_m}}) {
    if (!(std::isfinite(v) && v > 0)) {
      return absl::InvalidArgumentError(absl::StrCat("options.", name, ": must be > 0"));
    }
  }
  if (!(min_match_score >= 0 && min_match_score <= 1)) {
    return absl::InvalidArgumentError("options.min_match_score: must be in [0, 1]");
  }
  if (occupied_min < 1 || occupied_min > 100) {
    return absl::InvalidArgumentError("options.occupied_min: must be in [1, 100]");
  }
  if (lost_after_scans < 1) {
    return absl::InvalidArgumentError("options.lost_after_scans: must be >= 1");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<LaserLocalizer>> LaserLocalizer::Create(
    const datasets::OccupancyGrid& map, const Pose2D& initial_T_map_base,
    const LaserLocalizerOptions& options, std::unique_ptr<ScanMatcher> matcher) {
  if (absl::Status st = options.Validate(); !st.ok()) return st;
  if (map.width <= 0 || map.height <= 0 ||
      map.cells.size() != static_cast<size_t>(map.width) * map.height) {
    return absl::InvalidArgumentError(absl::StrCat(
        "map.cells: ", map.cells.size(), " values for a ", map.width, " x ", map.height, " grid"));
  }
  if (!(std::isfinite(map.resolution_m) && map.resolution_m > 0)) {
    return absl::InvalidArgumentError("map.resolution_m: must be > 0");
  }
  if (!Finite(map.origin)) return absl::InvalidArgumentError("map.origin: not finite");
  // LikelihoodField is axis-aligned with the map frame.
  if (std::abs(map.origin.yaw_rad) > 1e-9) {
    return absl::InvalidArgumentError("map.origin.yaw_rad: rotated grids are not supported");
  }
  if (!Finite(initial_T_map_base)) {
    return absl::InvalidArgumentError("initial_T_map_base: not finite");
  }
  LikelihoodField field =
      LikelihoodField::FromOccupancyGrid(map, options.likelihood_sigma_m, options.occupied_min);
  bool any_obstacle = false;
  for (int8_t c : map.cells) any_obstacle |= c >= options.occupied_min;
  if (!any_obstacle || field.num_cells() == 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("map: no cell is occupied (>= ", options.occupied_min, "%)"));
  }
  if (!matcher) {
    absl::StatusOr<CorrelativeScanMatcher> m = CorrelativeScanMatcher::Create(options.matcher);
    if (!m.ok()) return m.status();
    matcher = std::make_unique<CorrelativeScanMatcher>(*std::move(m));
  }
  return std::unique_ptr<LaserLocalizer>(
      new LaserLocalizer(options, std::move(field), std::move(matcher), initial_T_map_base));
}

absl::StatusOr<LocalizationUpdate> LaserLocalizer::AddScan(const LaserScan& scan,
                                                           const Pose2D& T_odom_base) {
  if (absl::Status st = ValidateScan(scan); !st.ok()) return st;
  if (!Finite(T_odom_base)) return absl::InvalidArgumentError("T_odom_base: not finite");
  // The first scan anchors odom in the map at the initial pose.
  const Pose2D T_map_odom = num_scans_ == 0 ? initial_ * T_odom_base.Inverse() : T_map_odom_;
  const Pose2D& T_bl = options_.T_base_laser;
  LocalizationUpdate update;
  Pose2D T_map_base = T_map_odom * T_odom_base;
  if (std::optional<ScanMatchResult> match =
          MatchScan(*matcher_, field_, scan, options_.max_match_range_m, T_map_base * T_bl)) {
    update.match = *match;
    if (AcceptMatch(*match, options_.min_match_score)) {
      T_map_base = match->T_map_laser * T_bl.Inverse();
      update.matched = true;
    }
  }
  T_map_base_ = T_map_base;
  T_map_odom_ = T_map_base * T_odom_base.Inverse();
  ++num_scans_;
  if (update.matched) {
    ++num_matched_;
    consecutive_rejected_ = 0;
  } else {
    ++consecutive_rejected_;
  }
  update.T_map_base = T_map_base;
  update.consecutive_rejected = consecutive_rejected_;
  update.lost = lost();
  return update;
}

}  // namespace signmap::laser
