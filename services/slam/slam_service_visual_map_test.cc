// The slam-service's guards around a visual map stored in map-service, over
// real channels (slam-service + map-service with SQLite, in-process), on a
// visual map written to map-service directly (keyframes with features and
// camera intrinsics, a grid):
//   - a LOCALIZATION session whose camera differs from the mapping camera
//     (focal length, principal point, resolution — also exactly scaled —,
//     an explicit other camera id, or a map stored without intrinsics) is
//     FAILED_PRECONDITION naming session.camera and what differs;
//   - a MAPPING session on a map that already holds a visual map, or beside
//     a live MAPPING session with a camera on the same map, is
//     FAILED_PRECONDITION naming session.map; a visual map stored by
//     another session meanwhile makes DeleteSession fail and keep the
//     session;
// and after every refusal the stored keyframes, points and grid are
// byte-identical. Plus the tolerance rules of CheckCameraMatchesStoredMap.
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/slam/slam_service_camera_test_util.h"
#include "services/slam/visual_map_check.h"

namespace signmap::slam_service::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// The robot's camera: 640×480, f = 525 px, 1.2 m up looking forward.
CameraIntrinsics Intrinsics() { return CameraIntrinsics{}; }
Eigen::Isometry3d Mount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1, 0.0, 1.2);
  return T;
}

