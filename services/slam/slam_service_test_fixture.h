// Test fixture of the slam-service tests: slam-service and a real
// map-service (SQLite in a temp dir) in-process on ServiceHosts with
// OS-chosen ports, real channels, hotel5 and its simulated laser, and
// helpers to create sessions and stream simulator drives. Test-only.
#pragma once

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "libs/laser/laser_test_util.h"
#include "libs/semantic_map/sqlite_map_store.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/vslam/keyframe_bow.h"
#include "services/map/map_service.h"
#include "services/runtime/service_host.h"
#include "services/runtime/testing/test_support.h"
#include "services/slam/conversions.h"
#include "services/slam/slam_service.h"

namespace signmap::slam_service::testing {

using Stream = grpc::ClientReaderWriter<v1::TrackRequest, v1::TrackResponse>;

constexpr int64_t kT0 = int64_t{1'700'000'000} * 1'000'000'000;

std::chrono::system_clock::time_point Deadline(int s = 30) {
  return std::chrono::system_clock::now() + std::chrono::seconds(s);
}

class SlamServiceTest : public ::testing::Test {
 protected:
  SlamServiceTest() : log_("slam_test", runtime::LogLevel::kWarn, [](const std::string&) {}) {}

  void SetUp() override {
    dir_ = runtime::test_support::MakeTempDir();
    store_ = semantic_map::SqliteMapStore::Open({dir_ + "/map.db"}).value();
    map_ = semantic_map::SemanticMap::Create(store_.get(), {}).value();
    map_service_ = std::make_unique<map_service::MapServiceImpl>(map_.get(), map_service_options_);
    runtime::ServerOptions options;
    options.listen_address = "127.0.0.1:0";
    map_host_ = std::make_unique<runtime::ServiceHost>(options, &log_);
    map_host_->AddService(map_service_.get(), v1::MapService::service_full_name());
    ASSERT_TRUE(map_host_->Start().ok());
    map_stub_ = v1::MapService::NewStub(runtime::test_support::LocalChannel(map_host_->port()));
    map_client_ = std::make_unique<MapClient>(
        v1::MapService::NewStub(runtime::test_support::LocalChannel(map_host_->port())),
        absl::Seconds(10));
    SlamServiceOptions slam_options;
    slam_options.persist_every_scans = 400;
    slam_options.session.visual.vocabulary = vocabulary_;
    TuneSlamOptions(&slam_options);
    service_ = std::make_unique<SlamServiceImpl>(map_client_.get(), &log_, slam_options);
    host_ = std::make_unique<runtime::ServiceHost>(options, &log_);
    host_->AddService(service_.get(), v1::SlamService::service_full_name());
    ASSERT_TRUE(host_->Start().ok());
    stub_ = v1::SlamService::NewStub(runtime::test_support::LocalChannel(host_->port()));
    world_ = sim::BuiltinWorld("hotel5").value();
    laser_options_ = sim::LaserOptions{};
  }

  void TearDown() override {
    host_->Shutdown();
    map_host_->Shutdown();
    runtime::test_support::RemoveTree(dir_);
  }

  v1::LaserDescription Laser() const {
    const sim::LaserSimulator laser = sim::LaserSimulator::Create(world_, laser_options_).value();
    const LaserScan s = laser.Scan(world_.start, 0, 0);
    v1::LaserDescription d;
    d.set_angle_min_rad(s.angle_min_rad);
    d.set_angle_max_rad(s.angle_max_rad);
    d.set_angle_increment_rad(s.angle_increment_rad);
    d.set_range_min_m(s.range_min_m);
    d.set_range_max_m(s.range_max_m);
    return d;
  }

  grpc::Status Create(const std::string& id, const std::string& robot, v1::SessionMode mode,
                      const std::string& map, const Pose2D* initial = nullptr,
                      v1::CreateSessionResponse* response = nullptr) {
    v1::CreateSessionRequest request;
    request.set_session_id(id);
    request.mutable_session()->set_robot_id(robot);
    request.mutable_session()->set_mode(mode);
    *request.mutable_session()->mutable_laser() = Laser();
    request.mutable_session()->set_map(map);
    if (initial) PoseToProto(*initial, request.mutable_session()->mutable_initial_pose());
    v1::CreateSessionResponse ignored;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    return stub_->CreateSession(&context, request, response ? response : &ignored);
  }

  static v1::TrackRequest OdomRequest(int64_t stamp_ns, const Pose2D& pose) {
    v1::TrackRequest r;
    *r.mutable_odometry()->mutable_stamp() = StampToProto(stamp_ns);
    PoseToProto(pose, r.mutable_odometry()->mutable_pose());
    return r;
  }
  static v1::TrackRequest ScanRequest(int64_t stamp_ns, const LaserScan& scan) {
    v1::TrackRequest r;
    *r.mutable_scan()->mutable_stamp() = StampToProto(stamp_ns);
    r.mutable_scan()->mutable_ranges_m()->Add(scan.ranges_m.begin(), scan.ranges_m.end());
    return r;
  }

  struct DriveResult {
    std::vector<Pose2D> truth, estimate;
    std::vector<v1::DoorAreaEvent> doors;
    std::map<int64_t, Pose2D> truth_by_stamp;  // every streamed scan's true pose
    int lost = 0, matched = 0;
  };

  // Streams every `step`-th scan of `run` (odometry first, at the scan's
  // stamp) to session `name` and collects the results.
  DriveResult Drive(const std::string& name, const laser::testing::SimRun& run, size_t step) {
    DriveResult d;
    grpc::ClientContext context;
    context.set_deadline(Deadline(120));
    std::unique_ptr<Stream> stream = stub_->Track(&context);
    bool first = true;
    for (size_t i = 0; i < run.scans.size(); i += step) {
      const int64_t t = kT0 + static_cast<int64_t>(std::llround(run.scans[i].stamp_s * 1e9));
      v1::TrackRequest odom = OdomRequest(t, run.odom[i]);
      if (first) odom.set_session(name);
      first = false;
      EXPECT_TRUE(stream->Write(odom));
      EXPECT_TRUE(stream->Write(ScanRequest(t, run.scans[i])));
      v1::TrackResponse response;
      if (!stream->Read(&response)) break;
      EXPECT_TRUE(response.has_scan_result()) << response.error().message();
      const v1::ScanResult& r = response.scan_result();
      d.truth.push_back(run.truth[i]);
      d.truth_by_stamp[t] = run.truth[i];
      d.estimate.push_back(PoseFromProto(r.pose()));
      d.lost += r.tracking_status().state() == v1::TRACKING_STATE_LOST;
      d.matched += r.matched();
      for (const v1::DoorAreaEvent& e : r.door_events()) {
        d.doors.push_back(e);
      }
    }
    stream->WritesDone();
    // The stream's end closes the door tracks the robot is still beside.
    v1::TrackResponse end;
    EXPECT_TRUE(stream->Read(&end));
    EXPECT_TRUE(end.has_stream_end());
    for (const v1::DoorAreaEvent& e : end.stream_end().door_events()) d.doors.push_back(e);
    EXPECT_FALSE(stream->Read(&end));
    const grpc::Status s = stream->Finish();
    EXPECT_TRUE(s.ok()) << s.error_message();
    return d;
  }

  static double Rmse(const DriveResult& d) {
    double s = 0;
    for (size_t i = 0; i < d.truth.size(); ++i) {
      s += std::pow(d.truth[i].x_m - d.estimate[i].x_m, 2) +
           std::pow(d.truth[i].y_m - d.estimate[i].y_m, 2);
    }
    return std::sqrt(s / std::max<size_t>(1, d.truth.size()));
  }

  v1::SlamServiceGetOccupancyGridResponse SessionGrid(const std::string& name, bool pgm = false) {
    v1::SlamServiceGetOccupancyGridRequest request;
    request.set_name(name);
    request.set_include_pgm(pgm);
    v1::SlamServiceGetOccupancyGridResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    EXPECT_TRUE(stub_->GetOccupancyGrid(&context, request, &response).ok());
    return response;
  }

  // The whole camera trajectory of session `name` (one page).
  v1::GetTrajectoryResponse CameraTrajectory(const std::string& name) {
    v1::GetTrajectoryRequest request;
    request.set_name(name);
    request.set_page_size(10000);
    request.set_source(v1::TRAJECTORY_SOURCE_CAMERA);
    v1::GetTrajectoryResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    const grpc::Status s = stub_->GetTrajectory(&context, request, &response);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return response;
  }

  // Every map point of `map` ("maps/x") from map-service, all pages.
  std::vector<v1::MapPoint> ListAllMapPoints(const std::string& map) {
    std::vector<v1::MapPoint> out;
    std::string token;
    do {
      v1::ListMapPointsRequest request;
      request.set_parent(map);
      request.set_page_size(1000);
      request.set_page_token(token);
      v1::ListMapPointsResponse response;
      grpc::ClientContext context;
      context.set_deadline(Deadline());
      const grpc::Status s = map_stub_->ListMapPoints(&context, request, &response);
      EXPECT_TRUE(s.ok()) << s.error_message();
      if (!s.ok()) break;
      out.insert(out.end(), response.map_points().begin(), response.map_points().end());
      token = response.next_page_token();
    } while (!token.empty());
    return out;
  }

  // Every keyframe of `map` ("maps/x") from map-service, all pages of at
  // most `page_size` keyframes.
  std::vector<v1::Keyframe> ListKeyframesOf(const std::string& map, int page_size) {
    std::vector<v1::Keyframe> out;
    std::string token;
    int pages = 0;
    do {
      v1::ListKeyframesRequest request;
      request.set_parent(map);
      request.set_page_size(page_size);
      request.set_page_token(token);
      v1::ListKeyframesResponse response;
      grpc::ClientContext context;
      context.set_deadline(Deadline());
      const grpc::Status s = map_stub_->ListKeyframes(&context, request, &response);
      EXPECT_TRUE(s.ok()) << s.error_message();
      if (!s.ok()) break;
      EXPECT_LE(response.keyframes_size(), page_size);
      out.insert(out.end(), response.keyframes().begin(), response.keyframes().end());
      token = response.next_page_token();
      ++pages;
    } while (!token.empty() && pages < 10000);
    return out;
  }

  // DeleteSession of `name` ("sessions/x").
  grpc::Status DeleteSession(const std::string& name, v1::DeleteSessionResponse* response) {
    v1::DeleteSessionRequest request;
    request.set_name(name);
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    return stub_->DeleteSession(&context, request, response);
  }

  // Gives the service libs/vslam's simulator vocabulary (call in a derived
  // fixture's constructor, before SetUp); leaves vocabulary_ empty when the
  // file is missing, and the camera tests then fail on it.
  void UseSimVocabulary() {
    absl::StatusOr<std::string> path = vslam::SimVocabularyPath(SIGNMAP_SOURCE_DIR);
    if (!path.ok()) return;
    absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> v = vslam::LoadVocabularyFile(*path);
    if (v.ok()) vocabulary_ = *v;
  }

  v1::Session GetSession(const std::string& name) {
    v1::GetSessionRequest request;
    request.set_name(name);
    v1::GetSessionResponse response;
    grpc::ClientContext context;
    context.set_deadline(Deadline());
    EXPECT_TRUE(stub_->GetSession(&context, request, &response).ok());
    return response.session();
  }

  // A derived fixture's changes to the slam-service's options (called in
  // SetUp, after the defaults above are filled in).
  virtual void TuneSlamOptions(SlamServiceOptions*) {}

  // Set before SetUp (e.g. in a derived fixture's constructor) to give the
  // service a BoW vocabulary.
  std::shared_ptr<const bow::Vocabulary> vocabulary_;
  // Likewise for map-service's own options (e.g. a smaller keyframe page
  // budget, so that loading a visual map pages through size-cut pages).
  map_service::MapServiceOptions map_service_options_;
  runtime::JsonLogger log_;
  std::string dir_;
  std::unique_ptr<semantic_map::MapStore> store_;
  std::unique_ptr<semantic_map::SemanticMap> map_;
  std::unique_ptr<map_service::MapServiceImpl> map_service_;
  std::unique_ptr<runtime::ServiceHost> map_host_;
  std::unique_ptr<v1::MapService::Stub> map_stub_;
  std::unique_ptr<MapClient> map_client_;
  std::unique_ptr<SlamServiceImpl> service_;
  std::unique_ptr<runtime::ServiceHost> host_;
  std::unique_ptr<v1::SlamService::Stub> stub_;
  sim::World world_;
  sim::LaserOptions laser_options_;
};

}  // namespace signmap::slam_service::testing
