// Loop closing against the simulator's truth: on the `loop` world (driven
// past its start so the first corridor is seen again) a loop is closed
// between keyframes whose true positions are close, and the correction
// lowers the keyframe ATE, to below odometry alone;
// on a straight hotel5 drive no loop is closed. Low resolution (320×240) keeps the
// binary short.
#include "libs/vslam/loop_closing.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>

#include "libs/trajectory_eval/metrics.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/sim_drive.h"
#include "libs/vslam/tracker.h"

namespace signmap::vslam {
namespace {

Eigen::Isometry3d BaseIso(const Pose2D& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << p.x_m, p.y_m, 0.0;
  return T;
}

// The simulator vocabulary, else the DBoW3 one in the shared data; null when
// neither exists.
std::shared_ptr<const bow::Vocabulary> TestVocabulary(std::string* which) {
  std::vector<std::string> paths;
  if (absl::StatusOr<std::string> p = SimVocabularyPath(SIGNMAP_SOURCE_DIR); p.ok())
    paths.push_back(*p);
  paths.push_back(std::string(SIGNMAP_SHARED_DATA_DIR) + "/dbow3_vocab_slambook/vocabulary.yml.gz");
  for (const std::string& path : paths) {
    if (!std::ifstream(path).good()) continue;
    absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> v = LoadVocabularyFile(path);
    if (v.ok()) {
      *which = path;
      return *v;
    }
  }
  return nullptr;
}

struct KeyframeAte {
  double ate_m = -1, odometry_ate_m = -1;
  int keyframes = 0;
};

// ATE (SE(3)-aligned) of the keyframes `poses` (id → T_cw) against the truth
// of their frames, and of the odometry camera poses of the same frames.
KeyframeAte ComputeKeyframeAte(const std::map<int64_t, std::pair<int64_t, Eigen::Isometry3d>>& poses,
                               const std::vector<Eigen::Isometry3d>& truth,
                               const std::vector<Eigen::Isometry3d>& odometry) {
  trajectory_eval::Trajectory est, ref, odo;
  for (const auto& [id, fp] : poses) {
    const auto& [frame, T_cw] = fp;
    if (frame < 0 || frame >= static_cast<int64_t>(truth.size())) continue;
    const double t = 0.1 * static_cast<double>(frame) + 1e-6 * static_cast<double>(id);
    est.stamps_s.push_back(t);
    est.poses.push_back(T_cw.inverse());
    ref.stamps_s.push_back(t);
    ref.poses.push_back(truth[frame]);
    odo.stamps_s.push_back(t);
    odo.poses.push_back(odometry[frame]);
  }
  KeyframeAte r;
  r.keyframes = static_cast<int>(est.size());
  trajectory_eval::ApeOptions ape;
  ape.alignment.mode = trajectory_eval::AlignmentMode::kSe3;
  if (auto a = trajectory_eval::ComputeApe(ref, est, ape); a.ok()) r.ate_m = a->stats.rmse;
  if (auto b = trajectory_eval::ComputeApe(ref, odo, ape); b.ok()) r.odometry_ate_m = b->stats.rmse;
  return r;
}

struct RunResult {
  int frames = 0, lost = 0, resets = 0;
  std::vector<LoopClosureEvent> loops;  // closed ones
  int checked = 0;
  KeyframeAte before, after;            // around the first closed loop
  Eigen::Vector3d loop_truth_a, loop_truth_b;  // true positions of its two keyframes
  KeyframeAte final_ate;
};

RunResult Drive(const std::string& world, int laps, double max_distance_m, double speed_m_s,
                bool loop_closing, std::shared_ptr<const bow::Vocabulary> vocabulary) {
  RunResult out;
  SimDriveOptions d;
  d.world = world;
  d.laps = laps;
  d.intrinsics.width_px = 320;
  d.intrinsics.height_px = 240;
  d.intrinsics.fx = d.intrinsics.fy = 262.5;
  d.intrinsics.cx = 159.5;
  d.intrinsics.cy = 119.5;
  d.cruise_speed_m_s = speed_m_s;
  absl::StatusOr<std::unique_ptr<SimDrive>> drive = SimDrive::Create(d);
  EXPECT_TRUE(drive.ok()) << drive.status();
  if (!drive.ok()) return out;
  VisualOdometryOptions o;
  o.intrinsics = d.intrinsics;
  o.T_base_camera = (*drive)->T_base_camera();
  o.orb.num_features = 600;
  o.vocabulary = vocabulary;
  o.mapping.loop_closing.enabled = loop_closing;
  absl::StatusOr<std::unique_ptr<VisualOdometry>> vo = VisualOdometry::Create(o);
  EXPECT_TRUE(vo.ok()) << vo.status();
  if (!vo.ok()) return out;
  std::vector<Eigen::Isometry3d> truth, odometry;
  std::map<int64_t, std::pair<int64_t, Eigen::Isometry3d>> snapshot;  // before the last keyframe
  bool initialized = false;
  SimFrame f;
  while ((*drive)->Next(&f)) {
    if (max_distance_m > 0 && f.distance_m > max_distance_m) break;
    truth.push_back(f.T_map_camera);
    odometry.push_back(BaseIso(f.odometry.pose_odom_base) * o.T_base_camera);
    absl::StatusOr<TrackResult> t = (*vo)->Track(f.stamp_s, f.grey, f.odometry.pose_odom_base);
    EXPECT_TRUE(t.ok()) << t.status();
    if (!t.ok()) return out;
    ++out.frames;
    if (t->state == TrackingState::kOk) initialized = true;
    if (initialized && t->state == TrackingState::kLost) ++out.lost;
    if (t->mapping.loop.checked) ++out.checked;
    const Map& map = (*vo)->map();
    if (t->mapping.loop.closed) {
      const LoopClosureEvent& ev = t->mapping.loop;
      std::printf("loop closed at frame %d: keyframe %ld (frame %ld) ↔ %ld (frame %ld), %d inliers, "
                  "correction %.3f m / %.2f deg, fused %d, graph %d nodes / %d edges (%d loop), "
                  "chi2 %.3g → %.3g, %.1f ms\n",
                  out.frames - 1, ev.keyframe_id, map.keyframe(ev.keyframe_id)->frame_index,
                  ev.loop_keyframe_id, map.keyframe(ev.loop_keyframe_id)->frame_index, ev.inliers,
                  ev.correction_m, ev.correction_deg, ev.correction_stats.fused_points,
                  ev.correction_stats.graph_nodes, ev.correction_stats.graph_edges,
                  ev.correction_stats.loop_edges, ev.correction_stats.initial_chi2,
                  ev.correction_stats.final_chi2, ev.time_ms);
      if (out.loops.empty()) {
        out.before = ComputeKeyframeAte(snapshot, truth, odometry);
        std::map<int64_t, std::pair<int64_t, Eigen::Isometry3d>> now;
        for (const auto& [id, kf] : map.keyframes())
          if (snapshot.count(id)) now[id] = {kf.frame_index, kf.T_cw};
        out.after = ComputeKeyframeAte(now, truth, odometry);
        out.loop_truth_a = truth[map.keyframe(ev.keyframe_id)->frame_index].translation();
        out.loop_truth_b = truth[map.keyframe(ev.loop_keyframe_id)->frame_index].translation();
      }
      out.loops.push_back(ev);
    }
    if (t->keyframe_inserted) {
      snapshot.clear();
      for (const auto& [id, kf] : map.keyframes()) snapshot[id] = {kf.frame_index, kf.T_cw};
    }
  }
  out.resets = (*vo)->num_resets();
  std::map<int64_t, std::pair<int64_t, Eigen::Isometry3d>> final_poses;
  for (const auto& [id, kf] : (*vo)->map().keyframes()) final_poses[id] = {kf.frame_index, kf.T_cw};
  out.final_ate = ComputeKeyframeAte(final_poses, truth, odometry);
  std::printf("%s (%d laps, %.0f m, loop closing %s): %d frames, %d lost, %d resets, %d checked, "
              "%zu loops; final keyframe ATE %.3f m (odometry %.3f m, %d keyframes)\n",
              world.c_str(), laps, max_distance_m, loop_closing ? "on" : "off", out.frames,
              out.lost, out.resets, out.checked, out.loops.size(), out.final_ate.ate_m,
              out.final_ate.odometry_ate_m, out.final_ate.keyframes);
  return out;
}

TEST(LoopClosingTest, OptionsValidate) {
  LoopClosingOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.ratio = 0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(o.Validate().message()).find("loop_closing.ratio"), std::string::npos);
  o = {};
  o.min_inliers = 0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  Map map;
  PinholeCamera camera = *PinholeCamera::Create(CameraIntrinsics{});
  EXPECT_EQ(VerifyLoopCandidate(camera, map, 3, 4, {}).status().code(), absl::StatusCode::kNotFound);
  LoopCloser closer;
  closer.options.enabled = true;
  const LoopClosureEvent ev = closer.ProcessKeyFrame(camera, 0, nullptr, nullptr, &map);
  EXPECT_FALSE(ev.closed);
  EXPECT_FALSE(ev.reason.empty());
}

TEST(LoopClosingTest, LoopWorldClosesAtTheStart) {
  std::string which;
  std::shared_ptr<const bow::Vocabulary> vocabulary = TestVocabulary(&which);
  if (vocabulary == nullptr) GTEST_SKIP() << "no vocabulary (libs/vslam/data or shared data)";
  std::printf("vocabulary: %s\n", which.c_str());
  // One lap is 72 m; the start corridor is seen again from ~72.5 m on. At
  // 1 m/s (10 Hz) the drive is 770 frames.
  const RunResult r = Drive("loop", 2, 76.0, 1.0, true, vocabulary);
  ASSERT_FALSE(r.loops.empty()) << "no loop closed";
  std::printf("first loop: keyframe ATE before %.3f m, after %.3f m, odometry %.3f m (%d keyframes); "
              "true distance of the two keyframes %.2f m\n",
              r.before.ate_m, r.after.ate_m, r.before.odometry_ate_m, r.before.keyframes,
              (r.loop_truth_a - r.loop_truth_b).norm());
  // Measured (seed 1), before the odometry edges were on by default:
  // keyframe ATE 0.470 m before, 0.412 m after, odometry 0.407 m. With the
  // edges, the per-frame odometry prior and weak-tracking keyframes
  // (signmap-eval-vslam with this test's camera, 2026-12-13, before the
  // extractor's fallback_ratio change): 0 lost, one loop, keyframe ATE
  // 0.092 m before, 0.061 m after, odometry 0.401 m. With local mapping's
  // scale window (2026-12-13, prior off): 0 lost, 0.089 m before, 0.050 m
  // after, odometry 0.399 m.
  EXPECT_LT((r.loop_truth_a - r.loop_truth_b).norm(), 1.0);
  EXPECT_EQ(r.loops.size(), 1u);
  EXPECT_LT(r.after.ate_m, 0.9 * r.before.ate_m);
  // Below odometry alone.
  EXPECT_LT(r.after.ate_m, r.before.odometry_ate_m);
  EXPECT_EQ(r.resets, 0);
  EXPECT_EQ(r.lost, 0);
}

TEST(LoopClosingTest, NoFalseLoopOnStraightHotel5) {
  std::string which;
  std::shared_ptr<const bow::Vocabulary> vocabulary = TestVocabulary(&which);
  if (vocabulary == nullptr) GTEST_SKIP() << "no vocabulary (libs/vslam/data or shared data)";
  // hotel5's first 16 m: the straight corridor from the start, no revisit.
  const RunResult r = Drive("hotel5", 1, 16.0, 0.5, true, vocabulary);
  EXPECT_GT(r.checked, 5) << "loop detection never ran";
  EXPECT_TRUE(r.loops.empty()) << r.loops.size() << " false loops";
}

}  // namespace
}  // namespace signmap::vslam
