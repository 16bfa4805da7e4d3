// Scan matching against maps built on the simulator, and LaserSlam2D over
// whole tours with noisy odometry: the corrected trajectory must beat
// odometry alone.
#include "libs/laser/scan_matcher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "libs/laser/laser_slam_2d.h"
#include "libs/laser/laser_test_util.h"
#include "libs/laser/occupancy_grid_mapper.h"
#include "libs/laser/scan_points.h"
#include "libs/sim/builtin_worlds.h"

namespace signmap::laser {
namespace {

constexpr double kDeg = M_PI / 180.0;

class MatcherTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world_ = sim::BuiltinWorld("hotel5").value();
    laser_ = std::make_unique<sim::LaserSimulator>(sim::LaserSimulator::Create(world_, {}).value());
    mapper_ = std::make_unique<OccupancyGridMapper>(OccupancyGridMapper::Create().value());
    for (int i = 0; i <= 60; ++i) {
      const Pose2D pose{1.0 + 0.5 * i, 0.0, 0.0};
      ASSERT_TRUE(mapper_->InsertScan(laser_->Scan(pose, 0, 1000 + i), pose).ok());
    }
  }
  sim::World world_;
  std::unique_ptr<sim::LaserSimulator> laser_;
  std::unique_ptr<OccupancyGridMapper> mapper_;
};

TEST_F(MatcherTest, RecoversAPerturbedPose) {
  const CorrelativeScanMatcher matcher = CorrelativeScanMatcher::Create().value();
  for (const Pose2D truth : {Pose2D{10.3, 0.2, 0.05}, Pose2D{20.7, -0.25, -0.1}}) {
    const LaserScan scan = laser_->Scan(truth, 0, 7);
    const Eigen::Vector2d c(truth.x_m, truth.y_m);
    const LikelihoodField field = LikelihoodField::FromMapper(*mapper_, c - Eigen::Vector2d(14, 14),
                                                              c + Eigen::Vector2d(14, 14), 0.08);
    const Pose2D prior{truth.x_m + 0.15, truth.y_m - 0.1, truth.yaw_rad + 3 * kDeg};
    absl::StatusOr<ScanMatchResult> r = matcher.Match(field, ScanToPoints(scan), prior);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_NEAR(r->T_map_laser.x_m, truth.x_m, 0.03);
    EXPECT_NEAR(r->T_map_laser.y_m, truth.y_m, 0.02);
    EXPECT_NEAR(r->T_map_laser.yaw_rad, truth.yaw_rad, 0.5 * kDeg);
    EXPECT_GT(r->score, r->prior_score);
    EXPECT_GT(r->score, 0.5);
  }
}

TEST_F(MatcherTest, BadInput) {
  const CorrelativeScanMatcher matcher = CorrelativeScanMatcher::Create().value();
  const LikelihoodField empty;
  EXPECT_EQ(matcher.Match(empty, {{1, 0}, {2, 0}, {3, 0}}, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  const LikelihoodField field = LikelihoodField::FromMapper(*mapper_, {0, -2}, {30, 2}, 0.08);
  absl::StatusOr<ScanMatchResult> r = matcher.Match(field, {}, {});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr("points_laser"));
  r = matcher.Match(field, {{1, 0}, {2, 0}, {3, 0}}, {std::nan(""), 0, 0});
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr("prior_T_map_laser"));
  CorrelativeScanMatcherOptions bad;
  bad.coarse_factor = 0;
  EXPECT_THAT(CorrelativeScanMatcher::Create(bad).status().message(),
              ::testing::HasSubstr("options.coarse_factor"));
}

double Rmse(const std::vector<Pose2D>& a, const std::vector<Pose2D>& b, double* yaw_rmse) {
  double s = 0, sy = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    s += std::pow(a[i].x_m - b[i].x_m, 2) + std::pow(a[i].y_m - b[i].y_m, 2);
    sy += std::pow(Pose2D::NormalizeAngle(a[i].yaw_rad - b[i].yaw_rad), 2);
  }
  *yaw_rmse = std::sqrt(sy / a.size());
  return std::sqrt(s / a.size());
}

class SlamTourTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SlamTourTest, ScanMatchingBeatsOdometry) {
  const sim::World world = sim::BuiltinWorld(GetParam()).value();
  sim::RobotOptions ro;  // default odometry noise
  ro.seed = 7;
  const testing::SimRun run = testing::DriveTour(world, {}, ro);
  auto slam = LaserSlam2D::Create().value();
  std::vector<Pose2D> estimate;
  for (size_t i = 0; i < run.scans.size(); ++i) {
    absl::StatusOr<SlamUpdate> u = slam->AddScan(run.scans[i], run.odom[i]);
    ASSERT_TRUE(u.ok()) << u.status();
    estimate.push_back(u->T_map_base);
  }
  double odom_yaw = 0, slam_yaw = 0;
  const double odom = Rmse(run.odom, run.truth, &odom_yaw);
  const double ours = Rmse(estimate, run.truth, &slam_yaw);
  std::printf(
      "%s tour, %zu scans: position RMSE odometry %.3f m, scan matching %.3f m; yaw RMSE "
      "%.2f vs %.2f deg; %lld/%lld scans matched; final error %.3f vs %.3f m\n",
      GetParam().c_str(), run.scans.size(), odom, ours, odom_yaw / kDeg, slam_yaw / kDeg,
      static_cast<long long>(slam->num_matched()), static_cast<long long>(slam->num_scans()),
      std::hypot(run.odom.back().x_m - run.truth.back().x_m,
                 run.odom.back().y_m - run.truth.back().y_m),
      std::hypot(estimate.back().x_m - run.truth.back().x_m,
                 estimate.back().y_m - run.truth.back().y_m));
  EXPECT_LT(ours, 0.5 * odom);
  EXPECT_LT(slam_yaw, odom_yaw);
  EXPECT_GT(slam->num_matched(), 0.9 * slam->num_scans());
}

INSTANTIATE_TEST_SUITE_P(Worlds, SlamTourTest, ::testing::Values("hotel5", "loop"));

TEST(LaserSlam2DTest, RejectsBadInput) {
  auto slam = LaserSlam2D::Create().value();
  LaserScan empty;
  EXPECT_THAT(slam->AddScan(empty, {}).status().message(), ::testing::HasSubstr("scan.ranges_m"));
  EXPECT_EQ(slam->num_scans(), 0);
  LaserSlam2DOptions bad;
  bad.likelihood_sigma_m = 0;
  EXPECT_THAT(LaserSlam2D::Create(bad).status().message(),
              ::testing::HasSubstr("options.likelihood_sigma_m"));
}

}  // namespace
}  // namespace signmap::laser
