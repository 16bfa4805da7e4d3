// Viewpoints for looking at a doorplate: where a robot on the corridor stands
// to read the plate of a given door, and the camera pan that centres it.
// Used by `signmap sim render --door ID` and by evaluations that sample
// door-area frames.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/sim/camera.h"
#include "libs/sim/world.h"

namespace signmap::sim {

struct PlateViewpoint {
  int door_index = -1;
  Pose2D T_map_base;     // robot pose: in front of the plate, heading along the wall
  double pan_rad = 0.0;  // camera pan (CameraMount::pan_rad) that centres the plate
  double tilt_rad = 0.0; // camera tilt (CameraMount::tilt_rad) that centres the plate
};

// The camera pan [rad] that points a camera at `mount` on a robot at
// `T_map_base` toward the point `target_map` (x, y in map; height ignored).
double PanToward(const Pose2D& T_map_base, const CameraMount& mount,
                 const Eigen::Vector2d& target_map);

// A robot pose in front of door `door_id`'s plate: on the line through the
// plate centre along the plate normal, `standoff_m` from the wall, or half-way
// to the opposite wall when that is nearer; heading along the wall (the plate
// normal turned by -90°). NOT_FOUND for an unknown door id,
// FAILED_PRECONDITION when that door has no plate.
absl::StatusOr<PlateViewpoint> ViewpointForPlate(const World& world, const std::string& door_id,
                                                 const CameraMount& mount,
                                                 double standoff_m = 1.0);

}  // namespace signmap::sim
