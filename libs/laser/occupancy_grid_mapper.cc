#include "libs/laser/occupancy_grid_mapper.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "libs/laser/scan_points.h"

namespace signmap::laser {
namespace {

int64_t CellOf(double v, double res) { return static_cast<int64_t>(std::floor(v / res)); }

}  // namespace

absl::Status OccupancyGridMapperOptions::Validate() const {
  auto bad = [](const char* field, auto&&... msg) {
    return absl::InvalidArgumentError(absl::StrCat("options.", field, ": ", msg...));
  };
  if (!(std::isfinite(resolution_m) && resolution_m > 0)) return bad("resolution_m", "must be > 0");
  if (!(std::isfinite(log_odds_hit) && log_odds_hit > 0)) return bad("log_odds_hit", "must be > 0");
  if (!(std::isfinite(log_odds_miss) && log_odds_miss < 0)) {
    return bad("log_odds_miss", "must be < 0");
  }
  if (!(min_log_odds < 0 && max_log_odds > 0 && std::isfinite(min_log_odds) &&
        std::isfinite(max_log_odds))) {
    return bad("min_log_odds", "need min_log_odds < 0 < max_log_odds");
  }
  if (!(max_range_m >= 0 && std::isfinite(max_range_m))) return bad("max_range_m", "must be >= 0");
  if (!(max_clear_range_m >= 0 && std::isfinite(max_clear_range_m))) {
    return bad("max_clear_range_m", "must be >= 0");
  }
  if (!(grow_margin_m >= 0 && std::isfinite(grow_margin_m))) {
    return bad("grow_margin_m", "must be >= 0");
  }
  if (max_cells <= 0) return bad("max_cells", "must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<OccupancyGridMapper> OccupancyGridMapper::Create(
    const OccupancyGridMapperOptions& options) {
  if (absl::Status st = options.Validate(); !st.ok()) return st;
  return OccupancyGridMapper(options);
}

absl::Status OccupancyGridMapper::EnsureCovers(int64_t min_x, int64_t min_y, int64_t max_x,
                                               int64_t max_y) {
  if (width_ > 0 && min_x >= x0_ && min_y >= y0_ && max_x < x0_ + width_ && max_y < y0_ + height_) {
    return absl::OkStatus();
  }
  const int64_t margin =
      static_cast<int64_t>(std::ceil(options_.grow_margin_m / options_.resolution_m));
  int64_t nx0 = min_x - margin, ny0 = min_y - margin, nx1 = max_x + margin, ny1 = max_y + margin;
  if (width_ > 0) {
    nx0 = std::min(nx0, x0_);
    ny0 = std::min(ny0, y0_);
    nx1 = std::max(nx1, x0_ + width_ - 1);
    ny1 = std::max(ny1, y0_ + height_ - 1);
  }
  const int64_t nw = nx1 - nx0 + 1, nh = ny1 - ny0 + 1;
  if (nw * nh > options_.max_cells || nw > (int64_t{1} << 30) || nh > (int64_t{1} << 30)) {
    return absl::ResourceExhaustedError(
        absl::StrCat("occupancy grid would need ", nw, " x ", nh,
                     " cells (options.max_cells = ", options_.max_cells, ")"));
  }
  std::vector<float> lo(static_cast<size_t>(nw * nh), 0.0f);
  std::vector<uint8_t> ob(static_cast<size_t>(nw * nh), 0);
  for (int r = 0; r < height_; ++r) {
    const size_t src = static_cast<size_t>(r) * width_;
    const size_t dst = static_cast<size_t>(r + (y0_ - ny0)) * nw + (x0_ - nx0);
    std::copy_n(log_odds_.begin() + src, width_, lo.begin() + dst);
    std::copy_n(observed_.begin() + src, width_, ob.begin() + dst);
  }
  log_odds_ = std::move(lo);
  observed_ = std::move(ob);
  x0_ = nx0;
  y0_ = ny0;
  width_ = static_cast<int>(nw);
  height_ = static_cast<int>(nh);
  return absl::OkStatus();
}

void OccupancyGridMapper::Update(int64_t gx, int64_t gy, float delta) {
  const size_t k = static_cast<size_t>(gy - y0_) * width_ + (gx - x0_);
  log_odds_[k] = std::clamp(log_odds_[k] + delta, static_cast<float>(options_.min_log_odds),
                            static_cast<float>(options_.max_log_odds));
  observed_[k] = 1;
}

void OccupancyGridMapper::TraceRay(int64_t x0, int64_t y0, int64_t x1, int64_t y1, bool hit) {
  // Bresenham, all octants; the endpoint cell is handled separately.
  const int64_t dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int64_t err = dx + dy;
  const float miss = static_cast<float>(options_.log_odds_miss);
  int64_t x = x0, y = y0;
  while (x != x1 || y != y1) {
    Update(x, y, miss);
    const int64_t e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
  Update(x1, y1, hit ? static_cast<float>(options_.log_odds_hit) : miss);
}

absl::Status OccupancyGridMapper::InsertScan(const LaserScan& scan, const Pose2D& T_map_laser) {
  if (absl::Status st = ValidateScan(scan); !st.ok()) return st;
  if (!std::isfinite(T_map_laser.x_m) || !std::isfinite(T_map_laser.y_m) ||
      !std::isfinite(T_map_laser.yaw_rad)) {
    return absl::InvalidArgumentError("T_map_laser: not finite");
  }
  const double res = options_.resolution_m;
  const double max_range = options_.max_range_m > 0 ? options_.max_range_m : scan.range_max_m;
  const double clear_range =
      options_.max_clear_range_m > 0 ? std::min(max_range, options_.max_clear_range_m) : 0.0;
  struct Ray {
    int64_t x, y;
    bool hit;
  };
  std::vector<Ray> rays;
  rays.reserve(scan.ranges_m.size());
  const int64_t ox = CellOf(T_map_laser.x_m, res), oy = CellOf(T_map_laser.y_m, res);
  int64_t min_x = ox, min_y = oy, max_x = ox, max_y = oy;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    double r = 0;
    bool hit = false;
    switch (ClassifyBeam(scan, i)) {
      case BeamKind::kValid:
        r = scan.ranges_m[i];
        hit = r <= max_range;
        r = std::min(r, max_range);
        break;
      case BeamKind::kNoReturn:
        r = clear_range;
        break;
      case BeamKind::kTooClose:
      case BeamKind::kError:
        continue;
    }
    if (r <= 0) continue;
    const double a = T_map_laser.yaw_rad + scan.BeamAngle(i);
    const Ray ray{CellOf(T_map_laser.x_m + r * std::cos(a), res),
                  CellOf(T_map_laser.y_m + r * std::sin(a), res), hit};
    min_x = std::min(min_x, ray.x);
    max_x = std::max(max_x, ray.x);
    min_y = std::min(min_y, ray.y);
    max_y = std::max(max_y, ray.y);
    rays.push_back(ray);
  }
  if (absl::Status st = EnsureCovers(min_x, min_y, max_x, max_y); !st.ok()) return st;
  // Misses first, then hits, so that a cell both crossed by one beam and hit
  // by another in the same scan (grazing rays near a wall) ends up hit.
  for (const Ray& ray : rays) {
    if (!ray.hit) TraceRay(ox, oy, ray.x, ray.y, false);
  }
  for (const Ray& ray : rays) {
    if (ray.hit) TraceRay(ox, oy, ray.x, ray.y, true);
  }
  ++num_scans_;
  return absl::OkStatus();
}

double OccupancyGridMapper::LogOddsAt(const Eigen::Vector2d& p) const {
  const int64_t gx = CellOf(p.x(), options_.resolution_m) - x0_;
  const int64_t gy = CellOf(p.y(), options_.resolution_m) - y0_;
  if (gx < 0 || gy < 0 || gx >= width_ || gy >= height_) return 0.0;
  return log_odds_[static_cast<size_t>(gy) * width_ + gx];
}

double OccupancyGridMapper::ProbabilityAt(const Eigen::Vector2d& p) const {
  return 1.0 - 1.0 / (1.0 + std::exp(LogOddsAt(p)));
}

bool OccupancyGridMapper::IsObserved(const Eigen::Vector2d& p) const {
  const int64_t gx = CellOf(p.x(), options_.resolution_m) - x0_;
  const int64_t gy = CellOf(p.y(), options_.resolution_m) - y0_;
  if (gx < 0 || gy < 0 || gx >= width_ || gy >= height_) return false;
  return observed_[static_cast<size_t>(gy) * width_ + gx] != 0;
}

datasets::OccupancyGrid OccupancyGridMapper::ToOccupancyGrid() const {
  datasets::OccupancyGrid g;
  g.width = width_;
  g.height = height_;
  g.resolution_m = options_.resolution_m;
  g.origin = {x0_ * options_.resolution_m, y0_ * options_.resolution_m, 0.0};
  g.cells.resize(log_odds_.size());
  for (size_t k = 0; k < log_odds_.size(); ++k) {
    if (!observed_[k]) {
      g.cells[k] = datasets::OccupancyGrid::kUnknown;
      continue;
    }
    const double p = 1.0 - 1.0 / (1.0 + std::exp(log_odds_[k]));
    g.cells[k] = static_cast<int8_t>(std::lround(100.0 * p));
  }
  return g;
}

cv::Mat OccupancyGridMapper::LogOddsWindow(const Eigen::Vector2d& min_map,
                                           const Eigen::Vector2d& max_map,
                                           Eigen::Vector2d* origin_map) const {
  const double res = options_.resolution_m;
  const int64_t gx0 = std::max(CellOf(min_map.x(), res), x0_);
  const int64_t gy0 = std::max(CellOf(min_map.y(), res), y0_);
  const int64_t gx1 = std::min(CellOf(max_map.x(), res), x0_ + width_ - 1);
  const int64_t gy1 = std::min(CellOf(max_map.y(), res), y0_ + height_ - 1);
  *origin_map = {gx0 * res, gy0 * res};
  if (gx1 < gx0 || gy1 < gy0) return cv::Mat();
  cv::Mat out(static_cast<int>(gy1 - gy0 + 1), static_cast<int>(gx1 - gx0 + 1), CV_32F);
  for (int r = 0; r < out.rows; ++r) {
    const float* src = log_odds_.data() + static_cast<size_t>(gy0 - y0_ + r) * width_ + (gx0 - x0_);
    std::copy_n(src, out.cols, out.ptr<float>(r));
  }
  return out;
}

cv::Mat RenderOccupancyGrid(const datasets::OccupancyGrid& grid, int occupied_min, int free_max) {
  cv::Mat image(grid.height, grid.width, CV_8UC1, cv::Scalar(205));
  for (int row = 0; row < grid.height; ++row) {
    uint8_t* out = image.ptr<uint8_t>(grid.height - 1 - row);
    for (int col = 0; col < grid.width; ++col) {
      const int v = grid.At(col, row);
      if (v < 0) continue;
      if (v >= occupied_min) {
        out[col] = 0;
      } else if (v <= free_max) {
        out[col] = 254;
      }
    }
  }
  return image;
}

}  // namespace signmap::laser
