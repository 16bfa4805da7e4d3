// SlamService with a camera, in-process over real channels with a real
// map-service (SQLite in a temp dir): a MAPPING session on hotel5 fed with
// the simulator's camera frames, laser scans and noisy wheel odometry
// (libs/vslam SimDrive, libs/sim LaserSimulator at the true pose), scored
// against the simulator's truth — camera poses, keyframe events, the camera
// trajectory, place recognition, and the visual map stored in map-service
// (map points with descriptors on the true wall surfaces).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/sim_drive.h"
#include "services/slam/slam_service_camera_test_util.h"

namespace signmap::slam_service::testing {
namespace {

class SlamServiceCameraTest : public SlamServiceTest {
 protected:
  SlamServiceCameraTest() {
    absl::StatusOr<std::string> path = vslam::SimVocabularyPath(SIGNMAP_SOURCE_DIR);
    if (path.ok()) {
      absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> v = vslam::LoadVocabularyFile(*path);
      if (v.ok()) vocabulary_ = *v;
    }
  }
};

TEST_F(SlamServiceCameraTest, CameraLaserOdometryStreamOnHotel5MatchesTheTruth) {
  if (vocabulary_ == nullptr) GTEST_SKIP() << "no simulator vocabulary (SIGNMAP_SOURCE_DIR)";
  vslam::SimDriveOptions drive_options;
  drive_options.world = "hotel5";
  drive_options.difficulty = sim::Difficulty::kEasy;
  std::unique_ptr<vslam::SimDrive> drive = vslam::SimDrive::Create(drive_options).value();
  const sim::LaserSimulator laser = sim::LaserSimulator::Create(world_, laser_options_).value();

  v1::CreateSessionRequest create;
  create.set_session_id("hotel-camera");
  create.mutable_session()->set_robot_id("robot-c");
  create.mutable_session()->set_mode(v1::SESSION_MODE_MAPPING);
  *create.mutable_session()->mutable_laser() = Laser();
  create.mutable_session()->set_map("maps/hotel5");
  *create.mutable_session()->mutable_camera() =
      CameraDescription(drive->intrinsics(), drive->T_base_camera());
  {
    v1::CreateSessionResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    const grpc::Status s = stub_->CreateSession(&context, create, &response);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_TRUE(response.session().has_camera());
  }

  // Stream: odometry, scan, camera frame at each 10 Hz stamp, ~9 m.
  grpc::ClientContext context;
  context.set_deadline(Deadline(120));
  std::unique_ptr<Stream> stream = stub_->Track(&context);
  struct CameraSample {
    v1::CameraResult result;
    Eigen::Isometry3d truth;
  };
  std::vector<CameraSample> samples;
  std::vector<vslam::SimFrame> kept;  // for place recognition
  std::set<int64_t> keyframe_ids;
  int keyframe_events = 0, png_frames = 0;
  vslam::SimFrame f;
  bool first = true;
  while (drive->Next(&f) && f.distance_m < 9.0) {
    const int64_t t = kT0 + static_cast<int64_t>(std::llround(f.stamp_s * 1e9));
    v1::TrackRequest odom = OdomRequest(t, f.odometry.pose_odom_base);
    if (first) odom.set_session("sessions/hotel-camera");
    first = false;
    ASSERT_TRUE(stream->Write(odom));
    ASSERT_TRUE(stream->Write(ScanRequest(t, laser.Scan(f.T_map_base, f.stamp_s, f.index))));
    // Every 10th frame as PNG (the decode path), the others raw mono8.
    const bool png = f.index % 10 == 5;
    png_frames += png;
    ASSERT_TRUE(stream->Write(png ? CameraPngRequest(t, f.grey) : CameraMono8Request(t, f.grey)));
    v1::TrackResponse scan_response, camera_response;
    ASSERT_TRUE(stream->Read(&scan_response));
    ASSERT_TRUE(scan_response.has_scan_result()) << scan_response.error().message();
    ASSERT_TRUE(stream->Read(&camera_response));
    ASSERT_TRUE(camera_response.has_camera_result()) << camera_response.error().message();
    const v1::CameraResult& r = camera_response.camera_result();
    if (r.tracking_status().state() != v1::TRACKING_STATE_OK) {
      EXPECT_FALSE(r.tracking_status().reason().empty());
      EXPECT_TRUE(r.pose_from_odometry());
    }
    for (const v1::VisualKeyframeEvent& e : r.keyframe_events()) {
      ++keyframe_events;
      EXPECT_GT(e.keyframe_id(), 0);
      EXPECT_TRUE(keyframe_ids.insert(e.keyframe_id()).second) << "duplicate keyframe id";
      EXPECT_NE(e.reason(), v1::VISUAL_KEYFRAME_REASON_UNSPECIFIED);
    }
    samples.push_back({r, f.T_map_camera});
    if (f.index % 20 == 0) kept.push_back(f);
  }
  stream->WritesDone();
  v1::TrackResponse end;
  EXPECT_TRUE(stream->Read(&end));
  EXPECT_TRUE(end.has_stream_end());
  ASSERT_TRUE(stream->Finish().ok());

  // Camera poses against the truth from the first OK frame on.
  int ok = 0, after_init = 0, first_ok = -1;
  double sum2 = 0, max_err = 0, yaw_max_deg = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const v1::CameraResult& r = samples[i].result;
    const bool is_ok = r.tracking_status().state() == v1::TRACKING_STATE_OK;
    if (first_ok < 0 && is_ok) first_ok = static_cast<int>(i);
    if (first_ok < 0) continue;
    ++after_init;
    if (!is_ok) continue;
    ++ok;
    const Eigen::Isometry3d T = Pose3FromProto(r.camera_pose(), "camera_pose").value();
    const double e = (T.translation() - samples[i].truth.translation()).norm();
    sum2 += e * e;
    max_err = std::max(max_err, e);
    const Eigen::AngleAxisd d(samples[i].truth.linear().transpose() * T.linear());
    yaw_max_deg = std::max(yaw_max_deg, std::abs(d.angle()) * 180 / M_PI);
  }
  const double rmse = ok > 0 ? std::sqrt(sum2 / ok) : 1e9;
  std::printf(
      "camera hotel5 via gRPC: %zu frames (%d PNG), first OK at frame %d, %d/%d OK after it; "
      "T_map_camera position error RMSE %.3f m, max %.3f m, rotation max %.2f deg; %d keyframe "
      "events\n",
      samples.size(), png_frames, first_ok, ok, after_init, rmse, max_err, yaw_max_deg,
      keyframe_events);
  ASSERT_GE(first_ok, 0) << "the camera never initialized";
  EXPECT_LT(first_ok, 30);
  EXPECT_GE(ok, after_init - 5);
  EXPECT_LT(rmse, 0.10);
  EXPECT_LT(max_err, 0.25);
  EXPECT_LT(yaw_max_deg, 3.0);
  EXPECT_GE(keyframe_events, 5);

