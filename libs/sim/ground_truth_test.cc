#include "libs/sim/ground_truth.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "libs/sim/builtin_worlds.h"

namespace signmap::sim {
namespace {

TEST(GroundTruthTest, Hotel5PlateGeometry) {
  const World w = BuiltinWorld("hotel5").value();
  const auto plates = PlateGroundTruths(w);
  ASSERT_EQ(plates.size(), 30u);
  const PlateGroundTruth& p = plates[0];  // d501: door at (1.5, 0.925), facing -y
  EXPECT_EQ(p.door_id, "d501");
  EXPECT_EQ(p.lines, std::vector<std::string>{"501"});
  EXPECT_NEAR((p.center_map - Eigen::Vector3d(2.25, 0.925, 1.55)).norm(), 0, 1e-12);
  EXPECT_NEAR((p.normal_map - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-12);
  // Seen from the corridor (looking +y), the viewer's right is +x.
  EXPECT_NEAR((p.corners_map[0] - Eigen::Vector3d(2.175, 0.925, 1.61)).norm(), 0, 1e-12);  // TL
  EXPECT_NEAR((p.corners_map[1] - Eigen::Vector3d(2.325, 0.925, 1.61)).norm(), 0, 1e-12);  // TR
  EXPECT_NEAR((p.corners_map[2] - Eigen::Vector3d(2.325, 0.925, 1.49)).norm(), 0, 1e-12);  // BR
  EXPECT_NEAR((p.corners_map[3] - Eigen::Vector3d(2.175, 0.925, 1.49)).norm(), 0, 1e-12);  // BL
  // Clockwise as seen from the front: (BL-TL) x (TR-TL) points out of the wall.
  const Eigen::Vector3d n =
      (p.corners_map[3] - p.corners_map[0]).cross(p.corners_map[1] - p.corners_map[0]);
  EXPECT_GT(n.dot(p.normal_map), 0);
}

TEST(GroundTruthTest, DoorsZonesAndFiles) {
  const World w = BuiltinWorld("scenes").value();
  const auto doors = DoorGroundTruths(w, 0.6);
  ASSERT_EQ(doors.size(), w.doors.size());
  EXPECT_NEAR(doors[0].facing_pose.y_m, 1 - 0.6, 1e-12);
  EXPECT_NEAR(doors[0].facing_pose.yaw_rad, M_PI / 2, 1e-12);
  EXPECT_EQ(ZoneLabelAt(w, {6, 5}), "laboratory");
  EXPECT_EQ(ZoneLabelAt(w, {14, -3}), "toilet");
  EXPECT_EQ(ZoneLabelAt(w, {3, 0}), "corridor");
  EXPECT_EQ(ZoneLabelAt(w, {-5, 0}), "");
  const std::string dir = ::testing::TempDir() + "/gt_scenes";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(WriteGroundTruth(w, dir).ok());
  for (const char* f : {"plates.yaml", "plates.txt", "doors.txt", "zones.txt"}) {
    EXPECT_GT(std::filesystem::file_size(dir + "/" + f), 20u) << f;
  }
  EXPECT_NE(PlatesToText(w).find("d201 12.7500 1.0000 1.5500 0.0000 -1.0000"), std::string::npos);
}

}  // namespace
}  // namespace signmap::sim
