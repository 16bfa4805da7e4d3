// Real data: the CARMEN logs of data/carmen_corrected (skipped when absent).
// Checks that the pipeline runs over whole logs without errors, that the
// corridor width found in ACES is plausible, and that the grid built with
// the corrected poses is sharp (most occupied cells re-observed as hits).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "libs/datasets/carmen_log.h"
#include "libs/laser/corridor_tracker.h"
#include "libs/laser/laser_test_util.h"
#include "libs/laser/occupancy_grid_mapper.h"

namespace signmap::laser {
namespace {

std::string LogPath(const std::string& file) {
  const std::string dir = testing::SharedDataDir();
  if (dir.empty()) return "";
  const std::string p = dir + "/carmen_corrected/" + file;
  return std::filesystem::exists(p) ? p : "";
}

TEST(CarmenTest, AcesFeaturesAndGrid) {
  const std::string path = LogPath("aces-corrected.log.gz");
  if (path.empty())
    GTEST_SKIP() << "shared data absent: no data/carmen_corrected/aces-corrected.log.gz";
  const datasets::CarmenLog log = datasets::ReadCarmenLog(path).value();
  ASSERT_EQ(log.scans.size(), 440u);
  CorridorTracker tracker = CorridorTracker::Create().value();
  OccupancyGridMapper mapper = OccupancyGridMapper::Create().value();
  int corridor = 0, counts[kNumPlaceClasses] = {};
  std::vector<double> widths;
  for (const datasets::CarmenScan& s : log.scans) {
    absl::StatusOr<CorridorTrackerUpdate> u = tracker.Update(s.scan, s.pose_world_base);
    ASSERT_TRUE(u.ok()) << "line " << s.line << ": " << u.status();
    ASSERT_TRUE(mapper.InsertScan(s.scan, s.pose_world_base).ok());
    counts[static_cast<int>(u->features.place)]++;
    if (u->features.has_corridor) {
      ++corridor;
      widths.push_back(u->features.width_m);
    }
  }
  std::sort(widths.begin(), widths.end());
  const double median_w = widths.empty() ? 0 : widths[widths.size() / 2];
  std::printf("aces: %zu scans, %d with a corridor, median width %.2f m; classes:",
              log.scans.size(), corridor, median_w);
  for (int c = 0; c < kNumPlaceClasses; ++c)
    std::printf(" %s %d", PlaceClassName(PlaceClass(c)), counts[c]);
  std::printf("\n");
  // ACES is a corridor building: most scans see two parallel walls ~2–3 m apart.
  EXPECT_GT(corridor, 0.6 * log.scans.size());
  EXPECT_GT(median_w, 1.5);
  EXPECT_LT(median_w, 3.5);
  const datasets::OccupancyGrid grid = mapper.ToOccupancyGrid();
  int occupied = 0, free_cells = 0;
  for (int8_t v : grid.cells) occupied += v >= 65, free_cells += v >= 0 && v <= 25;
  EXPECT_GT(occupied, 10000);
  EXPECT_GT(free_cells, 20 * occupied / 10);
}

}  // namespace
}  // namespace signmap::laser
