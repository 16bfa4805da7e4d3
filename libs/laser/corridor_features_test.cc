// Corridor features against the simulator's analytic truth (hotel5: w =
// 1.85 m, doors in opposite pairs at x = 1.5 + 3k recessed d_door = 0.15 m;
// office: T junction at (18, 0), L junction at (18, 17)).
#include "libs/laser/corridor_features.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "libs/sim/builtin_worlds.h"
#include "libs/sim/laser.h"

namespace signmap::laser {
namespace {

using ::testing::HasSubstr;

constexpr double kW = 1.85;
constexpr double kDoor = 0.15;
constexpr double kDeg = M_PI / 180.0;

class FeaturesTest : public ::testing::Test {
 protected:
  static LaserScan ScanIn(const std::string& world, const Pose2D& pose, uint64_t index = 0) {
    const sim::World w = sim::BuiltinWorld(world).value();
    const sim::LaserSimulator laser = sim::LaserSimulator::Create(w, {}).value();
    return laser.Scan(pose, 0.0, index);
  }
  static CorridorFeatures Features(const std::string& world, const Pose2D& pose,
                                   uint64_t index = 0) {
    absl::StatusOr<CorridorFeatures> f = ExtractCorridorFeatures(ScanIn(world, pose, index));
    EXPECT_TRUE(f.ok()) << f.status();
    return f.ok() ? *f : CorridorFeatures{};
  }
};

TEST_F(FeaturesTest, Hotel5MidlineGivesWidthAndZeroOffset) {
  for (double x : {15.0, 21.0, 27.0}) {
    for (uint64_t k = 0; k < 5; ++k) {
      const CorridorFeatures f = Features("hotel5", {x, 0.0, 0.0}, k);
      SCOPED_TRACE(DescribeFeatures(f));
      ASSERT_TRUE(f.has_corridor);
      EXPECT_NEAR(f.width_m, kW, 0.03);
      EXPECT_NEAR(f.lateral_offset_m, 0.0, 0.02);
      EXPECT_NEAR(f.d_left_m + f.d_right_m, kW, 0.03);  // eq 1
      EXPECT_NEAR(f.heading_rad, 0.0, 1.0 * kDeg);
      EXPECT_EQ(f.place, PlaceClass::kCorridorMiddle);
      EXPECT_EQ(f.paper_place, PlaceClass::kCorridorMiddle);  // both ends beyond 12 m
      EXPECT_FALSE(f.door_left || f.door_right);
    }
  }
}

TEST_F(FeaturesTest, OffsetIsPositiveToTheLeft) {
  for (double yaw : {0.0, 10 * kDeg, -15 * kDeg}) {
    for (double y : {0.3, -0.3}) {
      const CorridorFeatures f = Features("hotel5", {21.0, y, yaw});
      SCOPED_TRACE(DescribeFeatures(f));
      ASSERT_TRUE(f.has_corridor);
      EXPECT_NEAR(f.lateral_offset_m, y, 0.03) << "yaw " << yaw;
      EXPECT_NEAR(f.width_m, kW, 0.03);
      EXPECT_NEAR(f.heading_rad, yaw, 1.0 * kDeg);
      EXPECT_NEAR(f.wall_left_m, kW / 2 - y, 0.03);
    }
  }
}

TEST_F(FeaturesTest, DoorPairGivesEq2AndDoorArea) {
  for (double x : {4.5, 19.5, 34.5}) {
    for (double y : {0.0, 0.3}) {
      const CorridorFeatures f = Features("hotel5", {x, y, 0.0}, 7);
      SCOPED_TRACE(DescribeFeatures(f));
      ASSERT_TRUE(f.has_corridor);
      EXPECT_EQ(f.place, PlaceClass::kDoorArea);
      EXPECT_TRUE(f.door_left);
      EXPECT_TRUE(f.door_right);
      EXPECT_NEAR(f.d_left_m + f.d_right_m, kW + 2 * kDoor, 0.03);  // eq 2
      EXPECT_NEAR(f.d_left_m - f.wall_left_m, kDoor, 0.03);         // the door side
      EXPECT_NEAR(f.d_right_m - f.wall_right_m, kDoor, 0.03);
      EXPECT_NEAR(f.width_m, kW, 0.03);  // the wall lines ignore the recesses
      EXPECT_NEAR(f.lateral_offset_m, y, 0.03);
      int doors_beside = 0;
      for (const SideOpening& g : f.openings) {
        if (g.kind != OpeningKind::kDoor || g.begin_m > 0 || g.end_m < 0) continue;
        ++doors_beside;
        EXPECT_TRUE(g.complete);
        EXPECT_NEAR(g.Width(), 0.9, 0.1);
        EXPECT_NEAR(g.Center(), 0.0, 0.05);
        EXPECT_NEAR(g.depth_m, kDoor, 0.03);
      }
      EXPECT_EQ(doors_beside, 2);
    }
  }
}

TEST_F(FeaturesTest, SingleDoorInOfficeAddsOneDepth) {
  // Office main corridor, door 518 on the north wall at x = 22, none south.
  const CorridorFeatures f = Features("office", {22.0, 0.0, 0.0});
  SCOPED_TRACE(DescribeFeatures(f));
  EXPECT_EQ(f.place, PlaceClass::kDoorArea);
  EXPECT_TRUE(f.door_left);
  EXPECT_FALSE(f.door_right);
  EXPECT_NEAR(f.d_left_m + f.d_right_m, 2.0 + kDoor, 0.03);
}

TEST_F(FeaturesTest, CorridorEndAheadAndBehind) {
  const CorridorFeatures ahead = Features("hotel5", {44.0, 0.0, 0.0});
  SCOPED_TRACE(DescribeFeatures(ahead));
  EXPECT_EQ(ahead.place, PlaceClass::kCorridorEnd);
  EXPECT_NEAR(ahead.end_ahead_m, 1.0, 0.03);
  EXPECT_EQ(ahead.paper_place, PlaceClass::kCorridorEnd);  // one invalid region

  const CorridorFeatures behind = Features("hotel5", {44.0, 0.0, M_PI});
  EXPECT_EQ(behind.place, PlaceClass::kCorridorEnd) << DescribeFeatures(behind);
  EXPECT_NEAR(behind.end_behind_m, 1.0, 0.03);

  // 5 m from the end: the paper's rule already says "end" (one region), the
  // geometric class waits for corridor_end_distance_m.
  const CorridorFeatures five = Features("hotel5", {6.0, 0.0, 0.0});
  EXPECT_EQ(five.paper_place, PlaceClass::kCorridorEnd) << DescribeFeatures(five);
  EXPECT_EQ(five.place, PlaceClass::kCorridorMiddle);
  EXPECT_NEAR(five.end_behind_m, 6.0, 0.05);
}

TEST_F(FeaturesTest, OfficeJunctions) {
  const CorridorFeatures t = Features("office", {18.0, 0.0, 0.0});
  SCOPED_TRACE(DescribeFeatures(t));
  EXPECT_EQ(t.place, PlaceClass::kJunction);
  EXPECT_NEAR(t.width_m, 2.0, 0.03);
  bool found = false;
  for (const SideOpening& g : t.openings) {
    if (g.kind == OpeningKind::kJunction && g.side == Side::kLeft) {
      found = true;
      EXPECT_NEAR(g.begin_m, -1.0, 0.1);
      EXPECT_NEAR(g.end_m, 1.0, 0.1);
    }
  }
  EXPECT_TRUE(found);
  // Heading north in the branch at the T: the main corridor opens both ways.
  EXPECT_EQ(Features("office", {18.0, 0.2, M_PI / 2}).place, PlaceClass::kJunction);
  // L junction, arriving from the south and after turning east.
  EXPECT_EQ(Features("office", {18.0, 17.0, M_PI / 2}).place, PlaceClass::kJunction);
  EXPECT_EQ(Features("office", {18.0, 17.0, 0.0}).place, PlaceClass::kJunction);
  // Between doors in the main corridor: no junction.
  EXPECT_EQ(Features("office", {9.0, 0.0, 0.0}).place, PlaceClass::kCorridorMiddle);
}

TEST_F(FeaturesTest, HallIsOpenArea) {
  const CorridorFeatures f = Features("scenes", {28.0, 0.0, 0.0});
  EXPECT_FALSE(f.has_corridor) << DescribeFeatures(f);
  EXPECT_EQ(f.place, PlaceClass::kOpenArea);
}

TEST_F(FeaturesTest, InvalidRegionsMatchEq5) {
  const CorridorFeatures f = Features("hotel5", {21.0, 0.0, 0.0});
  const LaserScan scan = ScanIn("hotel5", {21.0, 0.0, 0.0});
  EXPECT_NEAR(f.theta_min_rad, std::asin(kW / 24.0), 0.002);
  EXPECT_NEAR(f.theta_max_rad, std::asin(kW / 12.0), 0.004);
  ASSERT_EQ(f.invalid_regions.size(), 2u);
  for (const InvalidRegion& r : f.invalid_regions) {
    EXPECT_TRUE(r.along_axis);
    EXPECT_TRUE(r.satisfies_eq6);
    EXPECT_FALSE(r.truncated);
    // Geometric width 2·asin(w/2D) on the midline, within a beam per edge.
    EXPECT_NEAR(r.width_rad, 2 * std::asin(kW / 24.0), 2 * scan.angle_increment_rad);
    EXPECT_NEAR(r.width_rad, r.expected_width_rad, 2 * scan.angle_increment_rad);
  }
  EXPECT_NE(f.invalid_regions[0].ahead, f.invalid_regions[1].ahead);
}

TEST_F(FeaturesTest, BadInputNamesTheField) {
  LaserScan good = ScanIn("hotel5", {21.0, 0.0, 0.0});
  LaserScan empty = good;
  empty.ranges_m.clear();
  empty.intensities.clear();
  absl::StatusOr<CorridorFeatures> f = ExtractCorridorFeatures(empty);
  EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(f.status().message(), HasSubstr("scan.ranges_m"));

  LaserScan nan = good;
  for (float& r : nan.ranges_m) r = std::numeric_limits<float>::quiet_NaN();
  f = ExtractCorridorFeatures(nan);
  EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(f.status().message(), HasSubstr("scan.ranges_m: every beam is NaN"));

  LaserScan intens = good;
  intens.intensities.resize(10);
  f = ExtractCorridorFeatures(intens);
  EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(f.status().message(), HasSubstr("scan.intensities"));

  LaserScan sizes = good;
  sizes.ranges_m.resize(200);
  sizes.intensities.clear();
  f = ExtractCorridorFeatures(sizes);
  EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(f.status().message(), HasSubstr("scan.angle_max_rad"));

  LaserScan inc = good;
  inc.angle_increment_rad = 0;
  EXPECT_THAT(ExtractCorridorFeatures(inc).status().message(), HasSubstr("angle_increment_rad"));

  CorridorFeatureOptions bad;
  bad.expected_door_depth_m = -1;
  f = ExtractCorridorFeatures(good, bad);
  EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(f.status().message(), HasSubstr("options.expected_door_depth_m"));
}

TEST_F(FeaturesTest, NoReturnsAnywhereIsOpenAreaNotAnError) {
  LaserScan scan = ScanIn("hotel5", {21.0, 0.0, 0.0});
  for (float& r : scan.ranges_m) r = std::numeric_limits<float>::infinity();
  absl::StatusOr<CorridorFeatures> f = ExtractCorridorFeatures(scan);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->place, PlaceClass::kOpenArea);
  ASSERT_EQ(f->invalid_regions.size(), 1u);
  EXPECT_EQ(f->invalid_regions[0].num_beams, 400);
}

TEST_F(FeaturesTest, LegacyAndMixedInvalidCodesAreTolerated) {
  LaserScan scan = ScanIn("hotel5", {21.0, 0.0, 0.0});
  for (size_t i = 0; i < scan.ranges_m.size(); i += 7) scan.ranges_m[i] = 0.0f;  // legacy
  for (size_t i = 3; i < scan.ranges_m.size(); i += 11) {
    scan.ranges_m[i] = std::numeric_limits<float>::quiet_NaN();
  }
  const CorridorFeatures f = ExtractCorridorFeatures(scan).value();
  EXPECT_TRUE(f.has_corridor) << DescribeFeatures(f);
  EXPECT_NEAR(f.width_m, kW, 0.03);
}

}  // namespace
}  // namespace signmap::laser
