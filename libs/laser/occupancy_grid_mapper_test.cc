// Log-odds grid mapping on the simulator with true poses, checked against the
// world's wall segments; map_server export; REP-117 handling; bad input.
#include "libs/laser/occupancy_grid_mapper.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <limits>

#include "libs/datasets/occupancy_map_io.h"
#include "libs/laser/laser_test_util.h"
#include "libs/sim/builtin_worlds.h"

namespace signmap::laser {
namespace {

double DistanceToWalls(const std::vector<sim::WallSegment>& walls, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const sim::WallSegment& s : walls) {
    const Eigen::Vector2d ab = s.b - s.a;
    const double t = std::clamp((p - s.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (s.a + t * ab - p).norm());
  }
  return best;
}

LaserScan OneBeamScan(float range) {
  LaserScan s;
  s.angle_min_rad = s.angle_max_rad = 0.0;
  s.angle_increment_rad = 0.01;
  s.range_min_m = 0.1;
  s.range_max_m = 10.0;
  s.ranges_m = {range};
  return s;
}

class GridOnTourTest : public ::testing::TestWithParam<std::string> {};

TEST_P(GridOnTourTest, OccupiedCellsLieOnTheTrueWalls) {
  const sim::World world = sim::BuiltinWorld(GetParam()).value();
  sim::RobotOptions ro;
  ro.odometry_noise = sim::OdometryNoise::None();
  const testing::SimRun run = testing::DriveTour(world, {}, ro);
  OccupancyGridMapper mapper = OccupancyGridMapper::Create().value();
  for (size_t i = 0; i < run.scans.size(); ++i) {
    ASSERT_TRUE(mapper.InsertScan(run.scans[i], run.truth[i]).ok());
  }
  const datasets::OccupancyGrid grid = mapper.ToOccupancyGrid();
  const std::vector<sim::WallSegment> walls = sim::ComputeWalls(world);
  const double res = grid.resolution_m;
  int occupied = 0, near = 0, free_cells = 0;
  for (int r = 0; r < grid.height; ++r) {
    for (int c = 0; c < grid.width; ++c) {
      const int v = grid.At(c, r);
      if (v >= 0 && v <= 25) ++free_cells;
      if (v < 65) continue;
      ++occupied;
      const Eigen::Vector2d center(grid.origin.x_m + (c + 0.5) * res,
                                   grid.origin.y_m + (r + 0.5) * res);
      if (DistanceToWalls(walls, center) <= 2 * res) ++near;
    }
  }
  // Completeness: wall points every 10 cm that have an occupied cell within 2 cells.
  int samples = 0, covered = 0;
  for (const sim::WallSegment& s : walls) {
    const int n = std::max(1, static_cast<int>(s.Length() / 0.1));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d p = s.a + (s.b - s.a) * (static_cast<double>(k) / n);
      ++samples;
      bool hit = false;
      for (int dy = -2; dy <= 2 && !hit; ++dy) {
        for (int dx = -2; dx <= 2 && !hit; ++dx) {
          hit = mapper.ProbabilityAt(p + Eigen::Vector2d(dx, dy) * res) >= 0.65;
        }
      }
      covered += hit;
    }
  }
  const double precision = static_cast<double>(near) / occupied;
  std::printf(
      "%s grid (%zu scans, true poses): %dx%d cells, %d occupied, %.4f within 2 cells of "
      "a true wall; wall coverage %.3f; %d free cells\n",
      GetParam().c_str(), run.scans.size(), grid.width, grid.height, occupied, precision,
      static_cast<double>(covered) / samples, free_cells);
  EXPECT_GT(occupied, 500);
  EXPECT_GT(precision, 0.95);
  EXPECT_GT(static_cast<double>(covered) / samples, 0.8);
}

INSTANTIATE_TEST_SUITE_P(Worlds, GridOnTourTest, ::testing::Values("hotel5", "loop", "office"));

TEST(OccupancyGridMapperTest, OneBeamHitsItsEndpointAndClearsTheWay) {
  OccupancyGridMapper mapper = OccupancyGridMapper::Create().value();
  ASSERT_TRUE(mapper.InsertScan(OneBeamScan(1.0f), {0.0, 0.0, 0.0}).ok());
  EXPECT_GT(mapper.ProbabilityAt({1.01, 0.01}), 0.65);
  for (double x = 0.02; x < 0.95; x += 0.05) {
    EXPECT_LT(mapper.ProbabilityAt({x, 0.01}), 0.45) << x;
  }
  EXPECT_FALSE(mapper.IsObserved({1.2, 0.01}));
  EXPECT_FALSE(mapper.IsObserved({0.5, 0.3}));
}

TEST(OccupancyGridMapperTest, NoReturnClearsToRangeMaxAndNanIsSkipped) {
  OccupancyGridMapper mapper = OccupancyGridMapper::Create().value();
  ASSERT_TRUE(
      mapper.InsertScan(OneBeamScan(std::numeric_limits<float>::infinity()), {0.0, 0.0, 0.0}).ok());
  EXPECT_LT(mapper.ProbabilityAt({9.9, 0.01}), 0.45);  // cleared up to range_max = 10
  EXPECT_FALSE(mapper.IsObserved({10.1, 0.01}));
  OccupancyGridMapper nan_map = OccupancyGridMapper::Create().value();
  LaserScan two = OneBeamScan(std::numeric_limits<float>::quiet_NaN());
  two.ranges_m.push_back(-std::numeric_limits<float>::infinity());
  two.angle_max_rad = two.angle_increment_rad;
  ASSERT_TRUE(nan_map.InsertScan(two, {0.0, 0.0, 0.0}).ok());
  EXPECT_FALSE(nan_map.IsObserved({0.5, 0.01}));
}

TEST(OccupancyGridMapperTest, RepeatedHitsClampAndMissesRevise) {
  OccupancyGridMapper mapper = OccupancyGridMapper::Create().value();
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(mapper.InsertScan(OneBeamScan(1.0f), {}).ok());
  EXPECT_NEAR(mapper.LogOddsAt({1.01, 0.01}), mapper.options().max_log_odds, 1e-6);
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(mapper.InsertScan(OneBeamScan(2.0f), {}).ok());
  EXPECT_LT(mapper.ProbabilityAt({1.01, 0.01}), 0.5);  // the obstacle went away
}

TEST(OccupancyGridMapperTest, ExportsMapServerPgmYaml) {
  const sim::World world = sim::BuiltinWorld("hotel5").value();
  const sim::LaserSimulator laser = sim::LaserSimulator::Create(world, {}).value();
  OccupancyGridMapper mapper = OccupancyGridMapper::Create().value();
  for (int i = 0; i < 20; ++i) {
    const Pose2D pose{5.0 + 0.5 * i, 0.0, 0.0};
    ASSERT_TRUE(mapper.InsertScan(laser.Scan(pose, 0, i), pose).ok());
  }
  const datasets::OccupancyGrid grid = mapper.ToOccupancyGrid();
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("signmap_laser_grid_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(datasets::WriteMapServerMap(grid, dir + "/map.yaml").ok());
  absl::StatusOr<datasets::OccupancyGrid> back = datasets::ReadMapServerMap(dir + "/map.yaml");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->width, grid.width);
  EXPECT_EQ(back->height, grid.height);
  EXPECT_NEAR(back->origin.x_m, grid.origin.x_m, 1e-9);
  int mismatches = 0;
  for (size_t k = 0; k < grid.cells.size(); ++k) {
    const int v = grid.cells[k];
    const int expect = v < 0 ? -1 : v >= 65 ? 100 : v <= 25 ? 0 : -1;
    mismatches += back->cells[k] != expect;
  }
  EXPECT_EQ(mismatches, 0);
  const cv::Mat image = RenderOccupancyGrid(grid);
  EXPECT_EQ(image.rows, grid.height);
  std::filesystem::remove_all(dir);
}

TEST(OccupancyGridMapperTest, BadInputLeavesTheMapUnchanged) {
  OccupancyGridMapper mapper = OccupancyGridMapper::Create().value();
  ASSERT_TRUE(mapper.InsertScan(OneBeamScan(1.0f), {}).ok());
  LaserScan empty = OneBeamScan(1.0f);
  empty.ranges_m.clear();
  absl::Status st = mapper.InsertScan(empty, {});
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), ::testing::HasSubstr("scan.ranges_m"));
  st = mapper.InsertScan(OneBeamScan(std::numeric_limits<float>::quiet_NaN()), {});
  EXPECT_THAT(st.message(), ::testing::HasSubstr("every beam is NaN"));
  st = mapper.InsertScan(OneBeamScan(1.0f), {0.0, std::numeric_limits<double>::infinity(), 0.0});
  EXPECT_THAT(st.message(), ::testing::HasSubstr("T_map_laser"));
  EXPECT_EQ(mapper.num_scans(), 1);
  OccupancyGridMapperOptions bad;
  bad.resolution_m = 0;
  EXPECT_THAT(OccupancyGridMapper::Create(bad).status().message(),
              ::testing::HasSubstr("options.resolution_m"));
  OccupancyGridMapperOptions tiny;
  tiny.max_cells = 100;
  OccupancyGridMapper small = OccupancyGridMapper::Create(tiny).value();
  EXPECT_EQ(small.InsertScan(OneBeamScan(5.0f), {}).code(), absl::StatusCode::kResourceExhausted);
}

}  // namespace
}  // namespace signmap::laser
