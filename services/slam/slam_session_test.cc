// SlamSession without gRPC: the odometry prior at a scan's stamp
// (interpolation, extrapolation with the twist, limits), input checks that
// leave the state unchanged, keyframe spacing on a hotel5 drive, and the
// refusals of camera localization without a usable stored visual map, and
// when a camera stream closes loops.
#include "services/slam/slam_session.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "libs/laser/laser_test_util.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/laser.h"
#include "libs/vslam/keyframe_bow.h"

namespace signmap::slam_service {
namespace {

using ::testing::HasSubstr;

constexpr int64_t kSecond = 1'000'000'000;
constexpr int64_t kT0 = 1'700'000'000 * kSecond;

class SlamSessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world_ = sim::BuiltinWorld("hotel5").value();
    laser_ = std::make_unique<sim::LaserSimulator>(
        sim::LaserSimulator::Create(world_, sim::LaserOptions{}).value());
    const LaserScan s = laser_->Scan(world_.start, 0, 0);
    config_.session_id = "s";
    config_.robot_id = "r";
    config_.map_id = "m";
    config_.laser = {s.angle_min_rad, s.angle_max_rad, s.angle_increment_rad,
                     s.range_min_m,   s.range_max_m,   {}};
    session_ = SlamSession::CreateMapping(config_, {}, 1).value();
  }
  ScanInput ScanAt(const Pose2D& truth, int64_t stamp_ns) {
    ScanInput in;
    in.stamp_ns = stamp_ns;
    in.ranges_m = laser_->Scan(truth, 0, 0).ranges_m;
    return in;
  }
  OdometryInput Odom(int64_t stamp_ns, Pose2D pose) {
    OdometryInput o;
    o.stamp_ns = stamp_ns;
    o.T_odom_base = pose;
    return o;
  }

  sim::World world_;
  std::unique_ptr<sim::LaserSimulator> laser_;
  SessionConfig config_;
  std::unique_ptr<SlamSession> session_;
};

TEST_F(SlamSessionTest, FirstScanPoseIsOdometryInterpolatedToItsStamp) {
  const Pose2D a = world_.start;
  Pose2D b = a;
  b.x_m += 0.2;
  b.yaw_rad += 0.1;
  ASSERT_TRUE(session_->AddOdometry(Odom(kT0, a)).ok());
  ASSERT_TRUE(session_->AddOdometry(Odom(kT0 + kSecond / 10, b)).ok());
  Pose2D mid = a;
  mid.x_m += 0.1;
  mid.yaw_rad += 0.05;
  const ScanOutcome out = session_->AddScan(ScanAt(mid, kT0 + kSecond / 20)).value();
  // map = odom at the first scan, which is not matched: the pose is the prior.
  EXPECT_NEAR(out.T_map_base.x_m, mid.x_m, 1e-9);
  EXPECT_NEAR(out.T_map_base.yaw_rad, mid.yaw_rad, 1e-9);
  EXPECT_EQ(out.state, TrackingState::kInitializing);
  EXPECT_TRUE(out.keyframe);
  EXPECT_TRUE(out.inserted);
}

