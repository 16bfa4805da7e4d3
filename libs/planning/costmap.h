// A planning costmap built from an occupancy grid (nav_msgs/OccupancyGrid
// layout, libs/datasets/occupancy_map_io.h): obstacle cells, the robot disc
// inflated around them (lethal cells the robot's centre must not enter) and a
// clearance cost that decays with the distance to the nearest obstacle, so
// that paths keep to the middle of corridors. The start of the planner of the
// future navigation-service (DESIGN.md "Queries and navigation").
//
// Frames and units: the grid's map frame (REP-103), metres. Cell (col, row)
// covers [origin + col·res, origin + (col+1)·res) along x and likewise along
// y; row 0 is the lowest y. Only axis-aligned grids (origin yaw 0) are
// supported.
//
// Thread safety: a built Costmap is immutable; concurrent reads are safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/datasets/occupancy_map_io.h"

namespace signmap::planning {

struct CostmapOptions {
  // Radius of the robot's footprint disc [m] (libs/sim DiffDriveRobot: 0.20).
  double robot_radius_m = 0.20;
  // Extra distance kept from obstacles on top of the radius [m]: localization
  // and path-following errors.
  double inflation_margin_m = 0.05;
  // Beyond the lethal distance the step cost is raised by
  // clearance_weight · (1 − d / clearance_decay_m) for obstacle distances d
  // below clearance_decay_m [m]; 0 weight = shortest paths only.
  double clearance_decay_m = 0.9;
  double clearance_weight = 2.0;
  // Cells with occupancy >= this [%] are obstacles (map_server's
  // occupied_thresh 0.65, as slam-service reports it).
  int occupied_threshold_pct = 65;
  // Unknown cells (-1) are obstacles: the robot drives only where the map
  // saw free space. False = unknown is free space.
  bool unknown_is_obstacle = true;

  // INVALID_ARGUMENT naming the field for a negative or non-finite value or
  // a threshold outside [1, 100].
  absl::Status Validate() const;
};

// A grid cell index.
struct Cell {
  int col = 0;
  int row = 0;
  bool operator==(const Cell& o) const { return col == o.col && row == o.row; }
};

class Costmap {
 public:
  // Errors: INVALID_ARGUMENT for bad options, an empty grid, a cell count
  // that is not width × height, a non-positive resolution or a rotated
  // origin (field named in the message).
  static absl::StatusOr<Costmap> Build(const datasets::OccupancyGrid& grid,
                                       const CostmapOptions& options = {});

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution_m() const { return resolution_m_; }
  const CostmapOptions& options() const { return options_; }

  bool InBounds(const Cell& c) const {
    return c.col >= 0 && c.row >= 0 && c.col < width_ && c.row < height_;
  }
  // The cell containing `p_map` [m]; nullopt outside the grid.
  std::optional<Cell> CellAt(const Eigen::Vector2d& p_map) const;
  // The centre of a cell in the map frame [m].
  Eigen::Vector2d CellCenter(const Cell& c) const;
  // An obstacle cell (as thresholded, before inflation).
  bool IsObstacle(const Cell& c) const { return obstacle_[Index(c)] != 0; }
  // The robot's centre must not be here: closer than robot_radius_m +
  // inflation_margin_m to an obstacle (or an obstacle). Out of bounds = lethal.
  bool IsLethal(const Cell& c) const { return !InBounds(c) || clearance_m_[Index(c)] < lethal_m_; }
  // Distance from the cell centre to the nearest obstacle cell [m]
  // (+large when the grid has none).
  double ClearanceM(const Cell& c) const { return clearance_m_[Index(c)]; }
  // The step-cost factor >= 1 of entering a non-lethal cell (1 far from
  // obstacles, up to 1 + clearance_weight at the lethal border).
  double CostFactor(const Cell& c) const;
  // Lethal distance robot_radius_m + inflation_margin_m [m].
  double lethal_distance_m() const { return lethal_m_; }

 private:
  size_t Index(const Cell& c) const { return static_cast<size_t>(c.row) * width_ + c.col; }

  CostmapOptions options_;
  int width_ = 0, height_ = 0;
  double resolution_m_ = 0;
  Eigen::Vector2d origin_m_ = Eigen::Vector2d::Zero();
  double lethal_m_ = 0;
  std::vector<uint8_t> obstacle_;
  std::vector<float> clearance_m_;
};

}  // namespace signmap::planning
