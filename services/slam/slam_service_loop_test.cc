// Visual loop closing through slam-service, in-process over real channels
// with a real map-service (SQLite in a temp dir), scored against the
// simulator's truth on the `loop` world (one lap is 72 m; libs/vslam
// loop_closing_test drives the same lap with the library alone):
//
//  1. A MAPPING session with a camera (320 × 240, 600 ORB features, as the
//     library test) and laser drives the lap and on until 10 frames after
//     the loop closure, with odometry + camera frames at 10 Hz and scans at
//     2 Hz. The stream
//     reports a loop closure between keyframes whose true positions are
//     close; the event's correction moved the keyframe towards the truth;
//     GetSession counts it; the visual keyframes DeleteSession stores are
//     closer to the truth than the same keyframes as the stream reported
//     them (before the correction). GetTrajectory (CAMERA) after the loop
//     holds the corrected poses: the same frames and stamps as before it,
//     closer to the truth than its answer just before the loop frame and
//     than the poses as streamed, its keyframe poses the stored ones.
//  2. A LOCALIZATION session with the same camera on the stored map drives
//     the start of the lap again (another seed, its own odometry frame): it
//     relocalizes, never reports a loop closure or a keyframe, and the
//     stored visual map is byte-identical afterwards.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/sim_drive.h"
#include "services/slam/slam_service_camera_test_util.h"

