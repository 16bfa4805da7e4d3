#include "libs/sim/laser.h"

#include <gtest/gtest.h>

#include <cmath>

#include "libs/sim/builtin_worlds.h"

namespace signmap::sim {
namespace {

constexpr double kHalfWidth = 0.925;  // hotel5: w = 1.85 m
constexpr double kDoorDepth = 0.15;   // d_door

class Hotel5LaserTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world_ = BuiltinWorld("hotel5").value();
    auto laser = LaserSimulator::Create(world_, options_);
    ASSERT_TRUE(laser.ok()) << laser.status();
    laser_ = std::make_unique<LaserSimulator>(*laser);
  }
  // Beam index for angle a in the sensor frame (angle_min = -pi, 0.9°).
  static size_t Beam(double a) {
    return static_cast<size_t>(std::lround((a + M_PI) / (2 * M_PI / 400))) % 400;
  }

  World world_;
  LaserOptions options_;
  std::unique_ptr<LaserSimulator> laser_;
};

TEST_F(Hotel5LaserTest, ScanLayoutIsRplidarLike) {
  const LaserScan s = laser_->Scan({3.0, 0.0, 0.0}, 12.5, 0);
  EXPECT_EQ(s.ranges_m.size(), 400u);
  EXPECT_EQ(s.intensities.size(), 400u);
  EXPECT_NEAR(s.angle_increment_rad, 0.9 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(s.angle_min_rad, -M_PI);
  EXPECT_DOUBLE_EQ(s.range_min_m, 0.15);
  EXPECT_DOUBLE_EQ(s.range_max_m, 12.0);
  EXPECT_DOUBLE_EQ(s.stamp_s, 12.5);
  EXPECT_NEAR(s.BeamAngle(Beam(M_PI / 2)), M_PI / 2, 1e-12);
}

TEST_F(Hotel5LaserTest, MidlineBetweenDoorsSeesBothWallsAtHalfTheWidth) {
  // x = 3.0 is between door pairs (1.5 and 4.5) and clear of the plates.
  const double sigma = options_.range_noise_stddev_m;
  for (uint64_t k = 0; k < 20; ++k) {
    const LaserScan s = laser_->Scan({3.0, 0.0, 0.0}, 0, k);
    EXPECT_NEAR(s.ranges_m[Beam(M_PI / 2)], kHalfWidth, 3 * sigma);   // d_L
    EXPECT_NEAR(s.ranges_m[Beam(-M_PI / 2)], kHalfWidth, 3 * sigma);  // d_R
  }
  // Eq 1 exactly without noise.
  const LaserHit left = laser_->CastRay({3.0, 0}, {0, 1}, 12),
                 right = laser_->CastRay({3.0, 0}, {0, -1}, 12);
  EXPECT_NEAR(left.range_m + right.range_m, 1.85, 1e-12);
}

TEST_F(Hotel5LaserTest, DoorAreaAddsTwiceTheRecessDepth) {
  // x = 1.5: a door pair (eq 2: d_L + d_R = w + 2 d_door).
  const LaserHit left = laser_->CastRay({1.5, 0}, {0, 1}, 12),
                 right = laser_->CastRay({1.5, 0}, {0, -1}, 12);
  EXPECT_NEAR(left.range_m + right.range_m, 1.85 + 2 * kDoorDepth, 1e-12);
  double sum = 0;
  const int n = 50;
  for (int k = 0; k < n; ++k) {
    const LaserScan s = laser_->Scan({1.5, 0.0, 0.0}, 0, k);
    sum += s.ranges_m[Beam(M_PI / 2)] + s.ranges_m[Beam(-M_PI / 2)];
  }
  EXPECT_NEAR(sum / n, 1.85 + 2 * kDoorDepth,
              3 * options_.range_noise_stddev_m * std::sqrt(2.0 / n));
}

TEST_F(Hotel5LaserTest, BeyondRangeIsPositiveInfinityInTwoOppositeRegions) {
  // Mid-corridor, both ends are > 12 m away: two invalid-return regions around
  // 0 and pi, each 2·arcsin(w / 2 D_max) wide (paper 000 eq 5).
  const LaserScan s = laser_->Scan({22.5, 0.0, 0.0}, 0, 3);
  const double theta = 2 * std::asin(1.85 / (2 * 12.0));
  const double beams = theta / s.angle_increment_rad;
  int front = 0, back = 0;
  for (size_t i = 0; i < s.ranges_m.size(); ++i) {
    if (!std::isinf(s.ranges_m[i])) continue;
    EXPECT_GT(s.ranges_m[i], 0) << "beyond range must be +inf (REP-117)";
    EXPECT_EQ(s.intensities[i], 0.0f);
    const double a = s.BeamAngle(i);
    (std::abs(a) < M_PI / 2 ? front : back)++;
    EXPECT_TRUE(std::abs(a) < theta || std::abs(a) > M_PI - theta) << a;
  }
  EXPECT_NEAR(front, beams, 2.0);
  EXPECT_NEAR(back, beams, 2.0);
  // At the corridor end: only one region.
  const LaserScan e = laser_->Scan({1.0, 0.0, 0.0}, 0, 3);
  int inf_back = 0, inf_front = 0;
  for (size_t i = 0; i < e.ranges_m.size(); ++i) {
    if (std::isinf(e.ranges_m[i])) (std::abs(e.BeamAngle(i)) < M_PI / 2 ? inf_front : inf_back)++;
  }
  EXPECT_GT(inf_front, 0);
  EXPECT_EQ(inf_back, 0);
}

TEST_F(Hotel5LaserTest, PlatesAreMoreReflective) {
  // North plate of door 501 (x = 1.5) is at x = 2.25 on y = +0.925.
  const LaserScan at_plate = laser_->Scan({2.25, 0.0, 0.0}, 0, 1);
  const LaserScan at_wall = laser_->Scan({3.0, 0.0, 0.0}, 0, 1);
  const size_t up = Beam(M_PI / 2);
  EXPECT_GT(at_plate.intensities[up], 0.8);
  EXPECT_NEAR(at_wall.intensities[up], options_.wall_reflectivity, 0.1);
  EXPECT_GT(at_plate.intensities[up], at_wall.intensities[up] + 0.3);
  // The door leaf reads as a door.
  EXPECT_NEAR(laser_->CastRay({1.5, 0}, {0, 1}, 12).reflectivity, options_.door_reflectivity,
              1e-12);
  for (float i : at_plate.intensities) {
    EXPECT_GE(i, 0.0f);
    EXPECT_LE(i, 1.0f);
  }
}

TEST_F(Hotel5LaserTest, DeterministicForASeedAndIndex) {
  const LaserScan a = laser_->Scan({10.0, 0.1, 0.3}, 0, 7),
                  b = laser_->Scan({10.0, 0.1, 0.3}, 0, 7);
  const LaserScan c = laser_->Scan({10.0, 0.1, 0.3}, 0, 8);
  EXPECT_EQ(a.ranges_m, b.ranges_m);
  EXPECT_EQ(a.intensities, b.intensities);
  EXPECT_NE(a.ranges_m, c.ranges_m);
  LaserOptions other = options_;
  other.seed = 99;
  const LaserScan d = LaserSimulator::Create(world_, other)->Scan({10.0, 0.1, 0.3}, 0, 7);
  EXPECT_NE(a.ranges_m, d.ranges_m);
}

TEST_F(Hotel5LaserTest, MountOffsetAndHeadingAreApplied) {
  LaserOptions o = options_;
  o.range_noise_stddev_m = 0;
  o.mount = {0.1, 0.2, 0.0};  // 10 cm forward, 20 cm left of base_link
  const LaserScan s = LaserSimulator::Create(world_, o)->Scan({3.0, 0.0, M_PI / 2}, 0, 0);
  // Robot at (3, 0) facing +y: the sensor sits at (2.8, 0.1) in map.
  EXPECT_NEAR(s.ranges_m[Beam(0)], 0.825, 1e-5);       // forward: north wall
  EXPECT_NEAR(s.ranges_m[Beam(M_PI)], 1.025, 1e-5);    // backward: south wall
  EXPECT_NEAR(s.ranges_m[Beam(M_PI / 2)], 2.8, 1e-5);  // left = -x: the west end wall
}

TEST(LaserTest, TooCloseIsNegativeInfinityAndOptionsValidate) {
  World w;
  w.name = "box";
  w.spaces.push_back({"r", SpaceKind::kRoom, {0, 0, 0.25, 0.25}});
  w.start = {0.15, 0.1, 0};
  LaserOptions o;
  auto laser = LaserSimulator::Create(w, o);
  ASSERT_TRUE(laser.ok());
  const LaserScan s = laser->Scan({0.15, 0.1, 0}, 0, 0);
  EXPECT_EQ(s.ranges_m[200], -std::numeric_limits<float>::infinity());  // wall 0.10 m ahead
  o.range_max_m = 0.1;
  EXPECT_FALSE(LaserSimulator::Create(w, o).ok());
}

TEST(LaserTest, GridCastAgreesWithBruteForceInTheOffice) {
  const World w = BuiltinWorld("office").value();
  LaserOptions o;
  auto laser = LaserSimulator::Create(w, o);
  ASSERT_TRUE(laser.ok());
  const auto& walls = laser->walls();
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(18, 0), Eigen::Vector2d(18, 17), Eigen::Vector2d(5.3, 0.4)}) {
    for (int i = 0; i < 720; ++i) {
      const double a = i * M_PI / 360 + 0.001;
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      double best = std::numeric_limits<double>::infinity();
      for (const WallSegment& s : walls) {
        const Eigen::Vector2d e = s.b - s.a;
        const double den = d.x() * e.y() - d.y() * e.x();
        if (std::abs(den) < 1e-15) continue;
        const Eigen::Vector2d q = s.a - p;
        const double t = (q.x() * e.y() - q.y() * e.x()) / den,
                     u = (q.x() * d.y() - q.y() * d.x()) / den;
        if (t > 1e-9 && u >= 0 && u <= 1) best = std::min(best, t);
      }
      const LaserHit hit = laser->CastRay(p, d, 100.0);
      if (std::isinf(best)) {
        EXPECT_TRUE(std::isinf(hit.range_m));
      } else {
        EXPECT_NEAR(hit.range_m, best, 1e-9) << p.transpose() << " a=" << a;
      }
    }
  }
}

}  // namespace
}  // namespace signmap::sim
