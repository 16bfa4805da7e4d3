// Test-only helpers for libs/laser: driving a simulator tour and the ground
// truth derived from the world geometry (place classes, expected door events).
#pragma once

#include <string>
#include <vector>

#include "libs/common/sensor_types.h"
#include "libs/laser/corridor_features.h"
#include "libs/sim/laser.h"
#include "libs/sim/robot.h"
#include "libs/sim/world.h"

namespace signmap::laser::testing {

// A recorded drive: one entry per scan.
struct SimRun {
  std::vector<LaserScan> scans;
  std::vector<Pose2D> truth;  // T_map_base
  std::vector<Pose2D> odom;   // T_odom_base (odom = map at the start)
  std::vector<size_t> leg;    // index of the path segment being driven (0 = start → tour[0])
  std::vector<Eigen::Vector2d> path;  // start, tour...
};

// Drives world.tour from world.start with the pure-pursuit follower at 50 Hz
// and records a scan every scan_period_s. The laser is at base_link.
SimRun DriveTour(const sim::World& world, const sim::LaserOptions& laser,
                 const sim::RobotOptions& robot, double scan_period_s = 0.1,
                 double max_time_s = 2000.0);

// The place class at a true pose, derived from the world's free space with
// the same definitions and thresholds as ExtractCorridorFeatures (but from
// the rectangles, not from a scan):
//   corridor axis = long axis of the corridor space containing the robot
//   (the one closest to the heading if several; none → open area);
//   side gaps = where the point 2 cm behind a side wall line is free, probed
//   every 1 cm along the axis; a gap containing the robot's position is a
//   junction (deeper than a door, >= junction_min_width) or a door area
//   (a door recess, door_min..max wide); end = the first non-free point along
//   ±axis within corridor_end_distance_m.
PlaceClass TruePlaceClass(const sim::World& world, const Pose2D& T_map_base,
                          const CorridorFeatureOptions& options);

// A door the robot should report while driving path segment `leg`.
struct ExpectedDoor {
  int door_index = -1;
  size_t leg = 0;
  Side side = Side::kLeft;
};
// Doors on a wall parallel to a path segment, within max_lateral_m of it and
// with their centre strictly between its ends.
std::vector<ExpectedDoor> ExpectedDoors(const sim::World& world,
                                        const std::vector<Eigen::Vector2d>& path,
                                        double max_lateral_m = 1.5);

// Shared data folder (SIGNMAP_SHARED_DATA_DIR), or "" when absent.
std::string SharedDataDir();

}  // namespace signmap::laser::testing