namespace signmap::slam_service::testing {
namespace {

// Drive length: the start corridor is seen again from ~72.5 m on; the
// library closes the loop at ~72.4 m. The drive stops this many frames
// after the first loop closure.
constexpr double kMaxDistanceM = 77.0;
constexpr int kFramesAfterLoop = 10;
// Cruise speed, as the library test (1.5 m/s closed no loop: 780 frames,
// the simulator slowing in the turns, 2 LOST).
constexpr double kSpeedMS = 1.0;
// Scans every this many camera frames (the grid is only needed for the
// LOCALIZATION session to load; its scan matching is a part of the run time).
constexpr int kScanEveryFrames = 5;
// LOCALIZATION: the first metres of the lap, seen by both laps.
constexpr double kLocalizeToM = 6.0;
// GetTrajectory is read after every frame from here on until the loop
// closes (the last answer before the loop frame is the "before").
constexpr double kTrajectoryBeforeLoopFromM = 65.0;

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class SlamServiceLoopTest : public SlamServiceTest {
 protected:
  SlamServiceLoopTest() {
    UseSimVocabulary();
  }
  // libs/vslam loop_closing_test's tracker settings at 320 × 240.
  void TuneSlamOptions(SlamServiceOptions* o) override {
    o->session.visual.orb.num_features = 600;
    o->persist_every_scans = 0;
  }

  static vslam::SimDriveOptions LoopDrive(uint64_t seed) {
    vslam::SimDriveOptions d;
    d.world = "loop";
    d.laps = 2;
    d.seed = seed;
    d.intrinsics.width_px = 320;
    d.intrinsics.height_px = 240;
    d.intrinsics.fx = d.intrinsics.fy = 262.5;
    d.intrinsics.cx = 159.5;
    d.intrinsics.cy = 119.5;
    d.cruise_speed_m_s = kSpeedMS;
    return d;
  }

  grpc::Status CreateCameraSession(const std::string& id, v1::SessionMode mode,
                                   const v1::CameraDescription& camera, const Pose2D* initial,
                                   v1::CreateSessionResponse* response) {
    v1::CreateSessionRequest request;
    request.set_session_id(id);
    request.mutable_session()->set_robot_id("robot-" + id);
    request.mutable_session()->set_mode(mode);
    *request.mutable_session()->mutable_laser() = Laser();
    request.mutable_session()->set_map("maps/loop");
    *request.mutable_session()->mutable_camera() = camera;
    if (initial) PoseToProto(*initial, request.mutable_session()->mutable_initial_pose());
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    return stub_->CreateSession(&context, request, response);
  }

  grpc::Status Delete(const std::string& name, v1::DeleteSessionResponse* response) {
    return DeleteSession(name, response);
  }

  std::vector<v1::Keyframe> ListAllKeyframes() { return ListKeyframesOf("maps/loop", 100); }

  static int64_t Stamp(const google::protobuf::Timestamp& t) {
    return StampFromProto(t, true, "stamp").value();
  }
  static Eigen::Isometry3d Pose(const v1::Pose3& p) { return Pose3FromProto(p, "pose").value(); }
};

TEST_F(SlamServiceLoopTest, MappingTheLoopClosesItAndStoresTheCorrectedMap) {
  if (vocabulary_ == nullptr) GTEST_SKIP() << "no simulator vocabulary (SIGNMAP_SOURCE_DIR)";
  const auto t_start = std::chrono::steady_clock::now();
  std::unique_ptr<vslam::SimDrive> drive = vslam::SimDrive::Create(LoopDrive(1)).value();
  const sim::LaserSimulator laser =
      sim::LaserSimulator::Create(drive->world(), laser_options_).value();
  const v1::CameraDescription camera =
      CameraDescription(drive->intrinsics(), drive->T_base_camera());
  {
    v1::CreateSessionResponse created;
    const grpc::Status s =
        CreateCameraSession("loop-map", v1::SESSION_MODE_MAPPING, camera, nullptr, &created);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(created.session().loop_closure_count(), 0);
  }

  // 1. The mapping drive.
  std::map<int64_t, Eigen::Isometry3d> truth;     // stamp → true T_map_camera
  std::map<int64_t, Eigen::Isometry3d> odometry;  // stamp → T_odom_base · T_base_camera
  std::vector<v1::CameraResult> loops;
  std::set<int64_t> keyframe_ids;
  int frames = 0, ok = 0, lost_after_init = 0, after_loop = -1;
  std::vector<double> frame_time_s;  // camera frame written → its CameraResult read [s]
  // The poses as streamed (CameraResult.camera_pose): every frame's stamp in
  // order, the OK frames' poses, and those of the frames that made a keyframe.
  std::vector<int64_t> streamed_stamps;
  std::map<int64_t, Eigen::Isometry3d> streamed_ok, streamed_keyframes;
  v1::GetTrajectoryResponse before_loop;  // GetTrajectory just before the loop frame
  double before_loop_distance_m = -1;
  int before_loop_calls = 0;
  double before_loop_s = 0;  // wall time of those GetTrajectory calls
  bool initialized = false;
  {
    grpc::ClientContext context;
    context.set_deadline(Deadline(300));
    std::unique_ptr<Stream> stream = stub_->Track(&context);
    // Each frame's answers are read before the next frame is rendered
    // (pipelining by one frame measured no faster on the shared 2 cores and
    // used more CPU).
    struct Sent {
      bool scan = false;
      double distance_m = 0;
      std::chrono::steady_clock::time_point written;
    };
    const auto read_frame = [&](const Sent& w) -> bool {
      v1::TrackResponse response;
      if (w.scan) {
        if (!stream->Read(&response)) return false;
        EXPECT_TRUE(response.has_scan_result()) << response.error().message();
      }
      if (!stream->Read(&response)) return false;
      EXPECT_TRUE(response.has_camera_result()) << response.error().message();
      if (!response.has_camera_result()) return false;
      const v1::CameraResult& r = response.camera_result();
      const double frame_s = SecondsSince(w.written);
      frame_time_s.push_back(frame_s);
      ++frames;
      const bool is_ok = r.tracking_status().state() == v1::TRACKING_STATE_OK;
      initialized |= is_ok;
      ok += is_ok;
      lost_after_init += initialized && r.tracking_status().state() == v1::TRACKING_STATE_LOST;
      for (const v1::VisualKeyframeEvent& e : r.keyframe_events())
        keyframe_ids.insert(e.keyframe_id());
      const int64_t stamp = Stamp(r.stamp());
      streamed_stamps.push_back(stamp);
      if (is_ok) streamed_ok[stamp] = Pose(r.camera_pose());
      if (r.keyframe_events_size() > 0) streamed_keyframes[stamp] = Pose(r.camera_pose());
      if (after_loop >= 0) ++after_loop;
      if (r.has_loop_closure()) {
        const v1::LoopClosureEvent& l = r.loop_closure();
        std::printf(
            "loop closed at %.1f m (frame %d): keyframe %ld ↔ %ld, correction %.3f m / %.2f deg, "
            "%d inliers, BoW %.3f, %d fused points, %d keyframes in the pose graph\n",
            w.distance_m, frames - 1, static_cast<long>(l.keyframe_id()),
            static_cast<long>(l.loop_keyframe_id()), l.correction_m(), l.correction_deg(),
            l.inlier_count(), l.bow_score(), l.fused_point_count(), l.corrected_keyframe_count());
        std::string json;
        (void)google::protobuf::util::MessageToJsonString(l, &json);
        std::printf("  as JSON: {\"loopClosure\": %s}\n  that frame: written → answered %.3f s\n",
                    json.c_str(), frame_s);
        loops.push_back(r);
        if (after_loop < 0) after_loop = 0;
      }
      return true;
    };
    vslam::SimFrame f;
    bool first = true;
    while (drive->Next(&f) && f.distance_m < kMaxDistanceM && after_loop < kFramesAfterLoop) {
      const int64_t t = kT0 + static_cast<int64_t>(std::llround(f.stamp_s * 1e9));
      truth[t] = f.T_map_camera;
      Eigen::Isometry3d T_odom_base = Eigen::Isometry3d::Identity();
      const Pose2D& o = f.odometry.pose_odom_base;
      T_odom_base.linear() = Eigen::AngleAxisd(o.yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
      T_odom_base.translation() << o.x_m, o.y_m, 0.0;
      odometry[t] = T_odom_base * drive->T_base_camera();
      v1::TrackRequest odom = OdomRequest(t, o);
      if (first) odom.set_session("sessions/loop-map");
      first = false;
      ASSERT_TRUE(stream->Write(odom));
      const bool scan = f.index % kScanEveryFrames == 0;
      if (scan) {
        ASSERT_TRUE(stream->Write(ScanRequest(t, laser.Scan(f.T_map_base, f.stamp_s, f.index))));
      }
      const Sent sent{scan, f.distance_m, std::chrono::steady_clock::now()};
      ASSERT_TRUE(stream->Write(CameraMono8Request(t, f.grey)));
      ASSERT_TRUE(read_frame(sent));
      if (loops.empty() && f.distance_m >= kTrajectoryBeforeLoopFromM) {
        const auto t_call = std::chrono::steady_clock::now();
        before_loop = CameraTrajectory("sessions/loop-map");
        before_loop_s += SecondsSince(t_call);
        ++before_loop_calls;
        before_loop_distance_m = f.distance_m;
      }
    }
    stream->WritesDone();
    v1::TrackResponse end;
    EXPECT_TRUE(stream->Read(&end));
    EXPECT_TRUE(end.has_stream_end());
    ASSERT_TRUE(stream->Finish().ok());
  }
  std::vector<double> sorted = frame_time_s;
  std::sort(sorted.begin(), sorted.end());
  std::printf(
      "mapping drive: %d frames, %d OK, %d LOST after the initialization, %zu loops, "
      "%zu keyframe events, %.1f s; frame round trip median %.3f s, max %.3f s\n",
      frames, ok, lost_after_init, loops.size(), keyframe_ids.size(), SecondsSince(t_start),
      sorted.empty() ? 0.0 : sorted[sorted.size() / 2], sorted.empty() ? 0.0 : sorted.back());
  ASSERT_FALSE(loops.empty()) << "no loop closure reported over the loop world's lap";

  // The events: a real loop (true positions close), ids and stamps that fit,
  // a correction towards the truth.
  for (const v1::CameraResult& r : loops) {
    const v1::LoopClosureEvent& l = r.loop_closure();
    EXPECT_EQ(r.tracking_status().state(), v1::TRACKING_STATE_OK);
    ASSERT_EQ(r.keyframe_events_size(), 1);
    EXPECT_EQ(l.keyframe_id(), r.keyframe_events(0).keyframe_id());
    EXPECT_TRUE(keyframe_ids.count(l.loop_keyframe_id())) << l.loop_keyframe_id();
    EXPECT_LT(l.loop_keyframe_id(), l.keyframe_id());
    const int64_t stamp = Stamp(l.stamp()), loop_stamp = Stamp(l.loop_keyframe_stamp());
    EXPECT_EQ(stamp, Stamp(r.stamp()));
    ASSERT_TRUE(truth.count(loop_stamp)) << "loop keyframe stamp is not a frame's";
    EXPECT_GT(stamp - loop_stamp, int64_t{30} * 1'000'000'000) << "not a revisit";
    const double true_distance =
        (truth[stamp].translation() - truth[loop_stamp].translation()).norm();
    EXPECT_LT(true_distance, 1.0);
    EXPECT_GT(l.correction_m(), 0.02);
    EXPECT_LT(l.correction_m(), 3.0);
    EXPECT_LT(l.correction_deg(), 20.0);
    EXPECT_GE(l.inlier_count(), 40);
    EXPECT_GT(l.bow_score(), 0.0);
    EXPECT_LE(l.bow_score(), 1.0);
    EXPECT_GE(l.corrected_keyframe_count(), 12);
    // correction⁻¹ · camera_pose is the keyframe's drifted pose: the
    // corrected one is nearer the truth.
    const Eigen::Isometry3d corrected = Pose(r.camera_pose());
    const Eigen::Isometry3d drifted = Pose(l.correction()).inverse() * corrected;
    const double e_after = (corrected.translation() - truth[stamp].translation()).norm();
    const double e_before = (drifted.translation() - truth[stamp].translation()).norm();
    std::printf(
        "  keyframe %ld: true distance to the loop keyframe %.2f m; position error "
        "%.3f m before the correction, %.3f m after\n",
        static_cast<long>(l.keyframe_id()), true_distance, e_before, e_after);
    EXPECT_NEAR((drifted.translation() - corrected.translation()).norm(), l.correction_m(), 1e-6);
    EXPECT_LT(e_after, e_before);
  }
  EXPECT_EQ(GetSession("sessions/loop-map").loop_closure_count(),
            static_cast<int64_t>(loops.size()));

  // GetTrajectory after the loop: the same frames, corrected.
  const v1::GetTrajectoryResponse trajectory_after_loop = CameraTrajectory("sessions/loop-map");
  ASSERT_GT(before_loop.poses_size(), 0)
      << "the loop closed before " << kTrajectoryBeforeLoopFromM << " m: no trajectory before it";
  ASSERT_EQ(trajectory_after_loop.poses_size(), frames);
  ASSERT_EQ(static_cast<int>(streamed_stamps.size()), frames);
  ASSERT_LT(before_loop.poses_size(), trajectory_after_loop.poses_size());
  for (int i = 0; i < trajectory_after_loop.poses_size(); ++i) {
    ASSERT_EQ(Stamp(trajectory_after_loop.poses(i).stamp()), streamed_stamps[i]) << "pose " << i;
    if (i < before_loop.poses_size()) {
      ASSERT_EQ(Stamp(before_loop.poses(i).stamp()), streamed_stamps[i]) << "pose " << i;
      EXPECT_EQ(before_loop.poses(i).matched(), trajectory_after_loop.poses(i).matched())
          << "pose " << i;
    }
  }
  // Position RMSE against the truth over the frames tracked OK (as
  // streamed), for the frames GetTrajectory held before the loop frame and
  // for all of them; and over the last quarter of the drive.
  const int64_t last_quarter =
      truth.begin()->first + (truth.rbegin()->first - truth.begin()->first) * 3 / 4;
  struct Rms {
    double s2 = 0;
    int n = 0;
    void Add(const Eigen::Isometry3d& T, const Eigen::Isometry3d& truth) {
      s2 += (T.translation() - truth.translation()).squaredNorm(), ++n;
    }
    double operator()() const { return std::sqrt(s2 / std::max(n, 1)); }
  };
  Rms streamed_all, after_all, streamed_prefix, before_prefix, after_prefix, streamed_late,
      after_late;
  std::map<int64_t, Eigen::Isometry3d> trajectory_after;  // stamp → T_map_camera
  for (int i = 0; i < trajectory_after_loop.poses_size(); ++i) {
    const int64_t t = streamed_stamps[i];
    const Eigen::Isometry3d after = Pose(trajectory_after_loop.poses(i).camera_pose());
    trajectory_after[t] = after;
    if (!streamed_ok.count(t)) continue;
    streamed_all.Add(streamed_ok[t], truth[t]);
    after_all.Add(after, truth[t]);
    if (t >= last_quarter) {
      streamed_late.Add(streamed_ok[t], truth[t]);
      after_late.Add(after, truth[t]);
    }
    if (i < before_loop.poses_size()) {
      streamed_prefix.Add(streamed_ok[t], truth[t]);
      before_prefix.Add(Pose(before_loop.poses(i).camera_pose()), truth[t]);
      after_prefix.Add(after, truth[t]);
    }
  }
  std::printf(
      "camera trajectory vs truth, position RMSE over %d OK frames: GetTrajectory after the "
      "loop %.3f m, as streamed %.3f m; the %d OK frames GetTrajectory held at %.1f m (the "
      "frame before the loop): then %.3f m, after the loop %.3f m, as streamed %.3f m; last "
      "quarter (%d frames): after the loop %.3f m, as streamed %.3f m; %d GetTrajectory calls "
      "before the loop took %.2f s\n",
      after_all.n, after_all(), streamed_all(), after_prefix.n, before_loop_distance_m,
      before_prefix(), after_prefix(), streamed_prefix(), after_late.n, after_late(),
      streamed_late(), before_loop_calls, before_loop_s);
  ASSERT_GT(after_prefix.n, 600);
  EXPECT_LT(after_prefix(), before_prefix());
  EXPECT_LT(after_all(), streamed_all());
  EXPECT_LT(after_late(), 0.8 * streamed_late());

  v1::DeleteSessionResponse deleted;
  {
    const grpc::Status s = Delete("sessions/loop-map", &deleted);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  EXPECT_EQ(deleted.session().loop_closure_count(), static_cast<int64_t>(loops.size()));
  EXPECT_EQ(deleted.session().stored_visual_keyframe_count(),
            deleted.session().visual_keyframe_count());

  // Stored visual keyframes against the truth: as stored (corrected), as
  // reported during the run, and wheel odometry at the same stamps, over
  // all keyframes and over those of the last quarter of the drive (the most
  // drifted, next to the loop). No alignment: `map` is the simulator's
  // frame (the first keyframe is fixed).
  const std::vector<v1::Keyframe> keyframes_before = ListAllKeyframes();
  struct Errors {
    double s2_stored = 0, s2_reported = 0, s2_odometry = 0, max_stored = 0, max_reported = 0;
    int n = 0;
    void Add(double es, double er, double eo) {
      s2_stored += es * es, s2_reported += er * er, s2_odometry += eo * eo;
      max_stored = std::max(max_stored, es), max_reported = std::max(max_reported, er);
      ++n;
    }
    double stored() const { return std::sqrt(s2_stored / std::max(n, 1)); }
    double reported() const { return std::sqrt(s2_reported / std::max(n, 1)); }
    double odometry() const { return std::sqrt(s2_odometry / std::max(n, 1)); }
    void Print(const char* what) const {
      std::printf(
          "%s: %d stored visual keyframes vs truth, position RMSE: stored %.3f m (max "
          "%.3f), as reported during the run %.3f m (max %.3f), wheel odometry %.3f m\n",
          what, n, stored(), max_stored, reported(), max_reported, odometry());
    }
  };
  Errors all, late;
  int stored_not_in_trajectory = 0;
  double trajectory_vs_stored_max_m = 0;  // GetTrajectory's keyframe poses vs the stored ones
  for (const v1::Keyframe& k : keyframes_before) {
    if (k.features_size() == 0) continue;  // a laser keyframe
    const int64_t t = Stamp(k.stamp());
    if (trajectory_after.count(t)) {
      trajectory_vs_stored_max_m =
          std::max(trajectory_vs_stored_max_m,
                   (trajectory_after[t].translation() - Pose(k.pose()).translation()).norm());
    } else {
      ++stored_not_in_trajectory;
    }
    if (!truth.count(t) || !streamed_keyframes.count(t)) continue;
    const Eigen::Vector3d p = truth[t].translation();
    const double es = (Pose(k.pose()).translation() - p).norm();
    const double er = (streamed_keyframes[t].translation() - p).norm();
    const double eo = (odometry[t].translation() - p).norm();
    all.Add(es, er, eo);
    if (t >= last_quarter) late.Add(es, er, eo);
  }
  all.Print("whole drive");
  late.Print("last quarter");
  std::printf(
      "GetTrajectory after the loop at the stored keyframes' stamps: at most %.2g m from the "
      "stored poses; %d stored keyframes without a trajectory pose\n",
      trajectory_vs_stored_max_m, stored_not_in_trajectory);
  EXPECT_EQ(stored_not_in_trajectory, 0);
  EXPECT_LT(trajectory_vs_stored_max_m, 1e-6);
  ASSERT_GT(all.n, 50);
  ASSERT_GT(late.n, 10);
  EXPECT_LT(all.stored(), all.reported());
  EXPECT_LT(all.max_stored, all.max_reported);
  EXPECT_LT(all.stored(), all.odometry());
  EXPECT_LT(late.stored(), 0.8 * late.reported());

  // 2. LOCALIZATION on the stored map: never a loop, nothing stored.
  const std::vector<v1::MapPoint> points_before = ListAllMapPoints("maps/loop");
  const Pose2D start = drive->world().start;
  v1::CreateSessionResponse created;
  {
    const grpc::Status s =
        CreateCameraSession("loop-loc", v1::SESSION_MODE_LOCALIZATION, camera, &start, &created);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  const int64_t visual = created.session().visual_keyframe_count();
  EXPECT_GT(visual, 0);
  std::unique_ptr<vslam::SimDrive> second = vslam::SimDrive::Create(LoopDrive(2)).value();
  const Pose2D odom_frame{2.0, -1.0, 0.5};  // this robot's odom frame, unknown to it
  int loc_frames = 0, loc_ok = 0, loc_loops = 0, loc_keyframes = 0, far_ok = 0;
  {
    grpc::ClientContext context;
    context.set_deadline(Deadline(120));
    std::unique_ptr<Stream> stream = stub_->Track(&context);
    vslam::SimFrame f;
    bool first = true;
    while (second->Next(&f) && f.distance_m < kLocalizeToM) {
      const int64_t t = kT0 + static_cast<int64_t>(std::llround(f.stamp_s * 1e9));
      v1::TrackRequest odom = OdomRequest(t, odom_frame * f.odometry.pose_odom_base);
      if (first) odom.set_session("sessions/loop-loc");
      first = false;
      ASSERT_TRUE(stream->Write(odom));
      ASSERT_TRUE(stream->Write(CameraMono8Request(t, f.grey)));
      v1::TrackResponse response;
      ASSERT_TRUE(stream->Read(&response));
      ASSERT_TRUE(response.has_camera_result()) << response.error().message();
      const v1::CameraResult& r = response.camera_result();
      ++loc_frames;
      loc_loops += r.has_loop_closure();
      loc_keyframes += r.keyframe_events_size();
      EXPECT_EQ(r.keyframe_count(), visual);
      if (r.tracking_status().state() == v1::TRACKING_STATE_OK) {
        ++loc_ok;
        far_ok += (Pose(r.camera_pose()).translation() - f.T_map_camera.translation()).norm() > 0.5;
      }
    }
    stream->WritesDone();
    v1::TrackResponse end;
    EXPECT_TRUE(stream->Read(&end));
    ASSERT_TRUE(stream->Finish().ok());
  }
  std::printf(
      "localization on the stored loop map: %d frames, %d OK (%d > 0.5 m off), %d loop "
      "closures, %d keyframe events; total %.1f s\n",
      loc_frames, loc_ok, far_ok, loc_loops, loc_keyframes, SecondsSince(t_start));
  EXPECT_GE(loc_ok, loc_frames / 2) << "the localization hardly tracked: a weak check";
  EXPECT_EQ(far_ok, 0);
  EXPECT_EQ(loc_loops, 0);
  EXPECT_EQ(loc_keyframes, 0);
  EXPECT_EQ(GetSession("sessions/loop-loc").loop_closure_count(), 0);
  ASSERT_TRUE(Delete("sessions/loop-loc", &deleted).ok());
  EXPECT_EQ(deleted.session().loop_closure_count(), 0);
  const std::vector<v1::Keyframe> keyframes_after = ListAllKeyframes();
  const std::vector<v1::MapPoint> points_after = ListAllMapPoints("maps/loop");
  ASSERT_EQ(keyframes_after.size(), keyframes_before.size());
  ASSERT_EQ(points_after.size(), points_before.size());
  EXPECT_TRUE(Fingerprint(keyframes_after, points_after) ==
              Fingerprint(keyframes_before, points_before))
      << "the stored visual map changed";
}

}  // namespace
}  // namespace signmap::slam_service::testing
