// Step 1 of the mission: the mapping drive. One single-threaded simulator
// loop at the control rate: at the scan rate the odometry and the laser scan
// go to slam-service in lock step (its pose comes back before the next
// step); at the frame rate, while the plate-look policy has the camera on a
// plate, the frame is JPEG-encoded and sent on the ocr-service stream with
// the context needed to place its lines later (the slam-service pose, the
// camera pan and the scan of that moment). OCR results arrive on the
// stream's reader thread; the loop places them (libs/placement, as the
// semantic-map evaluation does) and writes one observation batch per frame
// to map-service.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/demo_robot/conversions.h"
#include "clients/demo_robot/mission_internal.h"
#include "libs/common/status_macros.h"
#include "libs/placement/wall_placement.h"
#include "libs/sim/camera.h"
#include "libs/sim/plate_look.h"
#include "libs/sim/random.h"
#include "libs/sim/recorder.h"

namespace signmap::demo_robot {
namespace {

// What is needed to place a frame's lines once its OCR result arrives.
struct FrameContext {
  int frame = 0;
  double stamp_s = 0;
  Pose2D T_map_base;  // slam-service estimate at the frame
  sim::CameraMount mount;
  LaserScan scan;  // taken at the frame, laser frame
};

}  // namespace

absl::StatusOr<std::unique_ptr<ScopedSession>> StartSession(
    const MissionOptions& o, Services* services, const std::string& session_id,
    v1::SessionMode mode, const v1::LaserDescription& laser, const Pose2D* initial_pose) {
  v1::Session s;
  s.set_robot_id(o.robot_id);
  s.set_mode(mode);
  s.set_map("maps/" + o.map_id);
  *s.mutable_laser() = laser;
  if (initial_pose != nullptr) *s.mutable_initial_pose() = ToProto(*initial_pose);
  ASSIGN_OR_RETURN(v1::Session created, services->slam->CreateSession(session_id, s));
  (void)created;
  return std::make_unique<ScopedSession>(services->slam.get(), session_id);
}

absl::StatusOr<sim::LaserSimulator> MakeLaser(const sim::World& world, const MissionOptions& o,
                                              uint64_t salt) {
  sim::LaserOptions laser_opt;
  laser_opt.seed = sim::MixSeed(o.seed, salt);
  laser_opt.range_noise_stddev_m = sim::NoiseForDifficulty(o.difficulty).laser_range_stddev_m;
  laser_opt.scan_rate_hz = o.scan_rate_hz;
  return sim::LaserSimulator::Create(world, laser_opt);
}

sim::DiffDriveRobot MakeRobot(const sim::World& world, const MissionOptions& o, uint64_t salt,
                              const Pose2D& start) {
  sim::RobotOptions robot_opt;
  robot_opt.seed = sim::MixSeed(o.seed, salt);
  robot_opt.odometry_noise =
      robot_opt.odometry_noise.Scaled(sim::NoiseForDifficulty(o.difficulty).odometry_noise_scale);
  return sim::DiffDriveRobot(world, robot_opt, start);
}

absl::StatusOr<MappingSummary> RunMappingDrive(const MissionOptions& opt, const sim::World& world,
                                               Services* svc,
                                               std::vector<v1::DoorAreaEvent>* door_events) {
  MappingSummary out;
  const Pose2D start = opt.use_world_start ? world.start : opt.mapping_start;
  std::vector<Eigen::Vector2d> path = {{start.x_m, start.y_m}};
  if (!opt.mapping_waypoints.empty()) {
    path.insert(path.end(), opt.mapping_waypoints.begin(), opt.mapping_waypoints.end());
  } else if (!world.tour.empty()) {
    path.push_back(world.tour.front());
  } else {
    return absl::FailedPreconditionError(
        absl::StrCat("world \"", world.name, "\" has no tour; set mapping waypoints"));
  }
  ASSIGN_OR_RETURN(sim::LaserSimulator laser, MakeLaser(world, opt, 1));
  sim::DiffDriveRobot robot = MakeRobot(world, opt, 2, start);
  sim::PathFollower follower(path);
  sim::CameraOptions cam_opt;
  cam_opt.difficulty = opt.difficulty;
  cam_opt.seed = sim::MixSeed(opt.seed, 3);
  ASSIGN_OR_RETURN(std::unique_ptr<sim::CameraRenderer> camera,
                   sim::CameraRenderer::Create(world, cam_opt));
  const sim::RecorderOptions rec;  // the door-area policy's defaults, as `signmap sim drive`
  sim::PlateLookPolicy look(world, {rec.door_area_half_length_m, rec.door_area_depth_m,
                                    rec.look_time_s, rec.max_pan_rad});
  sim::CameraMount mount = rec.mount;
  mount.pan_rad = 0;
  const Pose2D T_base_laser = laser.options().mount;

  RETURN_IF_ERROR(svc->map->RecreateMap(opt.map_id, absl::StrCat(world.name, " (demo robot)")));
  const std::string session_id = opt.map_id + "-mapping";
  ASSIGN_OR_RETURN(std::unique_ptr<ScopedSession> session,
                   StartSession(opt, svc, session_id, v1::SESSION_MODE_MAPPING,
                                LaserDescriptionOf(laser.Scan(start, 0, 0), T_base_laser)));

  const absl::Duration stream_timeout = absl::Seconds(opt.max_drive_s * 4 + 600);
  ASSIGN_OR_RETURN(std::unique_ptr<SlamTrackStream> track,
                   SlamTrackStream::Open(svc->slam.get(), session_id, stream_timeout));
  ASSIGN_OR_RETURN(std::unique_ptr<OcrFrameStream> ocr,
                   OcrFrameStream::Open(svc->ocr_channel, stream_timeout));

  std::map<uint64_t, FrameContext> pending;
  const std::vector<int> jpeg_params = {cv::IMWRITE_JPEG_QUALITY, opt.jpeg_quality};
  // Places the lines of OCR results and writes one batch per frame.
  auto consume = [&](std::vector<v1::StreamReadSignsResponse> responses) -> absl::Status {
    for (const v1::StreamReadSignsResponse& r : responses) {
      auto it = pending.find(r.request_id());
      if (it == pending.end()) continue;
      const FrameContext ctx = std::move(it->second);
      pending.erase(it);
      if (r.has_error()) {
        ++out.frames_failed;
        if (opt.log)
          *opt.log << "  frame " << ctx.frame << ": ocr-service: " << r.error().message() << "\n";
        continue;
      }
      const Eigen::Isometry3d T_map_camera = sim::CameraPoseInMap(ctx.T_map_base, ctx.mount);
      const Pose2D T_map_laser = ctx.T_map_base * T_base_laser;
      std::vector<v1::TextObservation> batch;
      for (const v1::TextBlock& block : r.read().blocks()) {
        for (const v1::TextLine& line : block.lines()) {
          if (line.text().empty() || line.bounding_quad().vertices_size() != 4) continue;
          ++out.lines_read;
          std::array<cv::Point2f, 4> quad;
          for (int k = 0; k < 4; ++k) {
            quad[k] = {line.bounding_quad().vertices(k).x_px(),
                       line.bounding_quad().vertices(k).y_px()};
          }
          absl::StatusOr<placement::WallPlacement> p = placement::PlaceOnWall(
              placement::QuadCenter(quad), cam_opt.intrinsics, T_map_camera, ctx.scan, T_map_laser);
          if (!p.ok()) {
            if (absl::IsNotFound(p.status())) continue;  // no usable wall behind the text
            return p.status();
          }
          ++out.lines_placed;
          v1::TextObservation o;
          o.set_text(line.text());
          o.set_confidence(std::clamp(static_cast<double>(line.confidence()), 0.0, 1.0));
          *o.mutable_camera_pose() = ToProto(T_map_camera);
          o.mutable_position()->set_x_m(p->position_m.x());
          o.mutable_position()->set_y_m(p->position_m.y());
          o.mutable_position()->set_z_m(p->position_m.z());
          o.mutable_normal()->set_x(p->normal.x());
          o.mutable_normal()->set_y(p->normal.y());
          o.mutable_normal()->set_z(p->normal.z());
          ToProto(SimEpoch() + absl::Seconds(ctx.stamp_s), o.mutable_observe_time());
          batch.push_back(std::move(o));
        }
      }
      if (batch.empty()) continue;
      ASSIGN_OR_RETURN(v1::BatchCreateTextObservationsResponse written,
                       svc->map->AddObservations(
                           opt.map_id, absl::StrCat(session_id, "-frame-", ctx.frame), batch));
      out.observations += written.observations_size();
    }
    return absl::OkStatus();
  };

  const double dt = 1.0 / opt.control_rate_hz;
  const int scan_every =
      std::max(1, static_cast<int>(std::lround(opt.control_rate_hz / opt.scan_rate_hz)));
  // Frames are taken with a scan (their placement needs one): every
  // frame_every-th scan.
  const int frame_every =
      std::max(1, static_cast<int>(std::lround(opt.scan_rate_hz / opt.frame_rate_hz)));
  double target_pan = 0;
  double sq_sum = 0;
  uint64_t scan_index = 0;
  int frame = 0;
  for (int64_t step = 0;; ++step) {
    const double stamp = step * dt;
    if (step % scan_every == 0) {
      const Pose2D truth = robot.pose();
      const LaserScan scan = laser.Scan(truth, stamp, scan_index++);
      ASSIGN_OR_RETURN(v1::ScanResult result,
                       track->Scan(ToProto(robot.odometry(), stamp), ToProto(scan, stamp)));
      ++out.scans;
      if (result.matched()) ++out.scans_matched;
      for (const v1::DoorAreaEvent& e : result.door_events()) door_events->push_back(e);
      const Pose2D est = FromProto(result.pose());
      const double e2 = std::pow(est.x_m - truth.x_m, 2) + std::pow(est.y_m - truth.y_m, 2);
      sq_sum += e2;
      out.max_error_m = std::max(out.max_error_m, std::sqrt(e2));
      // A frame while the camera is on (or slewing onto) a plate.
      const bool looking = target_pan != 0 && std::abs(target_pan - mount.pan_rad) < 0.3;
      if ((out.scans - 1) % frame_every == 0 && looking) {
        const int k = frame++;
        const sim::RenderedView view = camera->Render(truth, mount, static_cast<uint64_t>(k));
        std::vector<uchar> jpeg;
        try {
          if (!cv::imencode(".jpg", view.bgr, jpeg, jpeg_params)) {
            return absl::InternalError(absl::StrCat("frame ", k, ": JPEG encoding failed"));
          }
        } catch (const cv::Exception& ex) {
          return absl::InternalError(absl::StrCat("frame ", k, ": ", ex.what()));
        }
        pending[static_cast<uint64_t>(k)] = FrameContext{k, stamp, est, mount, scan};
        RETURN_IF_ERROR(
            ocr->Send(static_cast<uint64_t>(k),
                      std::string(reinterpret_cast<const char*>(jpeg.data()), jpeg.size()),
                      v1::ReadOptions()));
        ++out.frames_sent;
      }
      RETURN_IF_ERROR(consume(ocr->Poll()));
      if (opt.log && out.scans % 100 == 0) {
        *opt.log << absl::StrFormat(
            "  mapping: %.1f m, %d scans, %d frames sent, %d observations\n",
            robot.distance_travelled_m(), out.scans, out.frames_sent, out.observations);
      }
      if (follower.done() || stamp > opt.max_drive_s) break;
    }
    const sim::VelocityCommand cmd = follower.Update(robot.pose());
    robot.Step(cmd.linear_m_s, cmd.angular_rad_s, dt);
    target_pan = look.Update(robot.pose(), mount, dt);
    const double max_step = rec.pan_rate_rad_s * dt;
    mount.pan_rad += std::clamp(target_pan - mount.pan_rad, -max_step, max_step);
    out.duration_s = stamp;
  }
  out.distance_m = robot.distance_travelled_m();
  out.ate_rmse_m = out.scans > 0 ? std::sqrt(sq_sum / out.scans) : 0;
  ASSIGN_OR_RETURN(v1::StreamEnd end, track->Finish());
  for (const v1::DoorAreaEvent& e : end.door_events()) door_events->push_back(e);
  out.door_events = static_cast<int>(door_events->size());
  ASSIGN_OR_RETURN(std::vector<v1::StreamReadSignsResponse> rest, ocr->Finish());
  RETURN_IF_ERROR(consume(std::move(rest)));
  out.frames_failed += static_cast<int>(pending.size());  // never answered

  session->Release();
  ASSIGN_OR_RETURN(v1::Session ended, svc->slam->DeleteSession(session_id));
  out.grid_version = ended.grid_version();
  out.keyframes_stored = ended.stored_keyframe_count();
  ASSIGN_OR_RETURN(v1::Map map, svc->map->GetMap(opt.map_id));
  out.landmarks = static_cast<int>(map.text_landmark_count());
  ASSIGN_OR_RETURN(v1::OccupancyGrid grid, svc->map->GetLatestGrid(opt.map_id));
  out.grid_width = grid.width();
  out.grid_height = grid.height();
  out.grid_resolution_m = grid.resolution_m();
  return out;
}

}  // namespace signmap::demo_robot
