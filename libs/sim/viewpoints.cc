#include "libs/sim/viewpoints.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace signmap::sim {

double PanToward(const Pose2D& T_map_base, const CameraMount& mount,
                 const Eigen::Vector2d& target_map) {
  const Eigen::Vector2d cam = T_map_base.Apply({mount.x_m, mount.y_m});
  const Eigen::Vector2d d = target_map - cam;
  return Pose2D::NormalizeAngle(std::atan2(d.y(), d.x()) - T_map_base.yaw_rad);
}

absl::StatusOr<PlateViewpoint> ViewpointForPlate(const World& world, const std::string& door_id,
                                                 const CameraMount& mount, double standoff_m) {
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& door = world.doors[i];
    if (door.id != door_id) continue;
    if (!door.plate) {
      return absl::FailedPreconditionError(absl::StrCat("door ", door_id, " has no plate"));
    }
    const Eigen::Vector2d n = door.normal;
    const Eigen::Vector2d t(-n.y(), n.x());
    const Eigen::Vector2d plate = door.center + door.plate->offset_m * t;
    // Free distance from the wall along the normal (1 cm steps; walls are axis-aligned).
    double free_m = 0.0;
    while (free_m < 50.0 && IsFree(world, plate + (free_m + 0.01) * n)) free_m += 0.01;
    const double d = std::min(standoff_m, 0.5 * free_m);
    PlateViewpoint v;
    v.door_index = static_cast<int>(i);
    const Eigen::Vector2d p = plate + d * n;
    v.T_map_base = {p.x(), p.y(), std::atan2(-t.y(), -t.x())};
    // The robot heads against the plate's tangent, so the plate is on its left
    // or right; step back so the camera (mounted forward) sits in front of it.
    const Eigen::Vector2d heading(std::cos(v.T_map_base.yaw_rad), std::sin(v.T_map_base.yaw_rad));
    const Eigen::Vector2d base = p - mount.x_m * heading;
    v.T_map_base.x_m = base.x();
    v.T_map_base.y_m = base.y();
    v.pan_rad = PanToward(v.T_map_base, mount, plate);
    const Eigen::Vector2d cam = v.T_map_base.Apply({mount.x_m, mount.y_m});
    v.tilt_rad = std::atan2(door.plate->center_height_m - mount.height_m, (plate - cam).norm());
    return v;
  }
  return absl::NotFoundError(absl::StrCat("no door \"", door_id, "\" in world \"", world.name, "\""));
}

}  // namespace signmap::sim
