// Visual localization on a map stored in map-service, end to end over real
// channels (slam-service + map-service with SQLite, in-process):
//   1. a MAPPING session with a camera drives hotel5 (simulator seed 1:
//      camera frames, laser scans, noisy wheel odometry); DeleteSession
//      stores the grid and the visual map — keyframes with their features
//      (keypoints, descriptors, point links) and the map points;
//   2. a LOCALIZATION session with a camera loads that visual map
//      (ListKeyframes / ListMapPoints) and is fed a second drive (seed 2:
//      other odometry and image noise) that starts 3 m into the corridor
//      with its odometry in a frame of its own; its camera poses are scored
//      against the simulator's truth, and the stored map must be unchanged.
// Between the two, on the stored map: a LOCALIZATION camera with another
// focal length and a second MAPPING session are refused (the stored map
// stays byte-identical; see slam_service_visual_map_test for all cases).
// Plus the refusals: a map without visual keyframes, bad keyframe features
// at map-service.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/sim_drive.h"
#include "services/slam/slam_service_camera_test_util.h"

namespace signmap::slam_service::testing {
namespace {

// Mapping drive length, and the part of the second drive localized (within
// the map; the start is ~3 m from the mapping drive's).
constexpr double kMappedM = 10.0;
constexpr double kLocalizeFromM = 3.0, kLocalizeToM = 9.5;

class SlamServiceLocalizationTest : public SlamServiceTest {
 protected:
  SlamServiceLocalizationTest() {
    UseSimVocabulary();
    // Keyframe pages cut by size after ~4 keyframes of ~1,000 features, so
    // the LOCALIZATION session's load (page size 100) must follow the page
    // tokens through about a dozen size-cut pages.
    map_service_options_.max_keyframe_page_bytes = 256 << 10;
  }

  grpc::Status CreateCameraSession(const std::string& id, v1::SessionMode mode,
                                   const v1::CameraDescription* camera,
                                   v1::CreateSessionResponse* response) {
    v1::CreateSessionRequest request;
    request.set_session_id(id);
    request.mutable_session()->set_robot_id("robot-" + id);
    request.mutable_session()->set_mode(mode);
    *request.mutable_session()->mutable_laser() = Laser();
    request.mutable_session()->set_map("maps/hotel5");
    if (camera) *request.mutable_session()->mutable_camera() = *camera;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    return stub_->CreateSession(&context, request, response);
  }

  grpc::Status Delete(const std::string& name, v1::DeleteSessionResponse* response) {
    return DeleteSession(name, response);
  }

  // Every keyframe of maps/hotel5, all pages (page size `page_size`).
  std::vector<v1::Keyframe> ListAllKeyframes(int page_size = 7) {
    return ListKeyframesOf("maps/hotel5", page_size);
  }

