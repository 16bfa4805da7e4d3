// Laser ray casting: a uniform grid over the wall segments traversed with the
// Amanatides–Woo DDA, so a beam tests only the few segments near its path.
// Every cell keeps the segments whose (padded) box overlaps it; a hit found in
// a cell is accepted once the ray has left no nearer cell unvisited.
#include "libs/sim/laser.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"
#include "libs/sim/random.h"

namespace signmap::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCellM = 0.5;  // grid cell size: a few segments per cell in corridors

// Ray o + t d against segment a–b: t of the hit (> tiny), or +inf.
double IntersectSegment(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const WallSegment& s) {
  const Eigen::Vector2d e = s.b - s.a;
  const double denom = d.x() * e.y() - d.y() * e.x();
  if (std::abs(denom) < 1e-15) return kInf;  // parallel
  const Eigen::Vector2d w = s.a - o;
  const double t = (w.x() * e.y() - w.y() * e.x()) / denom;
  const double u = (w.x() * d.y() - w.y() * d.x()) / denom;
  if (t <= 1e-9 || u < -1e-12 || u > 1.0 + 1e-12) return kInf;
  return t;
}

}  // namespace

absl::Status LaserOptions::Validate() const {
  if (num_beams <= 0) return absl::InvalidArgumentError("laser.num_beams must be > 0");
  if (!(range_min_m >= 0 && range_max_m > range_min_m)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "laser: need 0 <= range_min_m < range_max_m (got %g, %g)", range_min_m, range_max_m));
  }
  if (!(range_noise_stddev_m >= 0) || !(intensity_noise_stddev >= 0)) {
    return absl::InvalidArgumentError("laser: noise standard deviations must be >= 0");
  }
  for (double r : {wall_reflectivity, door_reflectivity, recess_side_reflectivity}) {
    if (!(r >= 0 && r <= 1))
      return absl::InvalidArgumentError("laser: reflectivities must be in [0, 1]");
  }
  if (!(scan_rate_hz > 0)) return absl::InvalidArgumentError("laser.scan_rate_hz must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<LaserSimulator> LaserSimulator::Create(const World& world,
                                                      const LaserOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  LaserSimulator laser;
  laser.options_ = options;
  laser.walls_ = ComputeWalls(world);
  const auto& walls = laser.walls_;
  laser.plates_.resize(walls.size());
  for (size_t i = 0; i < walls.size(); ++i) {
    const WallSegment& s = walls[i];
    if (s.kind != SurfaceKind::kWall) continue;
    const double len = s.Length();
    const Eigen::Vector2d u = (s.b - s.a) / len;
    for (const Door& d : world.doors) {
      if (!d.plate || (d.normal - s.normal).norm() > 1e-9) continue;
      const Eigen::Vector2d c = PlateCenter(d, *d.plate);
      if (std::abs((c - s.a).dot(s.normal)) > 1e-6) continue;  // not on this wall line
      const double sc = (c - s.a).dot(u), half = 0.5 * d.plate->width_m;
      if (sc + half < 0 || sc - half > len) continue;
      laser.plates_[i].push_back({sc - half, sc + half, d.plate->laser_reflectivity});
    }
  }
  if (walls.empty()) return laser;
  double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
  for (const WallSegment& s : walls) {
    x0 = std::min({x0, s.a.x(), s.b.x()});
    y0 = std::min({y0, s.a.y(), s.b.y()});
    x1 = std::max({x1, s.a.x(), s.b.x()});
    y1 = std::max({y1, s.a.y(), s.b.y()});
  }
  laser.cell_m_ = kCellM;
  laser.grid_x0_ = x0 - kCellM;
  laser.grid_y0_ = y0 - kCellM;
  laser.grid_nx_ = static_cast<int>(std::ceil((x1 - x0) / kCellM)) + 2;
  laser.grid_ny_ = static_cast<int>(std::ceil((y1 - y0) / kCellM)) + 2;
  laser.cells_.assign(static_cast<size_t>(laser.grid_nx_) * laser.grid_ny_, {});
  constexpr double kPad = 1e-6;
  for (size_t i = 0; i < walls.size(); ++i) {
    const WallSegment& s = walls[i];
    const int ix0 =
        static_cast<int>(std::floor((std::min(s.a.x(), s.b.x()) - kPad - laser.grid_x0_) / kCellM));
    const int ix1 =
        static_cast<int>(std::floor((std::max(s.a.x(), s.b.x()) + kPad - laser.grid_x0_) / kCellM));
    const int iy0 =
        static_cast<int>(std::floor((std::min(s.a.y(), s.b.y()) - kPad - laser.grid_y0_) / kCellM));
    const int iy1 =
        static_cast<int>(std::floor((std::max(s.a.y(), s.b.y()) + kPad - laser.grid_y0_) / kCellM));
    for (int ix = std::max(ix0, 0); ix <= std::min(ix1, laser.grid_nx_ - 1); ++ix) {
      for (int iy = std::max(iy0, 0); iy <= std::min(iy1, laser.grid_ny_ - 1); ++iy) {
        laser.cells_[static_cast<size_t>(ix) * laser.grid_ny_ + iy].push_back(static_cast<int>(i));
      }
    }
  }
  return laser;
}

