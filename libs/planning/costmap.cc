// The clearance layer is an exact Euclidean distance transform of the
// obstacle mask (OpenCV DIST_L2, DIST_MASK_PRECISE), measured between cell
// centres, so inflation is a disc, not a chamfer diamond.
#include "libs/planning/costmap.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace signmap::planning {

absl::Status CostmapOptions::Validate() const {
  auto check = [](double v, const char* name) -> absl::Status {
    if (!std::isfinite(v) || v < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": must be finite and >= 0 (got ", v, ")"));
    }
    return absl::OkStatus();
  };
  if (auto s = check(robot_radius_m, "robot_radius_m"); !s.ok()) return s;
  if (auto s = check(inflation_margin_m, "inflation_margin_m"); !s.ok()) return s;
  if (auto s = check(clearance_decay_m, "clearance_decay_m"); !s.ok()) return s;
  if (auto s = check(clearance_weight, "clearance_weight"); !s.ok()) return s;
  if (occupied_threshold_pct < 1 || occupied_threshold_pct > 100) {
    return absl::InvalidArgumentError(absl::StrCat(
        "occupied_threshold_pct: must be in [1, 100] (got ", occupied_threshold_pct, ")"));
  }
  return absl::OkStatus();
}

absl::StatusOr<Costmap> Costmap::Build(const datasets::OccupancyGrid& grid,
                                       const CostmapOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (grid.width <= 0 || grid.height <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("grid.width, grid.height: must be > 0 (got ",
                                                   grid.width, " x ", grid.height, ")"));
  }
  if (grid.cells.size() != static_cast<size_t>(grid.width) * grid.height) {
    return absl::InvalidArgumentError(absl::StrCat("grid.cells: ", grid.cells.size(),
                                                   " values for ", grid.width, " x ", grid.height));
  }
  if (!(grid.resolution_m > 0) || !std::isfinite(grid.resolution_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid.resolution_m: must be > 0 (got ", grid.resolution_m, ")"));
  }
  if (std::abs(grid.origin.yaw_rad) > 1e-9) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid.origin.yaw_rad: only axis-aligned grids are supported (got ",
                     grid.origin.yaw_rad, ")"));
  }
  Costmap m;
  m.options_ = options;
  m.width_ = grid.width;
  m.height_ = grid.height;
  m.resolution_m_ = grid.resolution_m;
  m.origin_m_ = Eigen::Vector2d(grid.origin.x_m, grid.origin.y_m);
  m.lethal_m_ = options.robot_radius_m + options.inflation_margin_m;
  const size_t n = grid.cells.size();
  m.obstacle_.assign(n, 0);
  // distanceTransform measures the distance to the nearest zero pixel.
  cv::Mat free_mask(grid.height, grid.width, CV_8UC1);
  bool any_obstacle = false;
  for (size_t i = 0; i < n; ++i) {
    const int8_t v = grid.cells[i];
    const bool obstacle =
        v < 0 ? options.unknown_is_obstacle : static_cast<int>(v) >= options.occupied_threshold_pct;
    m.obstacle_[i] = obstacle ? 1 : 0;
    any_obstacle |= obstacle;
    free_mask.data[i] = obstacle ? 0 : 255;
  }
  m.clearance_m_.assign(n, 1e9f);
  if (any_obstacle) {
    cv::Mat dist;
    try {
      cv::distanceTransform(free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("distance transform: ", e.what()));
    }
    const float res = static_cast<float>(grid.resolution_m);
    for (int r = 0; r < grid.height; ++r) {
      const float* row = dist.ptr<float>(r);
      for (int c = 0; c < grid.width; ++c) {
        m.clearance_m_[static_cast<size_t>(r) * grid.width + c] = row[c] * res;
      }
    }
  }
  return m;
}

std::optional<Cell> Costmap::CellAt(const Eigen::Vector2d& p) const {
  if (!p.allFinite()) return std::nullopt;
  const Eigen::Vector2d q = (p - origin_m_) / resolution_m_;
  const Cell c{static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y()))};
  if (!InBounds(c)) return std::nullopt;
  return c;
}

Eigen::Vector2d Costmap::CellCenter(const Cell& c) const {
  return origin_m_ + resolution_m_ * Eigen::Vector2d(c.col + 0.5, c.row + 0.5);
}

double Costmap::CostFactor(const Cell& c) const {
  const double d = ClearanceM(c) - lethal_m_;
  if (options_.clearance_weight <= 0 || options_.clearance_decay_m <= 0 ||
      d >= options_.clearance_decay_m) {
    return 1.0;
  }
  return 1.0 + options_.clearance_weight * (1.0 - std::max(0.0, d) / options_.clearance_decay_m);
}

}  // namespace signmap::planning
