#include "libs/sim/robot.h"

#include <gtest/gtest.h>

#include <cmath>

#include "libs/sim/builtin_worlds.h"

namespace signmap::sim {
namespace {

RobotOptions Quiet() {
  RobotOptions o;
  o.odometry_noise = OdometryNoise::None();
  return o;
}

TEST(DiffDriveRobotTest, IntegratesStraightAndArcExactly) {
  const World w = BuiltinWorld("loop").value();
  DiffDriveRobot r(w, Quiet(), {1, 1, 0});
  for (int i = 0; i < 100; ++i) r.Step(0.5, 0.0, 0.1);  // 5 m east
  EXPECT_NEAR(r.pose().x_m, 6.0, 1e-9);
  EXPECT_NEAR(r.pose().y_m, 1.0, 1e-9);
  EXPECT_NEAR(r.time_s(), 10.0, 1e-9);
  // A quarter circle of radius 0.5: v = 0.5, w = 1 for pi/2 s.
  DiffDriveRobot q(w, Quiet(), {5, 1, 0});
  const int n = 157;
  for (int i = 0; i < n; ++i) q.Step(0.5, 1.0, M_PI / 2 / n);
  EXPECT_NEAR(q.pose().x_m, 5.5, 1e-9);
  EXPECT_NEAR(q.pose().y_m, 1.5, 1e-9);
  EXPECT_NEAR(q.pose().yaw_rad, M_PI / 2, 1e-9);
}

TEST(DiffDriveRobotTest, OdometryWithoutNoiseEqualsTruth) {
  const World w = BuiltinWorld("loop").value();
  DiffDriveRobot r(w, Quiet(), w.start);
  for (int i = 0; i < 200; ++i) r.Step(0.4, std::sin(0.05 * i), 0.05);
  const Odometry o = r.odometry();
  EXPECT_DOUBLE_EQ(o.pose_odom_base.x_m, r.pose().x_m);
  EXPECT_DOUBLE_EQ(o.pose_odom_base.y_m, r.pose().y_m);
  EXPECT_DOUBLE_EQ(o.pose_odom_base.yaw_rad, r.pose().yaw_rad);
  EXPECT_DOUBLE_EQ(o.stamp_s, r.time_s());
}

Pose2D DriveNoisy(uint64_t seed) {
  const World w = BuiltinWorld("hotel5").value();
  RobotOptions o;
  o.seed = seed;
  DiffDriveRobot r(w, o, w.start);
  for (int i = 0; i < 400; ++i) r.Step(0.5, 0.0, 0.05);  // 10 m
  EXPECT_NEAR(r.pose().x_m, w.start.x_m + 10.0, 1e-9);
  return r.odometry().pose_odom_base;
}

TEST(DiffDriveRobotTest, NoisyOdometryIsDeterministicPerSeed) {
  const Pose2D a = DriveNoisy(1), b = DriveNoisy(1), c = DriveNoisy(2);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.y_m, b.y_m);
  EXPECT_EQ(a.yaw_rad, b.yaw_rad);
  EXPECT_NE(a.x_m, c.x_m);
  EXPECT_NE(a.yaw_rad, c.yaw_rad);
  // Drift is plausible: σ_s = sqrt(alpha3 · 10 m) ≈ 7 cm; 5σ bound.
  EXPECT_NEAR(a.x_m, 10.75, 0.35);
  EXPECT_GT(std::abs(a.x_m - 10.75) + std::abs(a.y_m), 0.0);
}

TEST(DiffDriveRobotTest, WallsStopTranslationButNotRotation) {
  const World w = BuiltinWorld("hotel5").value();
  DiffDriveRobot r(w, Quiet(), {3.0, 0.0, M_PI / 2});
  bool collided = false;
  for (int i = 0; i < 50; ++i) collided |= !r.Step(0.5, 0.0, 0.1);  // 2.5 m toward a 0.925 m wall
  EXPECT_TRUE(collided);
  EXPECT_LE(r.pose().y_m, 0.925 - 0.2 + 1e-9);
  EXPECT_GT(r.pose().y_m, 0.925 - 0.2 - 0.03);
  const double yaw = r.pose().yaw_rad;
  EXPECT_TRUE(r.Step(0.0, 1.0, 0.5));
  EXPECT_NEAR(Pose2D::NormalizeAngle(r.pose().yaw_rad - yaw), 0.5, 1e-9);
}

TEST(PathFollowerTest, ReachesTheGoalAlongTheMidline) {
  const World w = BuiltinWorld("hotel5").value();
  DiffDriveRobot r(w, Quiet(), {1.0, 0.3, 0.2});
  double max_dev = 0;
  PathFollower f({{1.0, 0.0}, {20.0, 0.0}});
  for (double t = 0; !f.done() && t < 120; t += 0.02) {
    const VelocityCommand c = f.Update(r.pose());
    r.Step(c.linear_m_s, c.angular_rad_s, 0.02);
    if (r.pose().x_m > 5) max_dev = std::max(max_dev, std::abs(r.pose().y_m));
  }
  EXPECT_TRUE(f.done());
  EXPECT_NEAR(r.pose().x_m, 20.0, 0.11);
  EXPECT_NEAR(r.pose().y_m, 0.0, 0.11);
  EXPECT_LT(max_dev, 0.05);  // converged onto the midline
}

TEST(PathFollowerTest, EveryBuiltinTourCompletesWithoutCollisions) {
  for (const std::string& name : BuiltinWorldNames()) {
    SCOPED_TRACE(name);
    const World w = BuiltinWorld(name).value();
    DiffDriveRobot r(w, Quiet(), w.start);
    std::vector<Eigen::Vector2d> path = {{w.start.x_m, w.start.y_m}};
    path.insert(path.end(), w.tour.begin(), w.tour.end());
    PathFollower f(path);
    int collisions = 0;
    double t = 0;
    for (; !f.done() && t < 900; t += 0.02) {
      const VelocityCommand c = f.Update(r.pose());
      collisions += !r.Step(c.linear_m_s, c.angular_rad_s, 0.02);
    }
    EXPECT_TRUE(f.done()) << "t=" << t << " at " << r.pose().x_m << "," << r.pose().y_m;
    EXPECT_EQ(collisions, 0);
    EXPECT_LT((Eigen::Vector2d(r.pose().x_m, r.pose().y_m) - w.tour.back()).norm(), 0.11);
  }
}

}  // namespace
}  // namespace signmap::sim
