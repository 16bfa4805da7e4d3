// LaserSlam2D: incremental 2D laser SLAM without loop closure — odometry as
// the motion prior, scan-to-map matching (any ScanMatcher; the correlative one
// by default) against a likelihood field of the growing occupancy grid, and
// grid updates at the corrected pose. The front end of the slam-service's
// laser part; drift over long loops is not removed (no pose graph).
//
// Frames (REP-105): odometry gives T_odom_base; the result is T_map_base and
// T_map_odom, with map = odom at the first scan. The laser sits at
// options.T_base_laser in base_link. Metres, radians.
//
// Per scan: prior = T_map_odom ∘ T_odom_base ∘ T_base_laser; match; if the
// score is at least min_match_score (and not much worse than the prior's)
// the match replaces the prior and T_map_odom absorbs the correction;
// otherwise odometry is trusted. The scan is inserted into the grid when the
// robot moved map_update_distance_m or turned map_update_angle_rad since the
// last insertion; the field is rebuilt after each insertion, around the robot.
//
// Not thread-safe (one instance per robot session).
#pragma once

#include <memory>
#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/laser/occupancy_grid_mapper.h"
#include "libs/laser/scan_matcher.h"

namespace signmap::laser {

struct LaserSlam2DOptions {
  OccupancyGridMapperOptions grid;
  CorrelativeScanMatcherOptions matcher;
  Pose2D T_base_laser;               // laser mount in base_link
  double likelihood_sigma_m = 0.08;  // field width: ~1.5 cells, plus sensor noise
  // The field covers ± this around the robot (clipped to the map): the
  // matching range plus the search window.
  double field_radius_m = 14.0;
  double max_match_range_m = 12.0;  // returns used for matching
  double min_match_score = 0.25;    // mean field value; below, odometry is used
  // Grid insertion (GMapping's linearUpdate / angularUpdate).
  double map_update_distance_m = 0.2;
  double map_update_angle_rad = 0.1;
  absl::Status Validate() const;
};

struct SlamUpdate {
  Pose2D T_map_base;
  bool matched = false;                  // the scan match was accepted
  bool inserted = false;                 // the scan went into the grid
  std::optional<ScanMatchResult> match;  // when matching ran
};

class LaserSlam2D {
 public:
  // `matcher` may be null: a CorrelativeScanMatcher with options.matcher.
  // INVALID_ARGUMENT for bad options.
  static absl::StatusOr<std::unique_ptr<LaserSlam2D>> Create(
      const LaserSlam2DOptions& options = {}, std::unique_ptr<ScanMatcher> matcher = nullptr);

  // One scan with the odometry pose at its stamp. Errors: INVALID_ARGUMENT
  // for a bad scan ("scan.…") or a non-finite pose ("T_odom_base: …"); the
  // state is then unchanged.
  absl::StatusOr<SlamUpdate> AddScan(const LaserScan& scan, const Pose2D& T_odom_base);

  const Pose2D& T_map_base() const { return T_map_base_; }
  const Pose2D& T_map_odom() const { return T_map_odom_; }
  const OccupancyGridMapper& map() const { return mapper_; }
  int64_t num_scans() const { return num_scans_; }
  int64_t num_matched() const { return num_matched_; }

 private:
  LaserSlam2D(const LaserSlam2DOptions& o, OccupancyGridMapper mapper,
              std::unique_ptr<ScanMatcher> matcher)
      : options_(o), mapper_(std::move(mapper)), matcher_(std::move(matcher)) {}
  void RebuildField();

  LaserSlam2DOptions options_;
  OccupancyGridMapper mapper_;
  std::unique_ptr<ScanMatcher> matcher_;
  LikelihoodField field_;
  Pose2D T_map_odom_, T_map_base_, last_insert_;
  bool has_insert_ = false;
  int64_t num_scans_ = 0, num_matched_ = 0;
};

}  // namespace signmap::laser
