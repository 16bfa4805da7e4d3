// The visual-only mode (motion_model.h): the constant-velocity prior, the
// median-depth scale, and the tracker without odometry on a simulator drive
// against the simulator's truth (Sim(3)-aligned ATE).
#include "libs/vslam/motion_model.h"

#include <cmath>

#include "gtest/gtest.h"
#include "libs/vslam/evaluation.h"

namespace signmap::vslam {
namespace {

Eigen::Isometry3d Pose(double yaw_rad, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = t;
  return T;
}

TEST(ConstantVelocityModelTest, RepeatsTheLastMotionAfterTwoTrackedFrames) {
  ConstantVelocityModel m;
  EXPECT_TRUE(m.Predict().isApprox(Eigen::Isometry3d::Identity()));
  const Eigen::Isometry3d a = Pose(0.0, {0, 0, 0});
  const Eigen::Isometry3d b = Pose(0.05, {0.1, 0, 0.02});
  m.Update(a, true);
  EXPECT_FALSE(m.has_velocity());
  EXPECT_TRUE(m.Predict().isApprox(a));  // no velocity yet: the last pose
  m.Update(b, true);
  ASSERT_TRUE(m.has_velocity());
  const Eigen::Isometry3d expected = b * (a.inverse() * b);
  EXPECT_TRUE(m.Predict().isApprox(expected, 1e-12));
  // A LOST frame clears the velocity; the next prediction is that pose.
  const Eigen::Isometry3d c = Pose(0.2, {0.3, 0, 0.1});
  m.Update(c, false);
  EXPECT_FALSE(m.has_velocity());
  EXPECT_TRUE(m.Predict().isApprox(c));
  m.Update(b, true);  // one OK frame after a LOST one: still no velocity
  EXPECT_FALSE(m.has_velocity());
}

TEST(MedianDepthScaleTest, ScalesTheSelectedMedianToTheTarget) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 2}, {0, 0, 4}, {0, 0, 100}, {0, 0, 6}};
  EXPECT_NEAR(MedianDepthScale(p, {true, true, false, true}, 1.0), 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(MedianDepthScale(p, {false, false, false, false}, 1.0), 1.0);
}

TEST(VisualOnlyOptionsTest, RejectsBadValuesNamingTheField) {
  VisualOnlyOptions o;
  o.init_min_frames = 0;
  EXPECT_NE(o.Validate().message().find("init_min_frames"), std::string::npos);
  o = {};
  o.init_median_depth = -1;
  EXPECT_NE(o.Validate().message().find("init_median_depth"), std::string::npos);
}

// Without odometry on hotel5 (10 m): initialization by parallax, then the
// trajectory matches the truth up to a similarity.
TEST(VisualOnlyTrackingTest, Hotel5WithoutOdometryMatchesTruthUpToScale) {
  SimEvalOptions o;
  o.drive.world = "hotel5";
  o.max_distance_m = 10.0;
  o.vo.visual_only.enabled = true;
  absl::StatusOr<SlamEvalResult> r = EvaluateOnSimulator(o);
  ASSERT_TRUE(r.ok()) << r.status();
  std::printf("%s\n", FormatSlamEval("hotel5 visual-only", *r).c_str());
  EXPECT_GE(r->first_ok_frame, 0);
  EXPECT_GT(r->ok_frames, 0.7 * r->frames);
  EXPECT_GT(r->sim3_ate_frames, 0.5 * r->frames);
  // The camera moves ~10 m: a Sim(3) ATE of a few cm is a real trajectory
  // (a motionless estimate scores several metres).
  EXPECT_LT(r->sim3_ate_rmse_m, 0.3);
  EXPECT_LT(r->sim3_ate_rmse_m, 0.1 * r->sim3_static_rmse_m);
}

}  // namespace
}  // namespace signmap::vslam