double LaserSimulator::Reflectivity(int segment, const Eigen::Vector2d& hit) const {
  const WallSegment& s = walls_[segment];
  switch (s.kind) {
    case SurfaceKind::kDoorLeaf:
      return options_.door_reflectivity;
    case SurfaceKind::kRecessSide:
      return options_.recess_side_reflectivity;
    case SurfaceKind::kWall:
      break;
  }
  if (!plates_[segment].empty()) {
    const double along = (hit - s.a).dot((s.b - s.a).normalized());
    for (const PlateSpan& p : plates_[segment]) {
      if (along >= p.s0 && along <= p.s1) return p.reflectivity;
    }
  }
  return options_.wall_reflectivity;
}

LaserHit LaserSimulator::CastRay(const Eigen::Vector2d& o, const Eigen::Vector2d& d,
                                 double max_range_m) const {
  LaserHit best{kInf, -1, 0.0};
  if (walls_.empty()) return best;
  double fx = (o.x() - grid_x0_) / cell_m_, fy = (o.y() - grid_y0_) / cell_m_;
  int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
  if (ix < 0 || iy < 0 || ix >= grid_nx_ || iy >= grid_ny_) {
    // Outside the walls' box (a robot outside the world): test everything.
    for (size_t i = 0; i < walls_.size(); ++i) {
      const double t = IntersectSegment(o, d, walls_[i]);
      if (t < best.range_m) best = {t, static_cast<int>(i), 0.0};
    }
  } else {
    const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
    const double dt_x = d.x() != 0 ? cell_m_ / std::abs(d.x()) : kInf;
    const double dt_y = d.y() != 0 ? cell_m_ / std::abs(d.y()) : kInf;
    double t_x =
        d.x() != 0 ? ((d.x() > 0 ? ix + 1 - fx : fx - ix) * cell_m_) / std::abs(d.x()) : kInf;
    double t_y =
        d.y() != 0 ? ((d.y() > 0 ? iy + 1 - fy : fy - iy) * cell_m_) / std::abs(d.y()) : kInf;
    while (true) {
      for (int i : cells_[static_cast<size_t>(ix) * grid_ny_ + iy]) {
        const double t = IntersectSegment(o, d, walls_[i]);
        if (t < best.range_m) best = {t, i, 0.0};
      }
      const double t_exit = std::min(t_x, t_y);
      if (best.range_m <= t_exit + 1e-9 || t_exit > max_range_m) break;
      if (t_x < t_y) {
        ix += step_x;
        t_x += dt_x;
      } else {
        iy += step_y;
        t_y += dt_y;
      }
      if (ix < 0 || iy < 0 || ix >= grid_nx_ || iy >= grid_ny_) break;
    }
  }
  if (best.segment < 0 || best.range_m > max_range_m) return LaserHit{kInf, -1, 0.0};
  best.reflectivity = Reflectivity(best.segment, o + best.range_m * d);
  return best;
}

LaserScan LaserSimulator::Scan(const Pose2D& T_map_base, double stamp_s,
                               uint64_t scan_index) const {
  const LaserOptions& opt = options_;
  LaserScan scan;
  const int n = opt.num_beams;
  scan.stamp_s = stamp_s;
  scan.angle_min_rad = opt.angle_min_rad;
  scan.angle_increment_rad = 2.0 * M_PI / n;
  scan.angle_max_rad = opt.angle_min_rad + (n - 1) * scan.angle_increment_rad;
  scan.time_increment_s = 0.0;
  scan.scan_time_s = 1.0 / opt.scan_rate_hz;
  scan.range_min_m = opt.range_min_m;
  scan.range_max_m = opt.range_max_m;
  scan.ranges_m.resize(n);
  scan.intensities.resize(n);
  const Pose2D T_map_laser = T_map_base * opt.mount;
  const Eigen::Vector2d origin(T_map_laser.x_m, T_map_laser.y_m);
  SeededRng rng(MixSeed(opt.seed, 0x1A5E2, scan_index));
  constexpr float kPosInf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < n; ++i) {
    const double a = T_map_laser.yaw_rad + scan.BeamAngle(i);
    const LaserHit hit = CastRay(origin, {std::cos(a), std::sin(a)}, opt.range_max_m);
    // Draw both noises for every beam so that the stream does not depend on hits.
    const double range_noise = rng.Gaussian(opt.range_noise_stddev_m);
    const double intensity_noise = rng.Gaussian(opt.intensity_noise_stddev);
    if (hit.segment < 0) {
      scan.ranges_m[i] = kPosInf;
      scan.intensities[i] = 0.0f;
      continue;
    }
    const double r = hit.range_m + range_noise;
    if (hit.range_m < opt.range_min_m || r < opt.range_min_m) {
      scan.ranges_m[i] = -kPosInf;
    } else if (r > opt.range_max_m) {
      scan.ranges_m[i] = kPosInf;
    } else {
      scan.ranges_m[i] = static_cast<float>(r);
    }
    scan.intensities[i] =
        static_cast<float>(std::clamp(hit.reflectivity + intensity_noise, 0.0, 1.0));
  }
  return scan;
}

}  // namespace signmap::sim
