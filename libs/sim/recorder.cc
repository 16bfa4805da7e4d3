// The recorder's loop: at every frame time, record the state (poses, odometry,
// scan, camera), then run the path follower and the robot at the control rate
// until the next frame. All output goes through string buffers formatted with
// fixed precision, so equal inputs give equal bytes.
#include "libs/sim/recorder.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "libs/common/status_macros.h"
#include "libs/sim/ground_truth.h"
#include "libs/sim/plate_look.h"
#include "libs/sim/text_file.h"
#include "libs/sim/world_yaml.h"

namespace signmap::sim {
namespace {

std::string TumLine(double stamp, const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  return absl::StrFormat("%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n", stamp, t.x(), t.y(), t.z(),
                         q.x(), q.y(), q.z(), q.w());
}

std::string Range(float r) {
  if (std::isnan(r)) return "nan";
  if (std::isinf(r)) return r > 0 ? "inf" : "-inf";
  return absl::StrFormat("%.4f", r);
}

std::string ScanLine(const LaserScan& s) {
  std::string out = absl::StrFormat("%.6f %.9f %.9f %.3f %.3f %d", s.stamp_s, s.angle_min_rad,
                                    s.angle_increment_rad, s.range_min_m, s.range_max_m,
                                    static_cast<int>(s.ranges_m.size()));
  for (float r : s.ranges_m) absl::StrAppend(&out, " ", Range(r));
  for (float i : s.intensities) absl::StrAppend(&out, " ", absl::StrFormat("%.3f", i));
  out += "\n";
  return out;
}

std::string CameraYaml(const RecorderOptions& o, const LaserOptions& laser) {
  const CameraIntrinsics& k = o.intrinsics;
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "width" << YAML::Value << k.width_px << YAML::Key << "height" << YAML::Value
    << k.height_px;
  e << YAML::Key << "K" << YAML::Value << YAML::Flow << YAML::BeginSeq << k.fx << 0 << k.cx << 0
    << k.fy << k.cy << 0 << 0 << 1 << YAML::EndSeq;
  e << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
  e << YAML::Key << "D" << YAML::Value << YAML::Flow << YAML::BeginSeq << k.k1 << k.k2 << k.p1
    << k.p2 << k.k3 << YAML::EndSeq;
  e << YAML::Key << "rate_hz" << YAML::Value << o.rate_hz;
  e << YAML::Key << "depth_factor" << YAML::Value << 5000;
  e << YAML::Key << "mount" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x_m"
    << YAML::Value << o.mount.x_m << YAML::Key << "y_m" << YAML::Value << o.mount.y_m << YAML::Key
    << "height_m" << YAML::Value << o.mount.height_m << YAML::Key << "tilt_rad" << YAML::Value
    << o.mount.tilt_rad << YAML::EndMap;
  e << YAML::Key << "pan" << YAML::Value
    << (o.pan_at_doors ? "toward the nearest plate at door areas (see groundtruth.txt)"
                       : "fixed 0");
  e << YAML::Key << "frame" << YAML::Value << "optical (z forward, x right, y down)";
  e << YAML::EndMap;
  e << YAML::Key << "laser" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "beams" << YAML::Value << laser.num_beams;
  e << YAML::Key << "angle_min_rad" << YAML::Value << laser.angle_min_rad;
  e << YAML::Key << "range_min_m" << YAML::Value << laser.range_min_m;
  e << YAML::Key << "range_max_m" << YAML::Value << laser.range_max_m;
  e << YAML::Key << "range_noise_stddev_m" << YAML::Value << laser.range_noise_stddev_m;
  e << YAML::Key << "mount" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x_m"
    << YAML::Value << laser.mount.x_m << YAML::Key << "y_m" << YAML::Value << laser.mount.y_m
    << YAML::Key << "yaw_rad" << YAML::Value << laser.mount.yaw_rad << YAML::Key << "height_m"
    << YAML::Value << laser.mount_height_m << YAML::EndMap;
  e << YAML::EndMap;
  e << YAML::Key << "seed" << YAML::Value << o.seed;
  e << YAML::Key << "difficulty" << YAML::Value << DifficultyName(o.difficulty);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace

const char* DifficultyName(Difficulty d) {
  switch (d) {
    case Difficulty::kClean:
      return "clean";
    case Difficulty::kEasy:
      return "easy";
    case Difficulty::kMedium:
      return "medium";
    case Difficulty::kHard:
      return "hard";
  }
  return "easy";
}

absl::StatusOr<Difficulty> ParseDifficulty(const std::string& name) {
  for (Difficulty d :
       {Difficulty::kClean, Difficulty::kEasy, Difficulty::kMedium, Difficulty::kHard}) {
    if (name == DifficultyName(d)) return d;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown difficulty \"", name, "\" (expected clean, easy, medium or hard)"));
}

Eigen::Isometry3d CameraPoseInMap(const Pose2D& T_map_base, const CameraMount& mount) {
  return CameraRenderer::CameraPose(T_map_base, mount);
}

absl::Status RecorderOptions::Validate() const {
  if (out_dir.empty()) return absl::InvalidArgumentError("recorder: out_dir is empty");
  if (!(rate_hz > 0 && rate_hz <= 100))
    return absl::InvalidArgumentError("recorder: rate_hz must be in (0, 100]");
  if (!(look_time_s > 0 && pan_rate_rad_s > 0 && door_area_half_length_m > 0 &&
        door_area_depth_m > 0)) {
    return absl::InvalidArgumentError("recorder: door-area policy parameters must be > 0");
  }
  if (!(control_rate_hz >= rate_hz))
    return absl::InvalidArgumentError("recorder: control_rate_hz must be >= rate_hz");
  if (max_frames < 0) return absl::InvalidArgumentError("recorder: max_frames must be >= 0");
  if (!(max_duration_s > 0))
    return absl::InvalidArgumentError("recorder: max_duration_s must be > 0");
  RETURN_IF_ERROR(laser.Validate());
  return robot.Validate();
}

absl::StatusOr<RecordingSummary> RecordDataset(const World& world, const RecorderOptions& opt) {
  RETURN_IF_ERROR(opt.Validate());
  RETURN_IF_ERROR(ValidateWorld(world));
  if (world.tour.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("world \"", world.name, "\" has no tour to drive"));
  }
  namespace fs = std::filesystem;
  const bool images = opt.write_images;
  const bool depth = images && opt.write_depth;
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (images) fs::create_directories(fs::path(opt.out_dir) / "rgb", ec);
  if (depth) fs::create_directories(fs::path(opt.out_dir) / "depth", ec);
  if (ec)
    return absl::PermissionDeniedError(
        absl::StrCat("cannot create ", opt.out_dir, ": ", ec.message()));

