// Wheel odometry in the tracker (odometry edges in local BA, the per-frame
// odometry prior, weak-tracking keyframes) against the simulator's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "libs/vslam/evaluation.h"
#include "libs/vslam/pose_optimizer.h"
#include "libs/vslam/tracker.h"

namespace signmap::vslam {
namespace {

// The per-frame prior of pose_optimizer.h: with good observations a wrong
// prior of low weight leaves the pose at the visual solution; with a single
// observation (which cannot fix a pose) the prior brings it to the truth.
TEST(TrackerOdometryTest, PosePriorHoldsWhatTheObservationsDoNot) {
  PinholeCamera camera = *PinholeCamera::Create(CameraIntrinsics{});
  Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
  T_true.translation() << 0.1, -0.05, 0.3;
  std::vector<PoseObservation> obs;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d p_w(-1.5 + 0.08 * i, -0.6 + 0.03 * (i % 7), 3.0 + 0.05 * (i % 11));
    obs.push_back({p_w, camera.Project(T_true * p_w), 1.0});
  }
  // Good observations, prior 0.2 m off with σ = 0.1 m: visual pose wins.
  PosePrior prior;
  prior.T_cw = T_true;
  prior.T_cw.translation().x() += 0.2;
  prior.information.diagonal() << 1e2, 1e2, 1e2, 1e2, 1e2, 1e2;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  PoseRefineResult r = RefinePose(camera, obs, &T, {}, &prior);
  EXPECT_EQ(r.inliers, 40);
  EXPECT_LT((T.translation() - T_true.translation()).norm(), 0.01);
  // One observation only (a pose is not determined by it): the prior at the
  // truth brings the pose there.
  std::vector<PoseObservation> one = {obs[0]};
  prior.T_cw = T_true;
  prior.information.diagonal() << 1e4, 1e4, 1e4, 1e4, 1e4, 1e4;
  T = Eigen::Isometry3d::Identity();
  r = RefinePose(camera, one, &T, {}, &prior);
  EXPECT_LT((T.translation() - T_true.translation()).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(T.linear() * T_true.linear().transpose()).angle(), 1e-3);
}

// `loop` at 320×240 with 600 features (the loop-closing test's camera) and
// the odometry edges on (the default): the first corridor is tracked without
// a loss. Before the weak-tracking keyframe rule the map had 48 points after
// initialization and tracking was lost from frame 6 on (3 resets in 76 m).
TEST(TrackerOdometryTest, LoopLowResolutionTracksTheFirstCorridor) {
  SimEvalOptions o;
  o.drive.world = "loop";
  o.drive.cruise_speed_m_s = 1.0;
  o.drive.intrinsics.width_px = 320;
  o.drive.intrinsics.height_px = 240;
  o.drive.intrinsics.fx = o.drive.intrinsics.fy = 262.5;
  o.drive.intrinsics.cx = 159.5;
  o.drive.intrinsics.cy = 119.5;
  o.vo.orb.num_features = 600;
  o.max_distance_m = 12.0;
  ASSERT_TRUE(o.vo.mapping.ba.odometry_edges);
  absl::StatusOr<SlamEvalResult> r = EvaluateOnSimulator(o);
  ASSERT_TRUE(r.ok()) << r.status();
  std::printf("%s\n", FormatSlamEval("loop 320x240, 600 features, 12 m", *r).c_str());
  for (size_t i = 0; i < r->lost_reasons.size() && i < 10; ++i)
    std::printf("  %s\n", r->lost_reasons[i].c_str());
  EXPECT_EQ(r->lost_frames, 0);
  EXPECT_EQ(r->resets, 0);
  EXPECT_LE(r->first_ok_frame, 10);
  // Straight corridor: the ATE is against the truth without alignment.
  EXPECT_LT(r->ate_rmse_m, 0.10);
}

}  // namespace
}  // namespace signmap::vslam