class SlamServiceVisualMapTest : public SlamServiceTest {
 protected:
  // maps/`map`: a 4 m × 4 m free grid and `n` visual keyframes (20
  // features each) taken with `camera` (unset = stored without intrinsics)
  // by camera "robot-mapper/camera", plus one laser keyframe.
  void StoreVisualMap(const std::string& map, int n, const CameraIntrinsics* camera) {
    {
      v1::CreateMapRequest request;
      request.set_map_id(map);
      v1::CreateMapResponse response;
      grpc::ClientContext context;
      context.set_deadline(Deadline());
      ASSERT_TRUE(map_stub_->CreateMap(&context, request, &response).ok());
    }
    {
      v1::PutOccupancyGridRequest request;
      request.set_parent("maps/" + map);
      v1::OccupancyGrid* g = request.mutable_grid();
      g->set_width(80);
      g->set_height(80);
      g->set_resolution_m(0.05);
      g->mutable_origin()->set_x_m(-2);
      g->mutable_origin()->set_y_m(-2);
      g->set_cells(std::string(80 * 80, '\0'));
      v1::PutOccupancyGridResponse response;
      grpc::ClientContext context;
      context.set_deadline(Deadline());
      ASSERT_TRUE(map_stub_->PutOccupancyGrid(&context, request, &response).ok());
    }
    v1::BatchCreateKeyframesRequest request;
    request.set_parent("maps/" + map);
    for (int i = 1; i <= n + 1; ++i) {
      v1::Keyframe* k = request.add_keyframes();
      k->set_keyframe_id(i);
      k->mutable_stamp()->set_seconds(1'700'000'000 + i);
      k->mutable_pose()->mutable_position()->set_x_m(0.3 * i);
      k->mutable_pose()->mutable_orientation()->set_w(1.0);
      if (i == n + 1) continue;  // the laser keyframe
      k->set_camera_id("robot-mapper/camera");
      if (camera != nullptr) {
        v1::KeyframeCamera* c = k->mutable_camera();
        c->set_width_px(camera->width_px);
        c->set_height_px(camera->height_px);
        c->set_fx_px(camera->fx);
        c->set_fy_px(camera->fy);
        c->set_cx_px(camera->cx);
        c->set_cy_px(camera->cy);
      }
      for (int j = 0; j < 20; ++j) {
        v1::KeyframeFeature* f = k->add_features();
        f->set_x_px(30.0f * j + 5);
        f->set_y_px(20.0f * j + 7);
        f->set_size_px(31);
        f->set_angle_deg(static_cast<float>(j));
        f->set_feature_descriptor(std::string(32, static_cast<char>(i * 20 + j)));
      }
    }
    v1::BatchCreateKeyframesResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    const grpc::Status s = map_stub_->BatchCreateKeyframes(&context, request, &response);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }

  // Everything stored in maps/`map` that a refused call must not change:
  // the map's counts, every keyframe, every point, the latest grid.
  std::string Stored(const std::string& map) {
    std::string out;
    {
      v1::GetMapRequest request;
      request.set_name("maps/" + map);
      v1::GetMapResponse response;
      grpc::ClientContext context;
      context.set_deadline(Deadline());
      EXPECT_TRUE(map_stub_->GetMap(&context, request, &response).ok());
      response.mutable_map()->clear_update_time();
      out += response.SerializeAsString();
    }
    std::string token;
    do {
      v1::ListKeyframesRequest request;
      request.set_parent("maps/" + map);
      request.set_page_token(token);
      v1::ListKeyframesResponse response;
      grpc::ClientContext context;
      context.set_deadline(Deadline());
      EXPECT_TRUE(map_stub_->ListKeyframes(&context, request, &response).ok());
      for (const v1::Keyframe& k : response.keyframes()) out += k.SerializeAsString();
      token = response.next_page_token();
    } while (!token.empty());
    for (const v1::MapPoint& p : ListAllMapPoints("maps/" + map)) out += p.SerializeAsString();
    v1::GetOccupancyGridRequest request;
    request.set_parent("maps/" + map);
    v1::GetOccupancyGridResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    if (map_stub_->GetOccupancyGrid(&context, request, &response).ok()) {
      out += response.SerializeAsString();
    }
    return out;
  }

  grpc::Status CreateWithCamera(const std::string& id, v1::SessionMode mode,
                                const std::string& map, const v1::CameraDescription& camera) {
    v1::CreateSessionRequest request;
    request.set_session_id(id);
    request.mutable_session()->set_robot_id("robot-" + id);
    request.mutable_session()->set_mode(mode);
    *request.mutable_session()->mutable_laser() = Laser();
    request.mutable_session()->set_map(map);
    *request.mutable_session()->mutable_camera() = camera;
    v1::CreateSessionResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    return stub_->CreateSession(&context, request, &response);
  }

  int LiveSessions() {
    v1::ListSessionsRequest request;
    v1::ListSessionsResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    EXPECT_TRUE(stub_->ListSessions(&context, request, &response).ok());
    return response.sessions_size();
  }

  grpc::Status Delete(const std::string& name, bool discard) {
    v1::DeleteSessionRequest request;
    request.set_name(name);
    request.set_discard_results(discard);
    v1::DeleteSessionResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    return stub_->DeleteSession(&context, request, &response);
  }
};

TEST_F(SlamServiceVisualMapTest, LocalizationWithAnotherCameraIsRefusedAndChangesNothing) {
  const CameraIntrinsics k = Intrinsics();
  StoreVisualMap("hotel5", 3, &k);
  const std::string before = Stored("hotel5");
  const v1::CameraDescription same = CameraDescription(k, Mount());
  struct Case {
    const char* what;
    v1::CameraDescription camera;
    std::vector<std::string> expected;  // substrings of the message
  };
  std::vector<Case> cases;
  {
    v1::CameraDescription c = same;
    c.set_fx_px(1.1 * k.fx);
    cases.push_back({"focal length", c, {"session.camera: does not match", "fx_px 577.5 vs stored 525"}});
  }
  {
    v1::CameraDescription c = same;
    c.set_cx_px(k.cx + 2.0);
    cases.push_back({"principal point", c, {"session.camera: does not match", "cx_px 321.5 vs stored 319.5"}});
  }
  {
    v1::CameraDescription c = same;
    c.set_width_px(320);
    c.set_height_px(240);
    c.set_fx_px(k.fx / 2);
    c.set_fy_px(k.fy / 2);
    c.set_cx_px(159.75);
    c.set_cy_px(119.75);
    cases.push_back({"half resolution", c,
                     {"session.camera: does not match", "image size 320x240 px vs stored 640x480 px",
                      "scaled by 0.5 would fit", "send 640x480 images"}});
  }
  {
    v1::CameraDescription c = same;
    for (double d : {0.1, 0.0, 0.0, 0.0, 0.0}) c.add_distortion(d);
    cases.push_back({"distortion", c, {"session.camera: does not match", "distortion k1 0.1 vs stored 0"}});
  }
  {
    v1::CameraDescription c = same;
    c.set_camera_id("robot-other/front");
    cases.push_back({"camera id", c,
                     {"session.camera.camera_id: 'robot-other/front' is not the camera of",
                      "camera 'robot-mapper/camera'"}});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const grpc::Status s =
        CreateWithCamera("loc", v1::SESSION_MODE_LOCALIZATION, "maps/hotel5", c.camera);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
    EXPECT_THAT(s.error_message(), StartsWith("session.camera"));
    EXPECT_THAT(s.error_message(), HasSubstr("maps/hotel5 (3 keyframes from keyframe 1"));
    for (const std::string& e : c.expected) EXPECT_THAT(s.error_message(), HasSubstr(e));
    EXPECT_EQ(LiveSessions(), 0);
  }
  EXPECT_TRUE(Stored("hotel5") == before) << "a refused session changed the stored map";

  // A map whose visual keyframes were stored without intrinsics (before
  // map-service kept them) cannot be checked: refused, asking to map again.
  StoreVisualMap("legacy", 2, nullptr);
  const std::string legacy_before = Stored("legacy");
  const grpc::Status s = CreateWithCamera("loc", v1::SESSION_MODE_LOCALIZATION, "maps/legacy", same);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
  EXPECT_THAT(s.error_message(), StartsWith("session.camera: cannot be checked against"));
  EXPECT_THAT(s.error_message(), HasSubstr("stored without camera intrinsics"));
  EXPECT_TRUE(Stored("legacy") == legacy_before);
}

TEST_F(SlamServiceVisualMapTest, MappingOnAMapWithAVisualMapIsRefusedAndChangesNothing) {
  const CameraIntrinsics k = Intrinsics();
  StoreVisualMap("hotel5", 3, &k);
  const std::string before = Stored("hotel5");
  const grpc::Status with_camera = CreateWithCamera("map2", v1::SESSION_MODE_MAPPING,
                                                    "maps/hotel5", CameraDescription(k, Mount()));
  EXPECT_EQ(with_camera.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(with_camera.error_message(),
              StartsWith("session.map: maps/hotel5 already holds a visual map (3 visual "
                         "keyframes"));
  EXPECT_THAT(with_camera.error_message(), HasSubstr("LOCALIZATION"));
  // Laser only too: its grid would be in a frame of its own, and a
  // LOCALIZATION session loads the latest grid with the visual map.
  const grpc::Status laser_only = Create("map3", "robot-3", v1::SESSION_MODE_MAPPING, "maps/hotel5");
  EXPECT_EQ(laser_only.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(laser_only.error_message(), StartsWith("session.map: maps/hotel5 already holds"));
  EXPECT_EQ(LiveSessions(), 0);
  EXPECT_TRUE(Stored("hotel5") == before) << "a refused session changed the stored map";
  // A new map is fine.
  EXPECT_TRUE(CreateWithCamera("map4", v1::SESSION_MODE_MAPPING, "maps/hotel5-b",
                               CameraDescription(k, Mount()))
                  .ok());
}

TEST_F(SlamServiceVisualMapTest, OverlappingMappingSessionsWithACameraAreRefused) {
  const v1::CameraDescription camera = CameraDescription(Intrinsics(), Mount());
  ASSERT_TRUE(CreateWithCamera("first", v1::SESSION_MODE_MAPPING, "maps/office", camera).ok());
  const grpc::Status second =
      CreateWithCamera("second", v1::SESSION_MODE_MAPPING, "maps/office", camera);
  EXPECT_EQ(second.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(second.error_message(),
              StartsWith("session.map: maps/office is being mapped by sessions/first with a "
                         "camera"));
  const grpc::Status laser = Create("third", "robot-3", v1::SESSION_MODE_MAPPING, "maps/office");
  EXPECT_EQ(laser.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(laser.error_message(), StartsWith("session.map: maps/office is being mapped"));
  // Another map, and laser-only sessions side by side (grid versions), are fine.
  EXPECT_TRUE(Create("fourth", "robot-4", v1::SESSION_MODE_MAPPING, "maps/lobby").ok());
  EXPECT_TRUE(Create("fifth", "robot-5", v1::SESSION_MODE_MAPPING, "maps/lobby").ok());
  EXPECT_EQ(LiveSessions(), 3);
  // Once the first ends, the map takes a new camera session.
  ASSERT_TRUE(Delete("sessions/first", /*discard=*/true).ok());
  EXPECT_TRUE(CreateWithCamera("second", v1::SESSION_MODE_MAPPING, "maps/office", camera).ok());
}

// A visual map stored on the session's map by someone else while the
// session ran (e.g. through another slam-service replica): DeleteSession
// does not mix its visual map in; the session is kept until discarded.
TEST_F(SlamServiceVisualMapTest, AVisualMapStoredMeanwhileIsNotMixedIn) {
  const CameraIntrinsics k = Intrinsics();
  ASSERT_TRUE(CreateWithCamera("late", v1::SESSION_MODE_MAPPING, "maps/hotel5",
                               CameraDescription(k, Mount()))
                  .ok());
  // The map exists now (CreateSession made it); add another visual map.
  v1::BatchCreateKeyframesRequest request;
  request.set_parent("maps/hotel5");
  v1::Keyframe* kf = request.add_keyframes();
  kf->set_keyframe_id(1000);
  kf->mutable_pose()->mutable_orientation()->set_w(1.0);
  v1::KeyframeFeature* f = kf->add_features();
  f->set_feature_descriptor(std::string(32, 'x'));
  v1::BatchCreateKeyframesResponse response;
  {
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    ASSERT_TRUE(map_stub_->BatchCreateKeyframes(&context, request, &response).ok());
  }
  const std::string before = Stored("hotel5");
  const grpc::Status s = Delete("sessions/late", /*discard=*/false);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
  EXPECT_THAT(s.error_message(), HasSubstr("session.map: maps/hotel5 now holds 1 visual keyframes "
                                           "stored by another MAPPING session"));
  EXPECT_EQ(LiveSessions(), 1);  // kept
  EXPECT_TRUE(Stored("hotel5") == before);
  EXPECT_TRUE(Delete("sessions/late", /*discard=*/true).ok());
  EXPECT_TRUE(Stored("hotel5") == before);
}

// The tolerances of the check itself (no gRPC).
TEST(CheckCameraMatchesStoredMapTest, SmallRecalibrationsPassAndLargerOnesDoNot) {
  StoredCamera stored;
  stored.camera_id = "robot-a/camera";
  stored.intrinsics_known = true;
  stored.intrinsics = CameraIntrinsics{};
  stored.first_keyframe_id = 4;
  stored.keyframes = 10;
  CameraIntrinsics k = stored.intrinsics;
  EXPECT_TRUE(CheckCameraMatchesStoredMap(k, "", "m", {stored}).ok());
  EXPECT_TRUE(CheckCameraMatchesStoredMap(k, "robot-a/camera", "m", {stored}).ok());
  EXPECT_TRUE(CheckCameraMatchesStoredMap(k, "", "m", {}).ok());
  k.fx *= 1.0005;  // 0.05 %
  k.cy += 0.4;
  k.k1 = 5e-4;
  EXPECT_TRUE(CheckCameraMatchesStoredMap(k, "", "m", {stored}).ok());
  k.fy *= 1.002;  // 0.2 %
  const absl::Status s = CheckCameraMatchesStoredMap(k, "", "m", {stored});
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(s.message()), HasSubstr("fy_px"));
  EXPECT_THAT(std::string(s.message()), ::testing::Not(HasSubstr("fx_px")));
  // Every stored camera is checked, not just the first.
  StoredCamera other = stored;
  other.intrinsics.width_px = 800;
  other.first_keyframe_id = 20;
  const absl::Status second = CheckCameraMatchesStoredMap(stored.intrinsics, "", "m", {stored, other});
  EXPECT_THAT(std::string(second.message()), HasSubstr("from keyframe 20"));
  EXPECT_THAT(std::string(second.message()), HasSubstr("image size 640x480 px vs stored 800x480 px"));
}

}  // namespace
}  // namespace signmap::slam_service::testing