  const DifficultyNoise noise = NoiseForDifficulty(opt.difficulty);
  LaserOptions laser_opt = opt.laser;
  laser_opt.seed = MixSeed(opt.seed, 1);
  laser_opt.range_noise_stddev_m = noise.laser_range_stddev_m;
  laser_opt.scan_rate_hz = opt.rate_hz;
  ASSIGN_OR_RETURN(LaserSimulator laser, LaserSimulator::Create(world, laser_opt));
  RobotOptions robot_opt = opt.robot;
  robot_opt.seed = MixSeed(opt.seed, 2);
  robot_opt.odometry_noise = robot_opt.odometry_noise.Scaled(noise.odometry_noise_scale);
  DiffDriveRobot robot(world, robot_opt, world.start);
  std::vector<Eigen::Vector2d> path = {{world.start.x_m, world.start.y_m}};
  path.insert(path.end(), world.tour.begin(), world.tour.end());
  PathFollower follower(path, opt.follower);

  std::unique_ptr<CameraRenderer> camera;
  if (images) {
    CameraOptions cam_opt;
    cam_opt.intrinsics = opt.intrinsics;
    cam_opt.difficulty = opt.difficulty;
    cam_opt.render_depth = depth;
    cam_opt.seed = MixSeed(opt.seed, 3);
    ASSIGN_OR_RETURN(camera, CameraRenderer::Create(world, cam_opt));
  }

  std::string rgb_txt = "# color images\n# timestamp filename\n";
  std::string depth_txt = "# depth maps (16-bit PNG, depth [m] x 5000)\n# timestamp filename\n";
  std::string gt_txt =
      "# ground truth trajectory of the camera optical frame in map\n# timestamp tx ty tz qx qy qz "
      "qw\n";
  std::string base_txt =
      "# ground truth trajectory of base_link in map\n# timestamp tx ty tz qx qy qz qw\n";
  std::string odom_txt =
      "# wheel odometry: base_link in odom (odom = map at the start)\n# timestamp x_m y_m yaw_rad "
      "linear_m_s angular_rad_s\n";
  std::string scans_txt =
      "# timestamp angle_min_rad angle_increment_rad range_min_m range_max_m N ranges_m[N] "
      "intensities[N]\n# laser frame; REP-117: inf = no return, -inf = too close\n";
  std::string texts_txt =
      "# per frame, the texts in view: timestamp source(plate|sign) id visible_fraction distance_m "
      "tl_u tl_v tr_u tr_v br_u br_v bl_u bl_v text\n";

