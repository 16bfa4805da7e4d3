// Log-odds occupancy grid mapping from 2D laser scans at known poses.
//
// Frame `map` (REP-103), metres. Cell (i, j) of the unbounded global lattice
// covers [i·res, (i+1)·res) × [j·res, (j+1)·res); the stored window grows as
// scans arrive (in chunks of grow_margin_m), so no map size is configured.
//
// Each beam is traced with Bresenham's line from the sensor's cell to the
// endpoint's cell: every cell before the endpoint gets log_odds_miss, the
// endpoint cell log_odds_hit; values are clamped to [min, max]_log_odds so
// that the map can change again (dynamic obstacles, people). REP-117:
// +inf (and finite readings above range_max, legacy) are "no return" and
// clear up to min(range_max, max_clear_range_m) without a hit; -inf, NaN and
// legacy 0 are skipped. Returns beyond max_range_m are shortened to it and
// only clear.
//
// Export: ToOccupancyGrid gives a nav_msgs-style datasets::OccupancyGrid
// (-1 never observed, else round(100·p)); WriteMapServerMap writes it as
// map_server PGM+YAML (map_saver thresholds 0.65 / 0.25 → 0 / 254 / 205).
//
// Not thread-safe: one writer; readers must not run during InsertScan.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/datasets/occupancy_map_io.h"

namespace signmap::laser {

struct OccupancyGridMapperOptions {
  double resolution_m = 0.05;  // cell edge: 5 cm as gmapping / map_server maps
  // log(p / (1 − p)) per observation. Hit p = 0.7, miss p = 0.4 (GMapping /
  // Cartographer-like): a cell needs ~1 hit per 2 misses to stay occupied.
  double log_odds_hit = 0.85;
  double log_odds_miss = -0.4;
  // Clamping (p ≈ 0.12 … 0.97) keeps cells revisable.
  double min_log_odds = -2.0;
  double max_log_odds = 3.5;
  // Returns farther than this are shortened and only clear (long returns are
  // imprecise); also the longest ray traced. 0 = no limit.
  double max_range_m = 0.0;
  // "No return" beams clear up to min(range_max, this); 0 = do not clear on
  // no return (some lasers report no return for black / glass surfaces too).
  double max_clear_range_m = 30.0;
  // The stored window grows by at least this much beyond a new scan's extent.
  double grow_margin_m = 10.0;
  // Largest number of cells the window may reach (guards memory: 4e8 B).
  int64_t max_cells = int64_t{100} << 20;
  absl::Status Validate() const;
};

class OccupancyGridMapper {
 public:
  // INVALID_ARGUMENT "options.<field>: …" for bad options.
  static absl::StatusOr<OccupancyGridMapper> Create(const OccupancyGridMapperOptions& options = {});

  // Integrates `scan` taken by a laser at `T_map_laser`. Errors:
  // INVALID_ARGUMENT from ValidateScan or for a non-finite pose
  // ("T_map_laser: …"); RESOURCE_EXHAUSTED when the window would exceed
  // max_cells. On error the map is unchanged.
  absl::Status InsertScan(const LaserScan& scan, const Pose2D& T_map_laser);

  // Log-odds at a point of the map; 0 (p = 0.5) outside the window or unobserved.
  double LogOddsAt(const Eigen::Vector2d& p_map) const;
  // Occupancy probability in [0, 1]; 0.5 when unknown.
  double ProbabilityAt(const Eigen::Vector2d& p_map) const;
  bool IsObserved(const Eigen::Vector2d& p_map) const;

  // The whole window as a nav_msgs-style grid (row 0 = lowest y).
  datasets::OccupancyGrid ToOccupancyGrid() const;
  // A sub-window [min, max] of the map (clipped to the stored window; may be
  // empty), as raw log-odds (CV_32F, row 0 = lowest y) and the map position of
  // the lower-left corner of cell (0, 0). Unobserved cells are 0.
  cv::Mat LogOddsWindow(const Eigen::Vector2d& min_map, const Eigen::Vector2d& max_map,
                        Eigen::Vector2d* origin_map) const;

  double resolution_m() const { return options_.resolution_m; }
  int width() const { return width_; }
  int height() const { return height_; }
  // Map position of the lower-left corner of the stored window [m].
  Eigen::Vector2d origin_m() const {
    return {x0_ * options_.resolution_m, y0_ * options_.resolution_m};
  }
  int64_t num_scans() const { return num_scans_; }
  const OccupancyGridMapperOptions& options() const { return options_; }

 private:
  explicit OccupancyGridMapper(const OccupancyGridMapperOptions& o) : options_(o) {}
  absl::Status EnsureCovers(int64_t min_x, int64_t min_y, int64_t max_x, int64_t max_y);
  void Update(int64_t gx, int64_t gy, float delta);
  void TraceRay(int64_t x0, int64_t y0, int64_t x1, int64_t y1, bool hit);

  OccupancyGridMapperOptions options_;
  int64_t x0_ = 0, y0_ = 0;  // global index of the window's cell (0, 0)
  int width_ = 0, height_ = 0;
  std::vector<float> log_odds_;  // row-major, row 0 = lowest y
  std::vector<uint8_t> observed_;
  int64_t num_scans_ = 0;
};

// The map_saver rendering of a grid as an 8-bit image, row 0 = top (highest
// y): occupied (>= occupied_min) 0, free (<= free_max) 254, otherwise 205.
// Write it with cv::imwrite for a PNG.
cv::Mat RenderOccupancyGrid(const datasets::OccupancyGrid& grid, int occupied_min = 65,
                            int free_max = 25);

}  // namespace signmap::laser