  // The camera trajectory: the streamed frames, each pose where its keyframe
  // is now (local BA refined them since; no loop on this drive), as close
  // to the truth as streamed and near the streamed pose.
  v1::GetTrajectoryResponse trajectory = CameraTrajectory("sessions/hotel-camera");
  ASSERT_EQ(trajectory.poses_size(), static_cast<int>(samples.size()));
  int trajectory_keyframes = 0;
  double trajectory_sum2 = 0, moved_max_m = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const v1::TrajectoryPose& p = trajectory.poses(static_cast<int>(i));
    const v1::CameraResult& r = samples[i].result;
    EXPECT_EQ(StampFromProto(p.stamp(), true, "stamp").value(),
              StampFromProto(r.stamp(), true, "stamp").value());
    trajectory_keyframes += p.keyframe();
    const bool is_ok = r.tracking_status().state() == v1::TRACKING_STATE_OK;
    EXPECT_EQ(p.matched(), is_ok) << "pose " << i;
    if (!is_ok || static_cast<int>(i) < first_ok) continue;
    const Eigen::Isometry3d T = Pose3FromProto(p.camera_pose(), "camera_pose").value();
    trajectory_sum2 += (T.translation() - samples[i].truth.translation()).squaredNorm();
    const Eigen::Isometry3d streamed = Pose3FromProto(r.camera_pose(), "camera_pose").value();
    moved_max_m = std::max(moved_max_m, (T.translation() - streamed.translation()).norm());
  }
  const double trajectory_rmse = ok > 0 ? std::sqrt(trajectory_sum2 / ok) : 1e9;
  std::printf(
      "GetTrajectory (CAMERA): position error RMSE %.3f m (as streamed %.3f m); poses moved "
      "at most %.3f m from the streamed ones\n",
      trajectory_rmse, rmse, moved_max_m);
  EXPECT_GT(trajectory_keyframes, 0);
  EXPECT_LT(trajectory_rmse, 0.10);
  EXPECT_LT(moved_max_m, 0.10);

