// The simulator's 2D laser range finder: a 360° scanner like the RPLIDAR A2 of
// paper 000, cast exactly against the world's wall segments (ComputeWalls).
//
// Frames: the robot's base_link pose in `map`; the sensor sits at `mount` in
// base_link; the returned scan is in the sensor frame (beam 0 at angle_min,
// counter-clockwise, REP-103). Ranges follow REP-117: +inf = no return within
// range_max, -inf = closer than range_min. The scan is instantaneous (no motion
// distortion), so time_increment_s is 0.
//
// Intensities are in [0, 1]: the hit surface's reflectivity plus Gaussian
// noise. A beam that hits a wall within the horizontal extent of a doorplate
// gets the plate's laser_reflectivity (the plate's height is ignored — the
// 2D scan plane is treated as if it crossed every plate — so that the laser
// can flag plate candidates as real retro-reflective markers would).
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/sim/world.h"

namespace signmap::sim {

struct LaserOptions {
  int num_beams = 400;                 // 360° / 0.9° (RPLIDAR A2 at 10 Hz)
  double angle_min_rad = -M_PI;        // first beam; the scan covers a full turn
  double range_min_m = 0.15;           // RPLIDAR A2
  double range_max_m = 12.0;           // paper 000: 8–12 m
  double range_noise_stddev_m = 0.01;  // Gaussian, per beam
  double intensity_noise_stddev = 0.02;
  double wall_reflectivity = 0.4;         // painted wall
  double door_reflectivity = 0.5;         // door leaf (back of the recess)
  double recess_side_reflectivity = 0.4;  // door jambs
  double scan_rate_hz = 10.0;             // sets scan_time_s
  Pose2D mount;                           // sensor pose in base_link
  double mount_height_m = 0.20;           // scan plane above the floor (informational)
  uint64_t seed = 1;                      // with the scan index, seeds the noise

  // OK when every field is in range (beams > 0, 0 < range_min < range_max, …).
  absl::Status Validate() const;
};

// What a single ray hit.
struct LaserHit {
  double range_m = 0.0;  // exact distance along the ray [m]; +inf when nothing
  int segment = -1;      // index into walls(), -1 when nothing
  double reflectivity = 0.0;
};

// A laser in one world. Create precomputes the walls and a uniform grid over
// them; Scan and CastRay are then const and thread-safe. Copyable.
class LaserSimulator {
 public:
  static absl::StatusOr<LaserSimulator> Create(const World& world, const LaserOptions& options);

  // The scan of a robot whose base_link is at `T_map_base`. The noise is a pure
  // function of (options.seed, scan_index), so the same index gives the same
  // scan. `stamp_s` is copied into the scan.
  LaserScan Scan(const Pose2D& T_map_base, double stamp_s, uint64_t scan_index) const;

  // Exact, noise-free cast from `origin` [map] along the unit direction `dir`,
  // up to `max_range_m`.
  LaserHit CastRay(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                   double max_range_m) const;

  const std::vector<WallSegment>& walls() const { return walls_; }
  const LaserOptions& options() const { return options_; }

 private:
  struct PlateSpan {  // a plate's extent along a wall segment, as a parameter range
    double s0, s1, reflectivity;
  };
  LaserSimulator() = default;
  double Reflectivity(int segment, const Eigen::Vector2d& hit) const;

  LaserOptions options_;
  std::vector<WallSegment> walls_;
  std::vector<std::vector<PlateSpan>> plates_;  // per wall segment
  // Uniform grid of segment indices for ray traversal.
  double grid_x0_ = 0, grid_y0_ = 0, cell_m_ = 1.0;
  int grid_nx_ = 0, grid_ny_ = 0;
  std::vector<std::vector<int>> cells_;
};

}  // namespace signmap::sim