  const int steps_per_frame =
      std::max(1, static_cast<int>(std::lround(opt.control_rate_hz / opt.rate_hz)));
  const double dt = 1.0 / (opt.rate_hz * steps_per_frame);
  const double speed = std::max(0.05, opt.follower.cruise_speed_m_s);
  const int estimate =
      opt.max_frames > 0
          ? opt.max_frames
          : static_cast<int>(std::ceil(follower.Length() / speed * 1.02 * opt.rate_hz)) +
                static_cast<int>(world.tour.size() * opt.rate_hz);
  const int max_by_time = static_cast<int>(std::floor(opt.max_duration_s * opt.rate_hz)) + 1;
  RecordingSummary summary;
  summary.images_written = images;
  CameraMount mount = opt.mount;
  mount.pan_rad = 0;
  PlateLookPolicy look(world, {opt.door_area_half_length_m, opt.door_area_depth_m,
                               opt.look_time_s, opt.max_pan_rad});
  for (int k = 0;; ++k) {
    const double stamp = k / opt.rate_hz;
    const Pose2D pose = robot.pose();
    // Record the state at `stamp`.
    const Eigen::Quaterniond q_base(Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()));
    base_txt += TumLine(stamp, {pose.x_m, pose.y_m, 0.0}, q_base);
    const Eigen::Isometry3d T_map_cam = CameraPoseInMap(pose, mount);
    gt_txt += TumLine(stamp, T_map_cam.translation(),
                      Eigen::Quaterniond(T_map_cam.linear()).normalized());
    const Odometry odom = robot.odometry();
    odom_txt += absl::StrFormat("%.6f %.6f %.6f %.6f %.4f %.4f\n", stamp, odom.pose_odom_base.x_m,
                                odom.pose_odom_base.y_m, odom.pose_odom_base.yaw_rad,
                                odom.linear_velocity_m_s, odom.angular_velocity_rad_s);
    scans_txt += ScanLine(laser.Scan(pose, stamp, static_cast<uint64_t>(k)));
    if (images) {
      const RenderedView view = camera->Render(pose, mount, static_cast<uint64_t>(k));
      const std::string name = absl::StrFormat("%.6f.png", stamp);
      const std::string rgb_path = (fs::path(opt.out_dir) / "rgb" / name).string();
      try {
        if (!cv::imwrite(rgb_path, view.bgr))
          return absl::DataLossError("cannot write " + rgb_path);
        if (depth && !view.depth_m.empty()) {
          cv::Mat d16;
          view.depth_m.convertTo(d16, CV_16U, 5000.0);  // saturates at 65535 (13.1 m)
          const std::string depth_path = (fs::path(opt.out_dir) / "depth" / name).string();
          if (!cv::imwrite(depth_path, d16))
            return absl::DataLossError("cannot write " + depth_path);
          depth_txt += absl::StrFormat("%.6f depth/%s\n", stamp, name);
        }
      } catch (const cv::Exception& e) {
        return absl::InternalError(absl::StrCat("writing frame ", k, ": ", e.what()));
      }
      rgb_txt += absl::StrFormat("%.6f rgb/%s\n", stamp, name);
      for (const VisibleText& t : view.texts) {
        const bool plate = t.source == VisibleText::Source::kPlate;
        const std::string id = plate ? world.doors[t.index].id : world.signs[t.index].id;
        std::string line = absl::StrFormat("%.6f %s %s %.3f %.3f", stamp, plate ? "plate" : "sign",
                                           id, t.visible_fraction, t.distance_m);
        for (const cv::Point2f& c : t.corners_px)
          absl::StrAppend(&line, absl::StrFormat(" %.1f %.1f", c.x, c.y));
        absl::StrAppend(&texts_txt, line, " ", absl::StrJoin(t.lines, " | "), "\n");
      }
    }
    summary.frames = k + 1;
    summary.duration_s = stamp;
    if (opt.progress) opt.progress(k + 1, std::max(estimate, k + 1));
    if (follower.done()) {
      summary.tour_completed = true;
      break;
    }
    if ((opt.max_frames > 0 && k + 1 >= opt.max_frames) || k + 1 >= max_by_time) break;
    // Drive until the next frame.
    for (int s = 0; s < steps_per_frame; ++s) {
      const VelocityCommand cmd = follower.Update(robot.pose());
      if (!robot.Step(cmd.linear_m_s, cmd.angular_rad_s, dt)) ++summary.collision_steps;
      const double target = opt.pan_at_doors ? look.Update(robot.pose(), mount, dt) : 0.0;
      const double step = opt.pan_rate_rad_s * dt;
      mount.pan_rad += std::clamp(target - mount.pan_rad, -step, step);
    }
  }
  summary.distance_m = robot.distance_travelled_m();

  const std::string dir = opt.out_dir + "/";
  if (images) RETURN_IF_ERROR(WriteTextFile(dir + "rgb.txt", rgb_txt));
  if (images) RETURN_IF_ERROR(WriteTextFile(dir + "texts.txt", texts_txt));
  if (depth) RETURN_IF_ERROR(WriteTextFile(dir + "depth.txt", depth_txt));
  RETURN_IF_ERROR(WriteTextFile(dir + "groundtruth.txt", gt_txt));
  RETURN_IF_ERROR(WriteTextFile(dir + "base_groundtruth.txt", base_txt));
  RETURN_IF_ERROR(WriteTextFile(dir + "odometry.txt", odom_txt));
  RETURN_IF_ERROR(WriteTextFile(dir + "scans.txt", scans_txt));
  RETURN_IF_ERROR(WriteTextFile(dir + "camera.yaml", CameraYaml(opt, laser_opt)));
  RETURN_IF_ERROR(WriteWorldYamlFile(world, dir + "world.yaml"));
  RETURN_IF_ERROR(WriteGroundTruth(world, opt.out_dir));
  return summary;
}

}  // namespace signmap::sim