  // Place recognition: a frame seen earlier finds a keyframe near it.
  int recognized = 0, queried = 0;
  for (const vslam::SimFrame& q : kept) {
    if (q.index < first_ok + 10) continue;
    v1::RecognizePlaceRequest request;
    request.set_name("sessions/hotel-camera");
    *request.mutable_image() = Mono8Image(q.grey);
    request.set_max_results(3);
    v1::RecognizePlaceResponse response;
    grpc::ClientContext c;
    c.set_deadline(Deadline());
    const grpc::Status s = stub_->RecognizePlace(&c, request, &response);
    ASSERT_TRUE(s.ok()) << s.error_message();
    ++queried;
    ASSERT_GT(response.candidates_size(), 0);
    for (int i = 1; i < response.candidates_size(); ++i) {
      EXPECT_GE(response.candidates(i - 1).score(), response.candidates(i).score());
    }
    const v1::PlaceCandidate& best = response.candidates(0);
    EXPECT_TRUE(keyframe_ids.count(best.keyframe_id())) << best.keyframe_id();
    const Eigen::Isometry3d T = Pose3FromProto(best.camera_pose(), "camera_pose").value();
    const double d = (T.translation() - q.T_map_camera.translation()).norm();
    recognized += d < 1.0;
    std::printf("  place query at %.1f m: best keyframe %ld score %.3f, %.2f m from the truth\n",
                q.distance_m, static_cast<long>(best.keyframe_id()), best.score(), d);
  }
  EXPECT_GE(queried, 3);
  EXPECT_EQ(recognized, queried);

