#include "libs/laser/scan_points.h"

#include <cmath>
#include <limits>
#include <unordered_set>

#include "absl/strings/str_cat.h"

namespace signmap::laser {

BeamKind ClassifyBeam(const LaserScan& scan, size_t i) {
  const float r = scan.ranges_m[i];
  if (std::isnan(r)) return BeamKind::kError;
  if (r == std::numeric_limits<float>::infinity()) return BeamKind::kNoReturn;
  if (r == -std::numeric_limits<float>::infinity()) return BeamKind::kTooClose;
  if (r <= 0.0f) return BeamKind::kError;
  if (r < scan.range_min_m) return BeamKind::kTooClose;
  if (r > scan.range_max_m) return BeamKind::kNoReturn;
  return BeamKind::kValid;
}

bool IsFullTurn(const LaserScan& scan) {
  return scan.ranges_m.size() * scan.angle_increment_rad >=
         2.0 * M_PI - 0.5 * scan.angle_increment_rad;
}

absl::Status ValidateScan(const LaserScan& scan, std::string_view name) {
  auto error = [&](std::string_view field, auto&&... msg) {
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(name), ".", std::string(field), ": ", msg...));
  };
  const size_t n = scan.ranges_m.size();
  if (n == 0) return error("ranges_m", "empty");
  if (n > 100000) return error("ranges_m", n, " beams (at most 100000)");
  if (!scan.intensities.empty() && scan.intensities.size() != n) {
    return error("intensities", "has ", scan.intensities.size(), " values for ", n,
                 " ranges_m (must be empty or equal)");
  }
  if (!std::isfinite(scan.angle_increment_rad) || scan.angle_increment_rad <= 0) {
    return error("angle_increment_rad", "must be finite and > 0 (got ", scan.angle_increment_rad,
                 ")");
  }
  if (!std::isfinite(scan.angle_min_rad)) return error("angle_min_rad", "not finite");
  const double expected_max = scan.angle_min_rad + (n - 1) * scan.angle_increment_rad;
  if (!std::isfinite(scan.angle_max_rad) ||
      std::abs(scan.angle_max_rad - expected_max) > scan.angle_increment_rad * 1.001) {
    return error("angle_max_rad", scan.angle_max_rad, " does not match ", n,
                 " ranges_m: angle_min + (n-1)*angle_increment = ", expected_max);
  }
  if (!std::isfinite(scan.range_min_m) || scan.range_min_m < 0) {
    return error("range_min_m", "must be finite and >= 0 (got ", scan.range_min_m, ")");
  }
  if (!std::isfinite(scan.range_max_m) || scan.range_max_m <= scan.range_min_m) {
    return error("range_max_m", "must be finite and > range_min_m (got ", scan.range_max_m, ")");
  }
  if (n * scan.angle_increment_rad > 2.0 * M_PI + scan.angle_increment_rad) {
    return error("angle_increment_rad", n, " beams of ", scan.angle_increment_rad,
                 " rad cover more than one turn");
  }
  bool any_not_nan = false;
  for (float r : scan.ranges_m) {
    if (!std::isnan(r)) {
      any_not_nan = true;
      break;
    }
  }
  if (!any_not_nan) return error("ranges_m", "every beam is NaN");
  return absl::OkStatus();
}

std::vector<Eigen::Vector2d> ScanToPoints(const LaserScan& scan, double max_range_m,
                                          std::vector<int>* beam_index) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(scan.ranges_m.size());
  if (beam_index) beam_index->clear();
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    if (ClassifyBeam(scan, i) != BeamKind::kValid) continue;
    const double r = scan.ranges_m[i];
    if (r > max_range_m) continue;
    const double a = scan.BeamAngle(i);
    points.emplace_back(r * std::cos(a), r * std::sin(a));
    if (beam_index) beam_index->push_back(static_cast<int>(i));
  }
  return points;
}

std::vector<Eigen::Vector2d> VoxelFilter(const std::vector<Eigen::Vector2d>& points,
                                         double cell_m) {
  if (!(cell_m > 0)) return points;
  std::unordered_set<int64_t> seen;
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) {
    const int64_t cx = static_cast<int64_t>(std::floor(p.x() / cell_m));
    const int64_t cy = static_cast<int64_t>(std::floor(p.y() / cell_m));
    if (seen.insert((cx << 32) ^ (cy & 0xffffffff)).second) out.push_back(p);
  }
  return out;
}

}  // namespace signmap::laser
