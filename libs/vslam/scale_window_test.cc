// The scale window of local mapping (local_mapping.h: a periodic BA of the
// last keyframes with their wheel-odometry edges) against the simulator's
// truth: the visual trajectory keeps the wheels' metric scale, so its SE(3)
// ATE is not worse than the odometry's own. Low resolution (320×240, 600
// features) keeps the binary short.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "libs/vslam/evaluation.h"
#include "libs/vslam/local_ba.h"
#include "libs/vslam/scale_window.h"

namespace signmap::vslam {
namespace {

// Length of the polyline through the positions of `t` [m].
double PathLength(const trajectory_eval::Trajectory& t) {
  double length = 0;
  for (size_t i = 1; i < t.size(); ++i) length += (t.position(i) - t.position(i - 1)).norm();
  return length;
}

SimEvalOptions OfficeLowResolution(double distance_m) {
  SimEvalOptions o;
  o.drive.world = "office";
  o.drive.intrinsics.width_px = 320;
  o.drive.intrinsics.height_px = 240;
  o.drive.intrinsics.fx = o.drive.intrinsics.fy = 262.5;
  o.drive.intrinsics.cx = 159.5;
  o.drive.intrinsics.cy = 119.5;
  o.vo.orb.num_features = 600;
  o.max_distance_m = distance_m;
  return o;
}

TEST(ScaleWindowTest, BadOptionsAreInvalidArgument) {
  VisualOdometryOptions o;
  o.mapping.scale_window_keyframes = 1;
  absl::Status s = o.Validate();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("scale_window_keyframes"), std::string::npos);
  o.mapping.scale_window_period = 0;  // off: the window size is not used
  EXPECT_TRUE(o.Validate().ok());
  o.mapping.scale_window_period = -1;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  // Deferred: the merge must come within the period.
  o = VisualOdometryOptions();
  o.mapping.scale_window_deferred = true;
  o.mapping.scale_window_merge_keyframes = 0;
  s = o.Validate();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("scale_window_merge_keyframes"), std::string::npos);
  o.mapping.scale_window_merge_keyframes = o.mapping.scale_window_period + 1;
  s = o.Validate();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("scale_window_merge_keyframes"), std::string::npos);
  o.mapping.scale_window_merge_keyframes = o.mapping.scale_window_period;
  EXPECT_TRUE(o.Validate().ok());
  Map map;
  DeferredScaleWindow window;
  EXPECT_EQ(window.Start(*PinholeCamera::Create(CameraIntrinsics{}), 0, 50, {}, 5, 5, map).code(),
            absl::StatusCode::kNotFound);
  EXPECT_FALSE(window.pending());
  EXPECT_EQ(WindowBundleAdjust(*PinholeCamera::Create(CameraIntrinsics{}), 0, 50, {}, 5, &map)
                .status()
                .code(),
            absl::StatusCode::kNotFound);
}

// The drive kept the odometry's scale: no frame lost, no reset, a keyframe
// path (est_m) within 0.2 % of the truth's (truth_m > 20 m) and an SE(3) ATE
// at most the odometry's.
void ExpectKeepsTheOdometryScale(const SlamEvalResult& r, double est_m, double truth_m) {
  EXPECT_EQ(r.lost_frames, 0);
  EXPECT_EQ(r.resets, 0);
  ASSERT_GT(truth_m, 20.0);
  EXPECT_LT(std::abs(est_m / truth_m - 1.0), 0.002);
  EXPECT_EQ(r.ate_alignment, "SE(3)");
  EXPECT_LE(r.ate_rmse_m, r.odometry_ate_rmse_m);
}

// office, first 25 m (two corners), 0.5 m/s. Measured (2026-12-13, seed 1):
// without the scale window (scale_window_period = 0) the keyframe path was
// 0.35 % short (24.903 m against 24.991 m) and the SE(3) ATE 0.047 m against
// 0.042 m for odometry; with it 0.03 % long and 0.033 m.
TEST(ScaleWindowTest, OfficeKeepsTheOdometryScale) {
  SimEvalOptions o = OfficeLowResolution(25.0);
  ASSERT_GT(o.vo.mapping.scale_window_period, 0);
  absl::StatusOr<SlamEvalResult> r = EvaluateOnSimulator(o);
  ASSERT_TRUE(r.ok()) << r.status();
  const double est_m = PathLength(r->keyframe_estimate);
  const double truth_m = PathLength(r->keyframe_truth);
  std::printf("%s\nkeyframe path %.3f m, truth %.3f m (ratio %.4f)\n",
              FormatSlamEval("office 320x240, 600 features, 25 m", *r).c_str(), est_m, truth_m,
              est_m / truth_m);
  ExpectKeepsTheOdometryScale(*r, est_m, truth_m);
}

// Frames whose scale window ran (synchronous) or was merged (deferred): the
// sw_poses field of SlamEvalResult::frame_log is not 0.
int WindowFrames(const SlamEvalResult& r) {
  int n = 0;
  for (const std::string& line : r.frame_log) {
    std::istringstream in(line);
    std::string field;
    for (int i = 0; i < 13 && in >> field; ++i) {
    }
    n += field != "0" ? 1 : 0;
  }
  return n;
}

// The deferred window (scale_window.h: solved on a worker thread, merged 5
// keyframes later) on the same drive keeps the scale as well as the
// synchronous one.
TEST(ScaleWindowTest, DeferredOfficeKeepsTheOdometryScale) {
  SimEvalOptions o = OfficeLowResolution(25.0);
  o.vo.mapping.scale_window_deferred = true;
  absl::StatusOr<SlamEvalResult> r = EvaluateOnSimulator(o);
  ASSERT_TRUE(r.ok()) << r.status();
  const double est_m = PathLength(r->keyframe_estimate);
  const double truth_m = PathLength(r->keyframe_truth);
  std::printf("%s\nkeyframe path %.3f m, truth %.3f m (ratio %.4f), %d windows merged\n",
              FormatSlamEval("office 320x240, 600 features, 25 m, deferred", *r).c_str(), est_m,
              truth_m, est_m / truth_m, WindowFrames(*r));
  EXPECT_GE(WindowFrames(*r), 5);
  ExpectKeepsTheOdometryScale(*r, est_m, truth_m);
}

// The merge point is counted in keyframes, not in time: two runs of the same
// drive give bit-identical frame and keyframe poses however the worker was
// scheduled.
TEST(ScaleWindowTest, DeferredIsDeterministic) {
  SimEvalOptions o = OfficeLowResolution(10.0);
  o.vo.mapping.scale_window_deferred = true;
  o.vo.mapping.scale_window_period = 5;
  o.vo.mapping.scale_window_merge_keyframes = 3;
  absl::StatusOr<SlamEvalResult> a = EvaluateOnSimulator(o);
  absl::StatusOr<SlamEvalResult> b = EvaluateOnSimulator(o);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_GE(WindowFrames(*a), 3);
  ASSERT_EQ(a->estimate.size(), b->estimate.size());
  for (size_t i = 0; i < a->estimate.size(); ++i)
    ASSERT_TRUE(a->estimate.poses[i].matrix() == b->estimate.poses[i].matrix()) << "frame " << i;
  ASSERT_EQ(a->keyframe_estimate.size(), b->keyframe_estimate.size());
  for (size_t i = 0; i < a->keyframe_estimate.size(); ++i)
    ASSERT_TRUE(a->keyframe_estimate.poses[i].matrix() == b->keyframe_estimate.poses[i].matrix())
        << "keyframe " << i;
  EXPECT_EQ(a->map_points, b->map_points);
}

}  // namespace
}  // namespace signmap::vslam