  // DeleteSession stores the visual map next to the grid and laser keyframes.
  const v1::Session before = GetSession("sessions/hotel-camera");
  EXPECT_EQ(before.camera_frame_count(), static_cast<int64_t>(samples.size()));
  EXPECT_GT(before.map_point_count(), 200);
  // Loop closing is on (the default) and the server has a vocabulary, but
  // this 9 m corridor drive never revisits a place: no (false) loop.
  EXPECT_EQ(before.loop_closure_count(), 0);
  v1::DeleteSessionResponse deleted;
  {
    v1::DeleteSessionRequest request;
    request.set_name("sessions/hotel-camera");
    grpc::ClientContext c;
    c.set_deadline(Deadline());
    const grpc::Status s = stub_->DeleteSession(&c, request, &deleted);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  const v1::Session& d = deleted.session();
  EXPECT_EQ(d.stored_visual_keyframe_count(), d.visual_keyframe_count());
  EXPECT_EQ(d.stored_map_point_count(), d.map_point_count());
  EXPECT_EQ(d.stored_keyframe_count(), d.keyframe_count());
  {
    v1::GetMapRequest request;
    request.set_name("maps/hotel5");
    v1::GetMapResponse response;
    grpc::ClientContext c;
    c.set_deadline(Deadline());
    ASSERT_TRUE(map_stub_->GetMap(&c, request, &response).ok());
    EXPECT_EQ(response.map().keyframe_count(), d.keyframe_count() + d.visual_keyframe_count());
    EXPECT_EQ(response.map().map_point_count(), d.map_point_count());
  }
  const std::vector<v1::MapPoint> points = ListAllMapPoints("maps/hotel5");
  ASSERT_EQ(static_cast<int64_t>(points.size()), d.map_point_count());
  const std::vector<sim::WallSegment> walls = sim::ComputeWalls(drive->world());
  int on_surface = 0, with_descriptor = 0, with_keyframes = 0;
  for (const v1::MapPoint& p : points) {
    with_descriptor += p.feature_descriptor().size() == 32;
    with_keyframes += p.keyframe_ids_size() > 0;
    for (int64_t k : p.keyframe_ids()) EXPECT_TRUE(keyframe_ids.count(k)) << k;
    const Eigen::Vector3d x(p.position().x_m(), p.position().y_m(), p.position().z_m());
    on_surface += vslam::DistanceToNearestSurface(drive->world(), walls, x) <= 0.10;
  }
  const double fraction = static_cast<double>(on_surface) / std::max<size_t>(1, points.size());
  std::printf(
      "stored visual map: %ld keyframes, %zu map points, %.1f %% within 0.10 m of a true "
      "surface, %d with a 32-byte descriptor\n",
      static_cast<long>(d.stored_visual_keyframe_count()), points.size(), 100 * fraction,
      with_descriptor);
  EXPECT_EQ(with_descriptor, static_cast<int>(points.size()));
  EXPECT_EQ(with_keyframes, static_cast<int>(points.size()));
  EXPECT_GE(fraction, 0.70);
}

// Reads the next response; its error message ("" for a result) and code.
std::string NextError(Stream* stream, int* code = nullptr, v1::TrackResponse* out = nullptr) {
  v1::TrackResponse r;
  if (!stream->Read(&r)) return "<stream ended>";
  if (code) *code = r.error().code();
  if (out) *out = r;
  return r.has_error() ? r.error().message() : "";
}

grpc::Status CreateWithCamera(v1::SlamService::Stub* stub, const std::string& id,
                              const v1::LaserDescription& laser,
                              const v1::CameraDescription* camera) {
  v1::CreateSessionRequest request;
  request.set_session_id(id);
  request.mutable_session()->set_robot_id("robot-" + id);
  request.mutable_session()->set_mode(v1::SESSION_MODE_MAPPING);
  *request.mutable_session()->mutable_laser() = laser;
  request.mutable_session()->set_map("maps/" + id);
  if (camera) *request.mutable_session()->mutable_camera() = *camera;
  v1::CreateSessionResponse response;
  grpc::ClientContext context;
  context.set_deadline(Deadline());
  return stub->CreateSession(&context, request, &response);
}

TEST_F(SlamServiceCameraTest, BadCameraInputIsRefusedNamingTheFieldAndChangesNothing) {
  std::unique_ptr<vslam::SimDrive> drive = vslam::SimDrive::Create({}).value();
  const v1::CameraDescription good = CameraDescription(drive->intrinsics(), drive->T_base_camera());
  // CreateSession: bad camera descriptions.
  struct Case {
    const char* what;
    std::function<void(v1::CameraDescription*)> spoil;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"zero fx", [](v1::CameraDescription* c) { c->set_fx_px(0); }, "session.camera.fx_px"},
      {"missing fy", [](v1::CameraDescription* c) { c->clear_fy_px(); }, "session.camera.fy_px"},
      {"NaN cx", [](v1::CameraDescription* c) { c->set_cx_px(std::nan("")); },
       "session.camera.cx_px"},
      {"tiny width", [](v1::CameraDescription* c) { c->set_width_px(10); },
       "session.camera.width_px"},
      {"3 distortion values",
       [](v1::CameraDescription* c) {
         for (int i = 0; i < 3; ++i) c->add_distortion(0.01);
       },
       "session.camera.distortion"},
      {"no mount", [](v1::CameraDescription* c) { c->clear_mount(); }, "session.camera.mount"},
      {"zero quaternion",
       [](v1::CameraDescription* c) {
         v1::Quaternion* q = c->mutable_mount()->mutable_orientation();
         q->set_w(0), q->set_x(0), q->set_y(0), q->set_z(0);
       },
       "session.camera.mount.orientation"},
  };
  for (const Case& c : cases) {
    v1::CameraDescription camera = good;
    c.spoil(&camera);
    const grpc::Status s = CreateWithCamera(stub_.get(), "bad-camera", Laser(), &camera);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.what;
    EXPECT_THAT(s.error_message(), ::testing::StartsWith(c.expected)) << c.what;
  }