  v1::Map GetMap() {
    v1::GetMapRequest request;
    request.set_name("maps/hotel5");
    v1::GetMapResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    EXPECT_TRUE(map_stub_->GetMap(&context, request, &response).ok());
    return response.map();
  }
};

TEST_F(SlamServiceLocalizationTest, LocalizationTracksTheStoredVisualMapWithoutChangingIt) {
  if (vocabulary_ == nullptr) GTEST_SKIP() << "no simulator vocabulary (SIGNMAP_SOURCE_DIR)";
  vslam::SimDriveOptions drive_options;
  drive_options.world = "hotel5";
  drive_options.seed = 1;
  std::unique_ptr<vslam::SimDrive> drive = vslam::SimDrive::Create(drive_options).value();
  const sim::LaserSimulator laser = sim::LaserSimulator::Create(world_, laser_options_).value();
  const v1::CameraDescription camera =
      CameraDescription(drive->intrinsics(), drive->T_base_camera());

  // 1. Mapping: odometry, scan and camera frame at each 10 Hz stamp.
  {
    v1::CreateSessionResponse created;
    const grpc::Status s =
        CreateCameraSession("mapper", v1::SESSION_MODE_MAPPING, &camera, &created);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  int mapping_frames = 0, mapping_ok = 0;
  {
    grpc::ClientContext context;
    context.set_deadline(Deadline(300));
    std::unique_ptr<Stream> stream = stub_->Track(&context);
    vslam::SimFrame f;
    bool first = true;
    while (drive->Next(&f) && f.distance_m < kMappedM) {
      const int64_t t = kT0 + static_cast<int64_t>(std::llround(f.stamp_s * 1e9));
      v1::TrackRequest odom = OdomRequest(t, f.odometry.pose_odom_base);
      if (first) odom.set_session("sessions/mapper");
      first = false;
      ASSERT_TRUE(stream->Write(odom));
      ASSERT_TRUE(stream->Write(ScanRequest(t, laser.Scan(f.T_map_base, f.stamp_s, f.index))));
      ASSERT_TRUE(stream->Write(CameraMono8Request(t, f.grey)));
      v1::TrackResponse scan_response, camera_response;
      ASSERT_TRUE(stream->Read(&scan_response));
      ASSERT_TRUE(scan_response.has_scan_result()) << scan_response.error().message();
      ASSERT_TRUE(stream->Read(&camera_response));
      ASSERT_TRUE(camera_response.has_camera_result()) << camera_response.error().message();
      ++mapping_frames;
      mapping_ok += camera_response.camera_result().tracking_status().state() ==
                    v1::TRACKING_STATE_OK;
    }
    stream->WritesDone();
    v1::TrackResponse end;
    EXPECT_TRUE(stream->Read(&end));
    ASSERT_TRUE(stream->Finish().ok());
  }
  v1::DeleteSessionResponse mapped;
  {
    const grpc::Status s = Delete("sessions/mapper", &mapped);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  const v1::Session& m = mapped.session();
  EXPECT_EQ(m.stored_visual_keyframe_count(), m.visual_keyframe_count());
  EXPECT_EQ(m.stored_map_point_count(), m.map_point_count());

  // What map-service holds: visual keyframes carry consistent features.
  const std::vector<v1::Keyframe> keyframes_before = ListAllKeyframes();
  const std::vector<v1::MapPoint> points_before = ListAllMapPoints("maps/hotel5");
  const v1::Map map_before = GetMap();
  std::set<int64_t> point_ids;
  for (const v1::MapPoint& p : points_before) point_ids.insert(p.map_point_id());
  int visual = 0, laser_keyframes = 0;
  int64_t features = 0, links = 0, dangling = 0;
  for (const v1::Keyframe& k : keyframes_before) {
    EXPECT_EQ(k.name(), "maps/hotel5/keyframes/" + std::to_string(k.keyframe_id()));
    if (k.features().empty()) {
      ++laser_keyframes;
      continue;
    }
    ++visual;
    EXPECT_EQ(k.camera_id(), "robot-mapper/camera");
    // The mapping camera's intrinsics are stored with every visual keyframe.
    EXPECT_EQ(k.camera().width_px(), static_cast<uint32_t>(drive->intrinsics().width_px));
    EXPECT_EQ(k.camera().height_px(), static_cast<uint32_t>(drive->intrinsics().height_px));
    EXPECT_EQ(k.camera().fx_px(), drive->intrinsics().fx);
    EXPECT_EQ(k.camera().fy_px(), drive->intrinsics().fy);
    EXPECT_EQ(k.camera().cx_px(), drive->intrinsics().cx);
    EXPECT_EQ(k.camera().cy_px(), drive->intrinsics().cy);
    for (const v1::KeyframeFeature& f : k.features()) {
      ++features;
      ASSERT_EQ(f.feature_descriptor().size(), 32u);
      EXPECT_GE(f.x_px(), -1.0f);
      EXPECT_LE(f.x_px(), drive->intrinsics().width_px + 1.0f);
      EXPECT_GE(f.y_px(), -1.0f);
      EXPECT_LE(f.y_px(), drive->intrinsics().height_px + 1.0f);
      if (f.map_point_id() == 0) continue;
      ++links;
      dangling += point_ids.count(f.map_point_id()) == 0;
    }
  }
  std::printf(
      "mapping %.0f m: %d/%d camera frames OK; stored %d visual keyframes (%lld features, %lld "
      "linked to points, %lld dangling), %d laser keyframes, %zu map points\n",
      kMappedM, mapping_ok, mapping_frames, visual, static_cast<long long>(features),
      static_cast<long long>(links), static_cast<long long>(dangling), laser_keyframes,
      points_before.size());
  ASSERT_EQ(visual, m.visual_keyframe_count());
  ASSERT_GE(visual, 5);
  EXPECT_EQ(laser_keyframes, m.keyframe_count());
  EXPECT_EQ(dangling, 0);
  EXPECT_GT(links, 10 * visual);

  EXPECT_EQ(map_before.visual_keyframe_count(), visual);
  {
    // With page size 100, map-service cuts the pages by size (256 KiB here).
    v1::ListKeyframesRequest request;
    request.set_parent("maps/hotel5");
    request.set_page_size(100);
    v1::ListKeyframesResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    ASSERT_TRUE(map_stub_->ListKeyframes(&context, request, &response).ok());
    EXPECT_LT(response.keyframes_size(), visual);
    EXPECT_FALSE(response.next_page_token().empty());
    EXPECT_LE(response.ByteSizeLong(), map_service_options_.max_keyframe_page_bytes);
    std::printf("ListKeyframes page_size 100: first page %d keyframes, %zu bytes\n",
                response.keyframes_size(), response.ByteSizeLong());
  }

  // Refused on this map (checked unchanged at the end): a LOCALIZATION
  // camera with another focal length, and a second MAPPING session.
  {
    v1::CameraDescription other = camera;
    other.set_fx_px(1.05 * camera.fx_px());
    v1::CreateSessionResponse refused;
    grpc::Status s =
        CreateCameraSession("wrong-camera", v1::SESSION_MODE_LOCALIZATION, &other, &refused);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
    EXPECT_THAT(s.error_message(), ::testing::StartsWith("session.camera: does not match"));
    EXPECT_THAT(s.error_message(), ::testing::HasSubstr("fx_px"));
    std::printf("refused LOCALIZATION: %s\n", s.error_message().c_str());
    s = CreateCameraSession("mapper2", v1::SESSION_MODE_MAPPING, &camera, &refused);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
    EXPECT_THAT(s.error_message(),
                ::testing::StartsWith("session.map: maps/hotel5 already holds a visual map"));
    std::printf("refused MAPPING: %s\n", s.error_message().c_str());
  }

  // 2. Localization on the stored map, a second drive in its own odom frame.
  v1::CreateSessionResponse created;
  {
    const grpc::Status s =
        CreateCameraSession("localizer", v1::SESSION_MODE_LOCALIZATION, &camera, &created);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  EXPECT_EQ(created.session().visual_keyframe_count(), visual);
  const int64_t loaded_points = created.session().map_point_count();
  EXPECT_GT(loaded_points, 0);
  EXPECT_LE(loaded_points, static_cast<int64_t>(points_before.size()));

  vslam::SimDriveOptions second_options = drive_options;
  second_options.seed = 2;
  std::unique_ptr<vslam::SimDrive> second = vslam::SimDrive::Create(second_options).value();
  const Pose2D odom_frame{3.0, -2.0, 1.0};  // where this robot's odom frame is: unknown to it
  int frames = 0, ok = 0, first_ok = -1, keyframe_events = 0, wrong_ok = 0;
  std::vector<double> t_err;
  double max_r_deg = 0.0;
  {
    grpc::ClientContext context;
    context.set_deadline(Deadline(300));
    std::unique_ptr<Stream> stream = stub_->Track(&context);
    vslam::SimFrame f;
    bool first = true;
    while (second->Next(&f) && f.distance_m < kLocalizeToM) {
      if (f.distance_m < kLocalizeFromM) continue;
      const int64_t t = kT0 + static_cast<int64_t>(std::llround(f.stamp_s * 1e9));
      v1::TrackRequest odom = OdomRequest(t, odom_frame * f.odometry.pose_odom_base);
      if (first) odom.set_session("sessions/localizer");
      first = false;
      ASSERT_TRUE(stream->Write(odom));
      ASSERT_TRUE(stream->Write(CameraMono8Request(t, f.grey)));
      v1::TrackResponse response;
      ASSERT_TRUE(stream->Read(&response));
      ASSERT_TRUE(response.has_camera_result()) << response.error().message();
      const v1::CameraResult& r = response.camera_result();
      keyframe_events += r.keyframe_events_size();
      EXPECT_EQ(r.keyframe_count(), visual);
      if (r.tracking_status().state() == v1::TRACKING_STATE_OK) {
        if (first_ok < 0) first_ok = frames;
        ++ok;
        const Eigen::Isometry3d T = Pose3FromProto(r.camera_pose(), "camera_pose").value();
        const double e = (T.translation() - f.T_map_camera.translation()).norm();
        t_err.push_back(e);
        wrong_ok += e > 0.5;
        const Eigen::AngleAxisd d(f.T_map_camera.linear().transpose() * T.linear());
        max_r_deg = std::max(max_r_deg, std::abs(d.angle()) * 180 / M_PI);
      } else {
        EXPECT_FALSE(r.tracking_status().reason().empty());
        EXPECT_TRUE(r.pose_from_odometry());
      }
      ++frames;
    }
    stream->WritesDone();
    v1::TrackResponse end;
    EXPECT_TRUE(stream->Read(&end));
    ASSERT_TRUE(stream->Finish().ok());
  }
  ASSERT_GE(first_ok, 0) << "never relocalized in the stored map";
  std::sort(t_err.begin(), t_err.end());
  const double median = t_err[t_err.size() / 2];
  const double p90 = t_err[std::min(t_err.size() - 1, t_err.size() * 9 / 10)];
  std::printf(
      "localization %.1f-%.1f m on %d keyframes / %lld points loaded: first OK at frame %d, "
      "%d/%d frames OK, T_map_camera position error median %.3f m, p90 %.3f m, max %.3f m, "
      "rotation max %.2f deg, %d OK frames > 0.5 m off\n",
      kLocalizeFromM, kLocalizeToM, visual, static_cast<long long>(loaded_points), first_ok, ok,
      frames, median, p90, t_err.back(), max_r_deg, wrong_ok);
  EXPECT_LE(first_ok, 3);
  EXPECT_GE(ok, (frames - first_ok) * 9 / 10);
  EXPECT_LT(median, 0.10);
  EXPECT_LT(p90, 0.10);
  EXPECT_LT(t_err.back(), 0.25);
  EXPECT_EQ(wrong_ok, 0);
  EXPECT_LT(max_r_deg, 3.0);
  EXPECT_EQ(keyframe_events, 0);

  // The session's map and the stored map are unchanged, also after
  // DeleteSession (a LOCALIZATION session stores nothing).
  const v1::Session during = GetSession("sessions/localizer");
  EXPECT_EQ(during.visual_keyframe_count(), visual);
  EXPECT_EQ(during.map_point_count(), loaded_points);
  EXPECT_EQ(during.camera_tracked_frame_count(), ok);
  v1::DeleteSessionResponse deleted;
  ASSERT_TRUE(Delete("sessions/localizer", &deleted).ok());
  const std::vector<v1::Keyframe> keyframes_after = ListAllKeyframes(100);
  const std::vector<v1::MapPoint> points_after = ListAllMapPoints("maps/hotel5");
  const v1::Map map_after = GetMap();
  EXPECT_EQ(map_after.keyframe_count(), map_before.keyframe_count());
  EXPECT_EQ(map_after.map_point_count(), map_before.map_point_count());
  EXPECT_EQ(map_after.visual_keyframe_count(), map_before.visual_keyframe_count());
  EXPECT_EQ(map_after.occupancy_grid_version(), map_before.occupancy_grid_version());
  ASSERT_EQ(keyframes_after.size(), keyframes_before.size());
  ASSERT_EQ(points_after.size(), points_before.size());
  EXPECT_TRUE(Fingerprint(keyframes_after, points_after) ==
              Fingerprint(keyframes_before, points_before))
      << "the stored visual map changed";
}

// A LOCALIZATION session with a camera on a map that has a grid but no
// visual keyframes is refused naming session.camera; without a camera the
// same map is fine (laser only).
TEST_F(SlamServiceLocalizationTest, MapWithoutVisualKeyframesIsFailedPrecondition) {
  std::unique_ptr<vslam::SimDrive> drive = vslam::SimDrive::Create({}).value();
  const v1::CameraDescription camera =
      CameraDescription(drive->intrinsics(), drive->T_base_camera());
  ASSERT_TRUE(Create("laser-only", "robot-l", v1::SESSION_MODE_MAPPING, "maps/hotel5").ok());
  const laser::testing::SimRun run =
      laser::testing::DriveTour(world_, laser_options_, sim::RobotOptions{}, 0.1, 6.0);
  Drive("sessions/laser-only", run, 2);
  v1::DeleteSessionResponse deleted;
  ASSERT_TRUE(Delete("sessions/laser-only", &deleted).ok());
  ASSERT_GT(GetMap().occupancy_grid_version(), 0);

  v1::CreateSessionResponse response;
  const grpc::Status s =
      CreateCameraSession("loc-camera", v1::SESSION_MODE_LOCALIZATION, &camera, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
  EXPECT_THAT(s.error_message(), ::testing::StartsWith("session.camera: map 'hotel5' has no "
                                                       "visual keyframes"));
  const Pose2D start = world_.start;
  EXPECT_TRUE(Create("loc-laser", "robot-x", v1::SESSION_MODE_LOCALIZATION, "maps/hotel5", &start)
                  .ok());
}

// map-service refuses bad keyframe features naming the field, and lists
// keyframes with the usual paging errors.
TEST_F(SlamServiceLocalizationTest, MapServiceRefusesBadKeyframeFeatures) {
  {
    v1::CreateMapRequest request;
    request.set_map_id("hotel5");
    v1::CreateMapResponse response;
    grpc::ClientContext context;
    ASSERT_TRUE(map_stub_->CreateMap(&context, request, &response).ok());
  }
  const auto create = [this](const std::function<void(v1::KeyframeFeature*)>& spoil) {
    v1::BatchCreateKeyframesRequest request;
    request.set_parent("maps/hotel5");
    v1::Keyframe* k = request.add_keyframes();
    k->set_keyframe_id(1);
    k->mutable_pose()->mutable_orientation()->set_w(1);
    for (int i = 0; i < 2; ++i) {
      v1::KeyframeFeature* f = k->add_features();
      f->set_x_px(10);
      f->set_y_px(20);
      f->set_angle_deg(-1);
      f->set_feature_descriptor(std::string(32, '\x0f'));
    }
    spoil(k->mutable_features(1));
    v1::BatchCreateKeyframesResponse response;
    grpc::ClientContext context;
    return map_stub_->BatchCreateKeyframes(&context, request, &response);
  };
  struct Case {
    const char* what;
    std::function<void(v1::KeyframeFeature*)> spoil;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"short descriptor", [](auto* f) { f->set_feature_descriptor(std::string(31, 'x')); },
       "keyframes[0].features[1].feature_descriptor: 31 bytes"},
      {"no descriptor", [](auto* f) { f->clear_feature_descriptor(); },
       "keyframes[0].features[1].feature_descriptor: 0 bytes"},
      {"NaN x", [](auto* f) { f->set_x_px(std::nanf("")); }, "keyframes[0].features[1].x_px"},
      {"inf y", [](auto* f) { f->set_y_px(INFINITY); }, "keyframes[0].features[1].y_px"},
      {"octave", [](auto* f) { f->set_octave(-1); }, "keyframes[0].features[1].octave"},
      {"angle", [](auto* f) { f->set_angle_deg(400); }, "keyframes[0].features[1].angle_deg"},
      {"point id", [](auto* f) { f->set_map_point_id(-3); },
       "keyframes[0].features[1].map_point_id"},
  };
  for (const Case& c : cases) {
    const grpc::Status s = create(c.spoil);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.what;
    EXPECT_THAT(s.error_message(), ::testing::StartsWith(c.expected)) << c.what;
  }
  EXPECT_TRUE(ListAllKeyframes().empty());  // nothing was written
  ASSERT_TRUE(create([](auto*) {}).ok());
  const std::vector<v1::Keyframe> listed = ListAllKeyframes();
  ASSERT_EQ(listed.size(), 1u);
  ASSERT_EQ(listed[0].features_size(), 2);
  EXPECT_EQ(listed[0].features(1).feature_descriptor(), std::string(32, '\x0f'));
  EXPECT_EQ(listed[0].features(1).angle_deg(), -1.0f);

  v1::ListKeyframesRequest list;
  list.set_parent("maps/nope");
  v1::ListKeyframesResponse page;
  {
    grpc::ClientContext context;
    EXPECT_EQ(map_stub_->ListKeyframes(&context, list, &page).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  list.set_parent("maps/hotel5");
  list.set_page_token("garbage");
  {
    grpc::ClientContext context;
    EXPECT_EQ(map_stub_->ListKeyframes(&context, list, &page).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
}

}  // namespace
}  // namespace signmap::slam_service::testing
