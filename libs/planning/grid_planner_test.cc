// libs/planning: the costmap's inflation and the A* planner on small
// hand-made grids whose answers are known.
#include "libs/planning/grid_planner.h"

#include <gtest/gtest.h>

#include <cmath>

#include "absl/strings/match.h"

namespace signmap::planning {
namespace {

using datasets::OccupancyGrid;

// A free grid of w × h cells of `res` metres with its corner at `origin`.
OccupancyGrid FreeGrid(int w, int h, double res = 0.1, Pose2D origin = {}) {
  OccupancyGrid g;
  g.width = w;
  g.height = h;
  g.resolution_m = res;
  g.origin = origin;
  g.cells.assign(static_cast<size_t>(w) * h, OccupancyGrid::kFree);
  return g;
}

void Set(OccupancyGrid* g, int col, int row, int8_t v) {
  g->cells[static_cast<size_t>(row) * g->width + col] = v;
}

// A border of obstacles around the grid.
void AddBorder(OccupancyGrid* g) {
  for (int c = 0; c < g->width; ++c) {
    Set(g, c, 0, OccupancyGrid::kOccupied);
    Set(g, c, g->height - 1, OccupancyGrid::kOccupied);
  }
  for (int r = 0; r < g->height; ++r) {
    Set(g, 0, r, OccupancyGrid::kOccupied);
    Set(g, g->width - 1, r, OccupancyGrid::kOccupied);
  }
}

// The polyline never enters a lethal cell (sampled finely).
void ExpectCollisionFree(const Costmap& m, const PlannedPath& p) {
  for (size_t k = 1; k < p.waypoints_m.size(); ++k) {
    EXPECT_TRUE(SegmentIsClear(m, p.waypoints_m[k - 1], p.waypoints_m[k], 0.0))
        << "segment " << k << " crosses a lethal cell";
  }
}

TEST(CostmapTest, InflatesObstaclesByRadiusPlusMargin) {
  OccupancyGrid g = FreeGrid(41, 41);  // 4.1 m square, 0.1 m cells
  Set(&g, 20, 20, OccupancyGrid::kOccupied);
  CostmapOptions o;
  o.robot_radius_m = 0.25;
  o.inflation_margin_m = 0.05;
  absl::StatusOr<Costmap> m = Costmap::Build(g, o);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_TRUE(m->IsObstacle({20, 20}));
  EXPECT_NEAR(m->ClearanceM({23, 20}), 0.3, 1e-5);
  EXPECT_NEAR(m->ClearanceM({23, 24}), 0.5, 1e-5);  // exact Euclidean, not chamfer
  EXPECT_TRUE(m->IsLethal({22, 20}));               // 0.2 m < 0.3 m
  EXPECT_FALSE(m->IsLethal({23, 20}));              // 0.3 m: just outside
  EXPECT_TRUE(m->IsLethal({22, 22}));               // 0.283 m
  EXPECT_FALSE(m->IsLethal({23, 23}));              // 0.424 m
  EXPECT_GT(m->CostFactor({23, 20}), m->CostFactor({30, 20}));
  EXPECT_DOUBLE_EQ(m->CostFactor({40, 40}), 1.0);  // farther than the decay distance
  EXPECT_TRUE(m->IsLethal({-1, 0}));               // outside the grid
}

TEST(CostmapTest, UnknownCellsAndThresholdsFollowTheOptions) {
  OccupancyGrid g = FreeGrid(10, 10);
  Set(&g, 2, 2, OccupancyGrid::kUnknown);
  Set(&g, 7, 7, 50);
  CostmapOptions o;
  o.robot_radius_m = 0;
  o.inflation_margin_m = 0;
  Costmap a = Costmap::Build(g, o).value();
  EXPECT_TRUE(a.IsObstacle({2, 2}));
  EXPECT_FALSE(a.IsObstacle({7, 7}));  // 50 % < 65 %
  o.unknown_is_obstacle = false;
  o.occupied_threshold_pct = 50;
  Costmap b = Costmap::Build(g, o).value();
  EXPECT_FALSE(b.IsObstacle({2, 2}));
  EXPECT_TRUE(b.IsObstacle({7, 7}));
}

TEST(CostmapTest, BadInputNamesTheField) {
  OccupancyGrid g = FreeGrid(4, 4);
  g.cells.pop_back();
  auto s = Costmap::Build(g).status();
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_TRUE(absl::StartsWith(s.message(), "grid.cells")) << s;
  g = FreeGrid(4, 4, 0.1, Pose2D{0, 0, 0.3});
  s = Costmap::Build(g).status();
  EXPECT_TRUE(absl::StartsWith(s.message(), "grid.origin.yaw_rad")) << s;
  CostmapOptions o;
  o.robot_radius_m = -1;
  s = Costmap::Build(FreeGrid(4, 4), o).status();
  EXPECT_TRUE(absl::StartsWith(s.message(), "robot_radius_m")) << s;
  EXPECT_TRUE(absl::IsInvalidArgument(Costmap::Build(OccupancyGrid{}).status()));
}

TEST(GridPlannerTest, StraightLineInAnEmptyRoomIsOneSegment) {
  OccupancyGrid g = FreeGrid(60, 30, 0.1, Pose2D{-1.0, -1.5, 0});
  AddBorder(&g);
  CostmapOptions o;
  o.clearance_weight = 0;  // shortest path
  Costmap m = Costmap::Build(g, o).value();
  const Eigen::Vector2d start(-0.3, 0.0), goal(4.2, 0.0);
  absl::StatusOr<PlannedPath> p = PlanPath(m, start, goal);
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_EQ(p->waypoints_m.size(), 2u);
  EXPECT_TRUE(p->waypoints_m.front().isApprox(start));
  EXPECT_TRUE(p->waypoints_m.back().isApprox(goal));
  EXPECT_NEAR(p->length_m, 4.5, 1e-9);
  EXPECT_FALSE(p->start_snapped);
}

TEST(GridPlannerTest, GoesThroughTheGapInAWall) {
  // 6 × 4 m room, a wall at x = 3 m with a 0.8 m gap at y in [3.0, 3.8) m.
  OccupancyGrid g = FreeGrid(60, 40);
  AddBorder(&g);
  for (int r = 0; r < 40; ++r) {
    if (r >= 30 && r < 38) continue;
    Set(&g, 30, r, OccupancyGrid::kOccupied);
  }
  Costmap m = Costmap::Build(g).value();
  absl::StatusOr<PlannedPath> p = PlanPath(m, {1.0, 1.0}, {5.0, 1.0});
  ASSERT_TRUE(p.ok()) << p.status();
  ExpectCollisionFree(m, *p);
  bool through_gap = false;
  for (const Eigen::Vector2d& c : p->cell_path_m) {
    if (std::abs(c.x() - 3.05) < 0.06) through_gap |= c.y() > 3.0 && c.y() < 3.8;
  }
  EXPECT_TRUE(through_gap);
  // Up to the gap and back down: at least the two diagonal legs.
  EXPECT_GT(p->length_m, 2 * std::hypot(2.0, 2.3) - 0.3);
  EXPECT_GE(p->min_clearance_m, m.lethal_distance_m());
}

TEST(GridPlannerTest, KeepsToTheMiddleOfACorridor) {
  // A 2 m wide corridor along x; start and goal near the lower wall.
  OccupancyGrid g = FreeGrid(100, 22);
  AddBorder(&g);
  Costmap m = Costmap::Build(g).value();
  absl::StatusOr<PlannedPath> p = PlanPath(m, {0.6, 0.45}, {9.4, 0.45});
  ASSERT_TRUE(p.ok()) << p.status();
  double max_y = 0;
  for (const Eigen::Vector2d& c : p->cell_path_m) max_y = std::max(max_y, c.y());
  EXPECT_GT(max_y, 0.9);  // it moved toward the midline y = 1.1 m
  ExpectCollisionFree(m, *p);
}

TEST(GridPlannerTest, NoPathIsNotFound) {
  OccupancyGrid g = FreeGrid(40, 20);
  for (int r = 0; r < 20; ++r) Set(&g, 20, r, OccupancyGrid::kOccupied);
  Costmap m = Costmap::Build(g).value();
  absl::StatusOr<PlannedPath> p = PlanPath(m, {0.5, 1.0}, {3.5, 1.0});
  EXPECT_TRUE(absl::IsNotFound(p.status())) << p.status();
}

TEST(GridPlannerTest, LethalEndpointsAreSnappedOrRejected) {
  OccupancyGrid g = FreeGrid(50, 30);
  AddBorder(&g);
  Costmap m = Costmap::Build(g).value();  // lethal within 0.25 m of the border
  // Goal 0.15 m from the top wall: snapped 0.1 m down.
  absl::StatusOr<PlannedPath> p = PlanPath(m, {1.0, 1.5}, {4.0, 2.75});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->goal_snapped);
  EXPECT_FALSE(m.IsLethal(*m.CellAt(p->waypoints_m.back())));
  EXPECT_NEAR(p->waypoints_m.back().y(), 2.65, 0.051);
  PlannerOptions o;
  o.snap_radius_m = 0.05;
  auto s = PlanPath(m, {1.0, 1.5}, {4.0, 2.75}, o).status();
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_TRUE(absl::StartsWith(s.message(), "goal")) << s;
  s = PlanPath(m, {-3.0, 1.5}, {4.0, 1.5}).status();
  EXPECT_TRUE(absl::StartsWith(s.message(), "start")) << s;
  o.snap_radius_m = -1;
  EXPECT_TRUE(absl::IsInvalidArgument(PlanPath(m, {1, 1}, {2, 1}, o).status()));
}

TEST(GridPlannerTest, DoesNotCutCornersAndLimitsExpansions) {
  // An L-shaped corridor: in along x, then up along y; no shortcut across
  // the inner corner.
  OccupancyGrid g = FreeGrid(50, 50);
  for (int r = 0; r < 50; ++r) {
    for (int c = 0; c < 50; ++c) {
      const bool free =
          (r >= 2 && r < 12 && c >= 2 && c < 48) || (c >= 38 && c < 48 && r >= 2 && r < 48);
      Set(&g, c, r, free ? OccupancyGrid::kFree : OccupancyGrid::kOccupied);
    }
  }
  Costmap m = Costmap::Build(g).value();
  absl::StatusOr<PlannedPath> p = PlanPath(m, {0.6, 0.7}, {4.3, 4.5});
  ASSERT_TRUE(p.ok()) << p.status();
  ExpectCollisionFree(m, *p);
  EXPECT_GE(p->waypoints_m.size(), 3u);
  PlannerOptions o;
  o.max_expansions = 10;
  EXPECT_TRUE(absl::IsResourceExhausted(PlanPath(m, {0.6, 0.7}, {4.3, 4.5}, o).status()));
}

}  // namespace
}  // namespace signmap::planning