  // A session without a camera refuses frames (and the camera queries).
  ASSERT_TRUE(CreateWithCamera(stub_.get(), "no-camera", Laser(), nullptr).ok());
  vslam::SimFrame f0, f1;
  ASSERT_TRUE(drive->Next(&f0));
  ASSERT_TRUE(drive->Next(&f1));
  {
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    std::unique_ptr<Stream> stream = stub_->Track(&context);
    v1::TrackRequest r = CameraMono8Request(kT0, f0.grey);
    r.set_session("sessions/no-camera");
    ASSERT_TRUE(stream->Write(r));
    int code = 0;
    EXPECT_THAT(NextError(stream.get(), &code),
                ::testing::StartsWith("camera_frame: the session has no camera"));
    EXPECT_EQ(code, 3);
    stream->WritesDone();
    v1::TrackResponse end;
    EXPECT_TRUE(stream->Read(&end));
    EXPECT_TRUE(stream->Finish().ok());
  }
  {
    v1::RecognizePlaceRequest request;
    request.set_name("sessions/no-camera");
    *request.mutable_image() = Mono8Image(f0.grey);
    v1::RecognizePlaceResponse response;
    grpc::ClientContext context;
    EXPECT_EQ(stub_->RecognizePlace(&context, request, &response).error_code(),
              grpc::StatusCode::FAILED_PRECONDITION);
  }
  {
    v1::GetTrajectoryRequest request;
    request.set_name("sessions/no-camera");
    request.set_source(v1::TRAJECTORY_SOURCE_CAMERA);
    v1::GetTrajectoryResponse response;
    grpc::ClientContext context;
    EXPECT_EQ(stub_->GetTrajectory(&context, request, &response).error_code(),
              grpc::StatusCode::FAILED_PRECONDITION);
  }

  // A session with a camera: per-frame errors, the stream goes on.
  ASSERT_TRUE(CreateWithCamera(stub_.get(), "camera", Laser(), &good).ok());
  grpc::ClientContext context;
  context.set_deadline(Deadline());
  std::unique_ptr<Stream> stream = stub_->Track(&context);
  int code = 0;
  v1::TrackRequest first = CameraMono8Request(kT0, f0.grey);
  first.set_session("sessions/camera");
  ASSERT_TRUE(stream->Write(first));
  EXPECT_THAT(NextError(stream.get(), &code), ::testing::HasSubstr("camera_frame.stamp: no odometry"));
  EXPECT_EQ(code, 9);  // FAILED_PRECONDITION
  const int64_t t1 = kT0 + 100'000'000;
  ASSERT_TRUE(stream->Write(OdomRequest(kT0, f0.odometry.pose_odom_base)));
  ASSERT_TRUE(stream->Write(OdomRequest(t1, f1.odometry.pose_odom_base)));
  ASSERT_TRUE(stream->Write(CameraMono8Request(kT0, f0.grey)));
  v1::TrackResponse accepted;
  ASSERT_EQ(NextError(stream.get(), &code, &accepted), "");
  ASSERT_TRUE(accepted.has_camera_result());
  EXPECT_EQ(accepted.camera_result().tracking_status().state(), v1::TRACKING_STATE_INITIALIZING);
  EXPECT_FALSE(accepted.camera_result().tracking_status().reason().empty());

