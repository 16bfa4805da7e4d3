// Laser-scan basics shared by the corridor features, the occupancy grid mapper
// and the scan matcher: input validation, REP-117 beam classification and the
// conversion of a scan to 2D points.
//
// Frames: a LaserScan is in the sensor (laser) frame, REP-103: x forward,
// y left, beam i at angle_min + i * angle_increment, counter-clockwise.
// Units: metres, radians. Thread-safe (pure functions).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "libs/common/sensor_types.h"

namespace signmap::laser {

// What one beam reports (REP-117, plus the legacy codes many drivers use).
enum class BeamKind {
  kValid,     // finite, in [range_min, range_max]: a return
  kNoReturn,  // +inf, or a finite value above range_max (legacy "max range" code)
  kTooClose,  // -inf, or 0 < r < range_min: something is there, too close to measure
  kError,     // NaN, or r <= 0 (legacy 0 = "no measurement"): nothing is known
};

BeamKind ClassifyBeam(const LaserScan& scan, size_t i);

// True when `scan` covers a full turn (n * angle_increment >= 2π − increment/2),
// i.e. beam n−1 is adjacent to beam 0.
bool IsFullTurn(const LaserScan& scan);

// Checks what every algorithm here relies on. INVALID_ARGUMENT whose message
// starts with "<name>.<field>: ", e.g. "scan.ranges_m: empty":
//   ranges_m           empty, more than 100000 beams, or every beam NaN
//   intensities        non-empty with a size other than ranges_m's
//   angle_increment_rad not finite or <= 0
//   angle_min_rad      not finite
//   angle_max_rad      not finite or != angle_min + (n−1)·increment (± one increment:
//                      the beam count does not match the angle range)
//   range_min_m / range_max_m  not finite, range_min < 0 or range_max <= range_min
//   (coverage)         n · increment > 2π + increment (more than one turn)
absl::Status ValidateScan(const LaserScan& scan, std::string_view name = "scan");

// The valid returns as points in the sensor frame [m], optionally limited to
// ranges <= max_range_m, in beam order. `beam_index` (optional) receives the
// beam of each point.
std::vector<Eigen::Vector2d> ScanToPoints(
    const LaserScan& scan, double max_range_m = std::numeric_limits<double>::infinity(),
    std::vector<int>* beam_index = nullptr);

// Keeps at most one point per square cell of `cell_m` (the first in order),
// so that dense near-range returns do not dominate a matcher's score.
std::vector<Eigen::Vector2d> VoxelFilter(const std::vector<Eigen::Vector2d>& points, double cell_m);

}  // namespace signmap::laser