TEST_F(SlamSessionTest, ExtrapolatesWithTwistWithinTheLimit) {
  OdometryInput o = Odom(kT0, world_.start);
  o.has_twist = true;
  o.vx_m_s = 1.0;
  ASSERT_TRUE(session_->AddOdometry(o).ok());
  Pose2D ahead = world_.start;
  ahead.x_m += 0.2;
  const ScanOutcome out = session_->AddScan(ScanAt(ahead, kT0 + kSecond / 5)).value();
  EXPECT_NEAR(out.T_map_base.x_m, ahead.x_m, 1e-9);
  absl::StatusOr<ScanOutcome> late = session_->AddScan(ScanAt(ahead, kT0 + kSecond));
  EXPECT_EQ(late.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(late.status().message(), HasSubstr("after the last odometry"));
}

TEST_F(SlamSessionTest, RejectedInputLeavesStateUnchanged) {
  EXPECT_EQ(session_->AddScan(ScanAt(world_.start, kT0)).status().code(),
            absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(session_->AddOdometry(Odom(kT0, world_.start)).ok());
  EXPECT_THAT(session_->AddOdometry(Odom(kT0, world_.start)).message(), HasSubstr("duplicates"));
  EXPECT_THAT(session_->AddOdometry(Odom(kT0 + 1, {std::nan(""), 0, 0})).message(),
              HasSubstr("odometry.pose"));
  ScanInput bad = ScanAt(world_.start, kT0);
  bad.ranges_m[3] = -1.0f;
  EXPECT_THAT(session_->AddScan(bad).status().message(), HasSubstr("scan.ranges_m[3]: negative"));
  bad.ranges_m.pop_back();
  EXPECT_THAT(session_->AddScan(bad).status().message(), HasSubstr("399 beams"));
  const SessionState s = session_->State();
  EXPECT_EQ(s.scan_count, 0);
  EXPECT_EQ(s.rejected_count, 5);
  EXPECT_TRUE(session_->Grid().cells.empty());
}

TEST_F(SlamSessionTest, KeyframesAreSpacedAlongAHotel5Drive) {
  sim::RobotOptions ro;
  ro.seed = 5;
  const laser::testing::SimRun run = laser::testing::DriveTour(world_, {}, ro, 0.1, 60.0);
  ASSERT_GT(run.scans.size(), 300u);
  for (size_t i = 0; i < run.scans.size(); ++i) {
    const int64_t t = kT0 + static_cast<int64_t>(i) * kSecond / 10;
    ASSERT_TRUE(session_->AddOdometry(Odom(t, run.odom[i])).ok());
    ScanInput in;
    in.stamp_ns = t;
    in.ranges_m = run.scans[i].ranges_m;
    ASSERT_TRUE(session_->AddScan(in).ok());
  }
  int64_t next = 0;
  const std::vector<TrajectoryEntry> keys = session_->Trajectory(0, 100000, true, &next);
  EXPECT_EQ(next, -1);
  ASSERT_GT(keys.size(), 10u);
  for (size_t k = 1; k < keys.size(); ++k) {
    EXPECT_EQ(keys[k].keyframe_id, keys[k - 1].keyframe_id + 1);
    const double d = std::hypot(keys[k].T_map_base.x_m - keys[k - 1].T_map_base.x_m,
                                keys[k].T_map_base.y_m - keys[k - 1].T_map_base.y_m);
    const double a = std::abs(
        Pose2D::NormalizeAngle(keys[k].T_map_base.yaw_rad - keys[k - 1].T_map_base.yaw_rad));
    EXPECT_TRUE(d >= 0.5 || a >= 0.35) << k;
    EXPECT_LT(d, 0.8) << k;  // ~0.1 m per scan: never far beyond the spacing
  }
  const PendingResults pending = session_->Pending();
  EXPECT_EQ(pending.keyframes.size(), keys.size());
  EXPECT_GT(pending.grid.width, 0);
  session_->MarkStored(1, pending.keyframes_end);
  EXPECT_TRUE(session_->Pending().keyframes.empty());
  EXPECT_EQ(session_->State().grid_version, 1);
}

// LOCALIZATION with a camera needs a usable stored visual map and a BoW
// vocabulary; each refusal is FAILED_PRECONDITION naming session.camera.
TEST_F(SlamSessionTest, CameraLocalizationRefusesAMissingOrUnusableVisualMap) {
  SessionConfig config = config_;
  config.mode = SessionMode::kLocalization;
  config.initial_T_map_base = world_.start;
  CameraGeometry camera;
  camera.intrinsics.width_px = 640;
  camera.intrinsics.height_px = 480;
  camera.intrinsics.fx = camera.intrinsics.fy = 525;
  camera.intrinsics.cx = 319.5;
  camera.intrinsics.cy = 239.5;
  config.camera = camera;
  datasets::OccupancyGrid grid;
  grid.width = grid.height = 200;
  grid.resolution_m = 0.05;
  grid.origin = {world_.start.x_m - 5, world_.start.y_m - 5, 0};
  grid.cells.assign(200 * 200, 0);
  for (int col = 0; col < 200; ++col) grid.cells[150 * 200 + col] = 100;  // a wall
  // One keyframe of three features whose second links to a point that is
  // not in the map.
  vslam::MapData data;
  vslam::StoredKeyFrame kf;
  kf.id = 4;
  for (int i = 0; i < 3; ++i) kf.keypoints.emplace_back(100.0f + 10 * i, 200.0f, 31.0f, 0.0f, 0, 0);
  kf.descriptors = cv::Mat(3, 32, CV_8UC1, cv::Scalar(7));
  kf.map_points = {-1, 99, -1};
  data.keyframes.push_back(kf);

  const auto expect_refused = [&](const SessionOptions& options, const vslam::MapData* map,
                                  const std::string& prefix) {
    absl::StatusOr<std::unique_ptr<SlamSession>> s =
        SlamSession::CreateLocalization(config, options, grid, 1, map);
    ASSERT_FALSE(s.ok()) << prefix;
    EXPECT_EQ(s.status().code(), absl::StatusCode::kFailedPrecondition) << s.status();
    EXPECT_THAT(std::string(s.status().message()), ::testing::StartsWith(prefix));
  };
  SessionOptions with_vocabulary;
  absl::StatusOr<std::string> path = vslam::SimVocabularyPath(SIGNMAP_SOURCE_DIR);
  if (path.ok()) {
    absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> v = vslam::LoadVocabularyFile(*path);
    ASSERT_TRUE(v.ok()) << v.status();
    with_vocabulary.visual.vocabulary = *v;
  }
  expect_refused(with_vocabulary, nullptr, "session.camera: map 'm' has no visual keyframes");
  vslam::MapData empty;
  expect_refused(with_vocabulary, &empty, "session.camera: map 'm' has no visual keyframes");
  expect_refused(SessionOptions{}, &data,
                 "session.camera: localization on a visual map needs the server's BoW vocabulary");
  if (with_vocabulary.visual.vocabulary == nullptr) {
    GTEST_SKIP() << "no simulator vocabulary (SIGNMAP_SOURCE_DIR): " << path.status();
  }
  expect_refused(with_vocabulary, &data,
                 "session.camera: the stored visual map is unusable: keyframes[0].map_points[1]: "
                 "unknown point 99");
  // Without a camera the same session is laser-only and fine.
  config.camera.reset();
  const absl::Status laser_only =
      SlamSession::CreateLocalization(config, {}, grid, 1, nullptr).status();
  EXPECT_TRUE(laser_only.ok()) << laser_only;
}

// Loop closing runs in a camera MAPPING stream only when the option asks
// for it and there is a vocabulary (detection queries the keyframe
// database); a LOCALIZATION stream never closes loops, whatever the option.
TEST(CameraStreamTest, LoopClosingNeedsTheOptionAndAVocabularyAndIsOffInLocalization) {
  absl::StatusOr<std::string> path = vslam::SimVocabularyPath(SIGNMAP_SOURCE_DIR);
  if (!path.ok()) GTEST_SKIP() << "no simulator vocabulary (SIGNMAP_SOURCE_DIR): " << path.status();
  const std::shared_ptr<const bow::Vocabulary> vocabulary =
      vslam::LoadVocabularyFile(*path).value();
  CameraGeometry camera;
  camera.intrinsics = {320, 240, 262.5, 262.5, 159.5, 119.5};
  vslam::VisualOdometryOptions on;
  on.mapping.loop_closing.enabled = true;
  vslam::VisualOdometryOptions off = on;
  off.mapping.loop_closing.enabled = false;
  EXPECT_TRUE(CameraStream::Create(camera, on, vocabulary, 1).value()->loop_closing_enabled());
  EXPECT_FALSE(CameraStream::Create(camera, on, nullptr, 1).value()->loop_closing_enabled());
  EXPECT_FALSE(CameraStream::Create(camera, off, vocabulary, 1).value()->loop_closing_enabled());
  // A stored map of one keyframe with three features and no points.
  vslam::MapData data;
  vslam::StoredKeyFrame kf;
  kf.id = 4;
  for (int i = 0; i < 3; ++i) kf.keypoints.emplace_back(100.0f + 10 * i, 200.0f, 31.0f, 0.0f, 0, 0);
  kf.descriptors = cv::Mat(3, 32, CV_8UC1, cv::Scalar(7));
  kf.map_points = {-1, -1, -1};
  data.keyframes.push_back(kf);
  absl::StatusOr<std::unique_ptr<CameraStream>> localization =
      CameraStream::CreateLocalization(camera, on, vocabulary, data);
  ASSERT_TRUE(localization.ok()) << localization.status();
  EXPECT_FALSE((*localization)->loop_closing_enabled());
  EXPECT_EQ((*localization)->loop_closure_count(), 0);
  // The default of the server flag --camera_loop_closing (SessionOptions).
  SessionOptions options;
  EXPECT_TRUE(options.camera_loop_closing);
}

}  // namespace
}  // namespace signmap::slam_service