  cv::Mat small;
  cv::resize(f1.grey, small, cv::Size(320, 240));
  std::string truncated_png = PngImage(f1.grey).content();
  truncated_png.resize(truncated_png.size() / 2);
  struct FrameCase {
    const char* what;
    v1::TrackRequest request;
    const char* expected;
  };
  std::vector<FrameCase> frames;
  {
    v1::TrackRequest r = CameraMono8Request(t1, f1.grey);
    r.mutable_camera_frame()->clear_stamp();
    frames.push_back({"no stamp", r, "camera_frame.stamp: required"});
  }
  {
    v1::TrackRequest r = CameraMono8Request(t1, f1.grey);
    r.mutable_camera_frame()->clear_image();
    frames.push_back({"no image", r, "camera_frame.image: required"});
  }
  {
    v1::Image garbage;
    garbage.set_content("this is not an image");
    frames.push_back({"garbage", CameraRequest(t1, garbage),
                      "camera_frame.image.content: not a JPEG or PNG file"});
  }
  {
    v1::Image png;
    png.set_content(truncated_png);
    frames.push_back(
        {"truncated PNG", CameraRequest(t1, png), "camera_frame.image.content: truncated PNG"});
  }
  frames.push_back({"small PNG", CameraPngRequest(t1, small),
                    "camera_frame.image: 320 x 240 px, the session's camera is 640 x 480 px"});
  frames.push_back({"small mono8", CameraMono8Request(t1, small),
                    "camera_frame.image: 320 x 240 px, the session's camera is 640 x 480 px"});
  {
    v1::TrackRequest r = CameraMono8Request(t1, f1.grey);
    r.mutable_camera_frame()->mutable_image()->mutable_content()->resize(1000);
    frames.push_back({"short mono8", r, "camera_frame.image.content: 1000 bytes"});
  }
  {
    v1::TrackRequest r = CameraMono8Request(t1, f1.grey);
    r.mutable_camera_frame()->mutable_image()->set_step_bytes(100);
    frames.push_back({"step below a row", r, "camera_frame.image.step_bytes: 100"});
  }
  frames.push_back({"duplicated stamp", CameraMono8Request(kT0, f1.grey),
                    "camera_frame.stamp: 1700000000.000000000 s duplicates"});
  frames.push_back({"stamp before", CameraMono8Request(kT0 - 1, f1.grey),
                    "camera_frame.stamp: 1699999999.999999999 s is before"});
  for (const FrameCase& c : frames) {
    ASSERT_TRUE(stream->Write(c.request));
    EXPECT_THAT(NextError(stream.get(), &code), ::testing::StartsWith(c.expected)) << c.what;
    EXPECT_EQ(code, 3) << c.what;
  }
  // Still fine after all that.
  ASSERT_TRUE(stream->Write(CameraPngRequest(t1, f1.grey)));
  ASSERT_EQ(NextError(stream.get(), &code, &accepted), "");
  EXPECT_TRUE(accepted.has_camera_result());
  const v1::Session session = GetSession("sessions/camera");
  EXPECT_EQ(session.camera_frame_count(), 2);
  EXPECT_EQ(session.rejected_count(), static_cast<int64_t>(frames.size()) + 1);
  EXPECT_EQ(CameraTrajectory("sessions/camera").poses_size(), 2);
  // RecognizePlace: a bad image and bad options.
  {
    v1::RecognizePlaceRequest request;
    request.set_name("sessions/camera");
    request.mutable_image()->set_content("garbage");
    v1::RecognizePlaceResponse response;
    grpc::ClientContext c;
    const grpc::Status s = stub_->RecognizePlace(&c, request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(s.error_message(), ::testing::StartsWith("image.content"));
  }
  {
    v1::RecognizePlaceRequest request;
    request.set_name("sessions/camera");
    *request.mutable_image() = Mono8Image(f1.grey);
    request.set_min_score(1.5);
    v1::RecognizePlaceResponse response;
    grpc::ClientContext c;
    const grpc::Status s = stub_->RecognizePlace(&c, request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(s.error_message(), ::testing::StartsWith("min_score"));
  }
  stream->WritesDone();
  v1::TrackResponse end;
  EXPECT_TRUE(stream->Read(&end));
  EXPECT_TRUE(stream->Finish().ok());
}

}  // namespace
}  // namespace signmap::slam_service::testing
