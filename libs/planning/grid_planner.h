// A* on a Costmap (costmap.h): 8-connected grid search from a start to a goal
// point, cost = step length × the entered cell's cost factor (so paths keep
// their distance from walls), octile-distance heuristic (admissible, since
// every factor is >= 1), no corner cutting past lethal cells. The raw cell
// path is then shortened by line-of-sight shortcuts that never come closer
// to an obstacle than the raw path did over the stretch they replace.
//
// Frames and units: the costmap's map frame (REP-103), metres.
// Thread safety: pure functions of their arguments.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/planning/costmap.h"

namespace signmap::planning {

struct PlannerOptions {
  // A start or goal inside a lethal cell (e.g. a goal drawn next to a wall,
  // or a robot localised a little too close to one) is moved to the nearest
  // non-lethal cell within this distance [m]; farther = INVALID_ARGUMENT.
  double snap_radius_m = 0.5;
  // Replace the raw cell path by line-of-sight shortcuts (see above).
  bool simplify = true;
  // Stop the search after expanding this many cells (RESOURCE_EXHAUSTED);
  // 0 = no limit.
  long max_expansions = 0;

  absl::Status Validate() const;
};

struct PlannedPath {
  // Waypoints from the (snapped) start to the (snapped) goal, map frame [m];
  // the first is the start point as given when it was not snapped, the last
  // the goal point likewise. At least one (start == goal cell).
  std::vector<Eigen::Vector2d> waypoints_m;
  // Centres of the raw A* cells, start to goal [m].
  std::vector<Eigen::Vector2d> cell_path_m;
  double length_m = 0;         // polyline length of waypoints_m [m]
  double min_clearance_m = 0;  // least obstacle distance along cell_path_m [m]
  long expanded_cells = 0;     // A* expansions
  bool start_snapped = false, goal_snapped = false;
};

// Plans from `start_m` to `goal_m` (map frame). Errors: INVALID_ARGUMENT for
// bad options, a start or goal outside the grid or lethal beyond
// snap_radius_m (the message names "start" or "goal"); NOT_FOUND when no
// path exists; RESOURCE_EXHAUSTED past max_expansions.
absl::StatusOr<PlannedPath> PlanPath(const Costmap& costmap, const Eigen::Vector2d& start_m,
                                     const Eigen::Vector2d& goal_m,
                                     const PlannerOptions& options = {});

// True when the straight segment a → b (map frame) crosses only cells with
// clearance >= min_clearance_m (and inside the grid), sampled at a quarter
// cell.
bool SegmentIsClear(const Costmap& costmap, const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m,
                    double min_clearance_m);

}  // namespace signmap::planning
