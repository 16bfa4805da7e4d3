// Scan-to-map matching: the ScanMatcher interface, a likelihood field built
// from an occupancy grid, and a correlative matcher (Olson 2009 style:
// exhaustive search over a window around the prior, coarse level on a
// max-pooled field, then the fine level) with optional Gauss–Newton
// refinement on the bilinearly interpolated field (Hector SLAM style).
//
// Frames: points are in the laser frame; poses are T_map_laser; the field is
// in `map`. Metres and radians.
//
// Thread safety: a LikelihoodField is immutable once built (concurrent reads
// are fine); CorrelativeScanMatcher::Match is const and thread-safe.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/datasets/occupancy_map_io.h"

namespace signmap::laser {

class OccupancyGridMapper;

// p(hit at x) ∝ exp(−d(x)² / 2σ²), d = distance to the nearest occupied cell,
// as a float image (row 0 = lowest y) with values in [0, 1].
class LikelihoodField {
 public:
  // From the part of `grid` inside [min_map, max_map]: cells with log-odds
  // above occupied_log_odds are obstacles. Empty field (num_cells() == 0)
  // when the window holds no obstacle.
  static LikelihoodField FromMapper(const OccupancyGridMapper& grid, const Eigen::Vector2d& min_map,
                                    const Eigen::Vector2d& max_map, double sigma_m,
                                    double occupied_log_odds = 0.5);
  // From a stored map (e.g. read with ReadMapServerMap): cells >= occupied_min
  // are obstacles. For localization against a fixed map.
  static LikelihoodField FromOccupancyGrid(const datasets::OccupancyGrid& grid, double sigma_m,
                                           int occupied_min = 65);

  // Nearest-cell value; 0 outside.
  double At(const Eigen::Vector2d& p_map) const;
  // Bilinear value and gradient [1/m]; 0 outside.
  double Interpolate(const Eigen::Vector2d& p_map, Eigen::Vector2d* gradient) const;

  int64_t num_cells() const { return static_cast<int64_t>(values_.total()); }
  double resolution_m() const { return resolution_m_; }
  const Eigen::Vector2d& origin_m() const { return origin_m_; }  // lower-left corner of cell (0,0)
  const cv::Mat& values() const { return values_; }              // CV_32F
  // Max over a (2k+1)² cell neighbourhood: an upper bound for coarse search.
  const cv::Mat& pooled() const { return pooled_; }
  int pool_radius_cells() const { return pool_radius_; }

 private:
  static LikelihoodField FromObstacles(const cv::Mat& obstacle_u8, const Eigen::Vector2d& origin,
                                       double res, double sigma_m);
  cv::Mat values_, pooled_;
  double resolution_m_ = 0.05;
  Eigen::Vector2d origin_m_{0, 0};
  int pool_radius_ = 0;
};

struct ScanMatchResult {
  Pose2D T_map_laser;        // the best pose
  double score = 0.0;        // mean field value of the points at that pose, [0, 1]
  double prior_score = 0.0;  // ... at the prior, for comparison
  // Approximate covariance of (x, y, yaw) [m², m², rad²] from the Gauss–Newton
  // Hessian (a lower bound: the field is not a calibrated likelihood).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  int num_points = 0;  // points used after filtering
};

// Whether `match` should replace the prior pose, the rule LaserSlam2D and
// LaserLocalizer share: its score reaches `min_score` and is not much worse
// than the score at the prior (at least 90 % of prior_score).
inline bool AcceptMatch(const ScanMatchResult& match, double min_score) {
  return match.score >= min_score && match.score >= 0.9 * match.prior_score;
}

// Aligns a scan to a map. Implementations: CorrelativeScanMatcher here; an
// ICP (PCL) matcher would fit the same interface.
class ScanMatcher {
 public:
  virtual ~ScanMatcher() = default;
  // `points_laser`: the scan's returns in the laser frame. Errors:
  // INVALID_ARGUMENT for no points / a non-finite prior, FAILED_PRECONDITION
  // for an empty field.
  virtual absl::StatusOr<ScanMatchResult> Match(const LikelihoodField& field,
                                                const std::vector<Eigen::Vector2d>& points_laser,
                                                const Pose2D& prior_T_map_laser) const = 0;
};

// Matches `scan`'s returns up to `max_range_m` (ScanToPoints) against
// `field` from `prior_T_map_laser`, as LaserSlam2D and LaserLocalizer do per
// scan. std::nullopt when fewer than 3 points remain or the matcher fails
// (the caller then trusts odometry).
std::optional<ScanMatchResult> MatchScan(const ScanMatcher& matcher, const LikelihoodField& field,
                                         const LaserScan& scan, double max_range_m,
                                         const Pose2D& prior_T_map_laser);

struct CorrelativeScanMatcherOptions {
  double linear_window_m = 0.3;                    // search ± this in x and y around the prior
  double angular_window_rad = 8.0 * M_PI / 180.0;  // ± this in yaw
  double angular_step_rad = 0.5 * M_PI / 180.0;    // fine yaw step (0.5°: 9 cm at 10 m)
  int coarse_factor = 4;      // coarse level: steps of this many cells / angular steps
  int coarse_candidates = 6;  // best coarse cells refined at the fine level
  // Scoring: mean likelihood × exp(−½ (Δt²/σt² + Δθ²/σθ²)), a weak motion
  // prior that breaks ties where the map is ambiguous (along a featureless
  // corridor). 0 disables a term.
  double translation_prior_stddev_m = 0.5;
  double rotation_prior_stddev_rad = 0.2;
  bool refine = true;  // Gauss–Newton after the search
  int refine_iterations = 10;
  double point_spacing_m = 0.05;  // voxel filter on the input points
  int max_points = 400;           // then keep at most this many (uniform subsample)
  absl::Status Validate() const;
};

class CorrelativeScanMatcher final : public ScanMatcher {
 public:
  // INVALID_ARGUMENT from options.Validate().
  static absl::StatusOr<CorrelativeScanMatcher> Create(const CorrelativeScanMatcherOptions& o = {});
  absl::StatusOr<ScanMatchResult> Match(const LikelihoodField& field,
                                        const std::vector<Eigen::Vector2d>& points_laser,
                                        const Pose2D& prior_T_map_laser) const override;
  const CorrelativeScanMatcherOptions& options() const { return options_; }

 private:
  explicit CorrelativeScanMatcher(const CorrelativeScanMatcherOptions& o) : options_(o) {}
  CorrelativeScanMatcherOptions options_;
};

}  // namespace signmap::laser
