#include <gtest/gtest.h>

#include "libs/sim/builtin_worlds.h"
#include "libs/sim/world.h"

namespace signmap::sim {
namespace {

World OneRoom() {
  World w;
  w.name = "room";
  w.spaces.push_back({"r", SpaceKind::kRoom, {0, 0, 4, 3}});
  w.start = {1, 1, 0};
  return w;
}

int Count(const std::vector<WallSegment>& walls, SurfaceKind kind) {
  int n = 0;
  for (const WallSegment& s : walls) n += s.kind == kind;
  return n;
}

TEST(ComputeWallsTest, OneRectangleHasFourWallsWithInwardNormals) {
  const auto walls = ComputeWalls(OneRoom());
  ASSERT_EQ(walls.size(), 4u);
  double perimeter = 0;
  for (const WallSegment& s : walls) {
    EXPECT_EQ(s.kind, SurfaceKind::kWall);
    perimeter += s.Length();
    // Free space is on the left walking a → b, and the normal points into it.
    const Eigen::Vector2d d = (s.b - s.a).normalized();
    EXPECT_NEAR((Eigen::Vector2d(-d.y(), d.x()) - s.normal).norm(), 0, 1e-12);
    const Eigen::Vector2d inside = 0.5 * (s.a + s.b) + 0.01 * s.normal;
    EXPECT_TRUE(IsFree(OneRoom(), inside));
  }
  EXPECT_DOUBLE_EQ(perimeter, 14.0);
}

TEST(ComputeWallsTest, LShapeHasSixWalls) {
  World w = OneRoom();
  w.spaces.push_back({"arm", SpaceKind::kCorridor, {0, 3, 1, 6}});
  EXPECT_EQ(ComputeWalls(w).size(), 6u);
}

TEST(ComputeWallsTest, DoorRecessSplitsTheWall) {
  World w = OneRoom();
  Door d;
  d.id = "d";
  d.center = {2, 3};
  d.normal = {0, -1};
  d.width_m = 0.9;
  d.recess_depth_m = 0.15;
  w.doors.push_back(d);
  const auto walls = ComputeWalls(w);
  EXPECT_EQ(Count(walls, SurfaceKind::kDoorLeaf), 1);
  EXPECT_EQ(Count(walls, SurfaceKind::kRecessSide), 2);
  EXPECT_EQ(Count(walls, SurfaceKind::kWall), 5);  // top wall split in two
  for (const WallSegment& s : walls) {
    if (s.kind != SurfaceKind::kDoorLeaf) continue;
    EXPECT_NEAR(s.a.y(), 3.15, 1e-12);
    EXPECT_NEAR(s.Length(), 0.9, 1e-12);
    EXPECT_EQ(s.door_index, 0);
  }
}

TEST(ComputeWallsTest, Hotel5HasThirtyDoorLeaves) {
  const World w = BuiltinWorld("hotel5").value();
  const auto walls = ComputeWalls(w);
  EXPECT_EQ(Count(walls, SurfaceKind::kDoorLeaf), 30);
  EXPECT_EQ(Count(walls, SurfaceKind::kRecessSide), 60);
  // Two corridor walls each split into 16 pieces by 15 doors, plus both ends.
  EXPECT_EQ(Count(walls, SurfaceKind::kWall), 2 * 16 + 2);
}

}  // namespace
}  // namespace signmap::sim
