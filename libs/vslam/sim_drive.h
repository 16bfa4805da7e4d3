// An in-process simulator drive for evaluating and testing the visual front
// end without writing a data set: the robot follows the world's tour (pure
// pursuit, as `signmap sim drive`), the camera looks forward (no door pans)
// and every 1/rate_hz a frame is produced with the rendered grey image, the
// noisy wheel odometry and the ground truth. Not thread-safe.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/sim/camera.h"
#include "libs/sim/robot.h"
#include "libs/sim/world.h"

namespace signmap::vslam {

struct SimDriveOptions {
  std::string world = "hotel5";  // built-in name or YAML path (sim::LoadWorld)
  sim::Difficulty difficulty = sim::Difficulty::kEasy;
  double rate_hz = 10.0;
  double control_rate_hz = 50.0;
  uint64_t seed = 1;
  bool render_depth = false;
  // Odometry noise = sim::OdometryNoise{} × this (the recorder's
  // clean/easy/medium/hard scales are 0 / 0.5 / 1 / 2).
  double odometry_noise_scale = 0.5;
  CameraIntrinsics intrinsics;  // 640x480, f = 525, no distortion
  sim::CameraMount mount;       // pan stays at mount.pan_rad
  double cruise_speed_m_s = 0.5;
  // The tour is driven this many times (a closed tour such as `loop`'s
  // revisits its start: loop closing).
  int laps = 1;
};

struct SimFrame {
  int64_t index = 0;
  double stamp_s = 0.0;
  cv::Mat grey;                     // CV_8UC1
  cv::Mat depth_m;                  // CV_32F when render_depth, else empty
  Odometry odometry;                // base_link in odom (noisy)
  Pose2D T_map_base;                // truth
  Eigen::Isometry3d T_map_camera;   // truth, optical frame
  double distance_m = 0.0;          // driven so far (truth)
};

// Distance [m] from a point in `map` to the nearest true surface of the
// world: a wall face (sim::ComputeWalls, floor to ceiling), the floor
// (z = 0) or the ceiling (z = wall_height_m). `walls` = ComputeWalls(world).
double DistanceToNearestSurface(const sim::World& world,
                                const std::vector<sim::WallSegment>& walls,
                                const Eigen::Vector3d& p_map);

class SimDrive {
 public:
  // INVALID_ARGUMENT / NOT_FOUND from the world or the renderer.
  static absl::StatusOr<std::unique_ptr<SimDrive>> Create(const SimDriveOptions& options);
  // The next frame; false when the tour is complete.
  bool Next(SimFrame* frame);
  // T_base_camera of the mount (camera optical frame in base_link).
  Eigen::Isometry3d T_base_camera() const;
  const CameraIntrinsics& intrinsics() const { return options_.intrinsics; }
  const sim::World& world() const { return world_; }

 private:
  SimDrive() = default;
  SimDriveOptions options_;
  sim::World world_;
  std::unique_ptr<sim::CameraRenderer> renderer_;
  std::unique_ptr<sim::DiffDriveRobot> robot_;
  std::unique_ptr<sim::PathFollower> follower_;
  int64_t k_ = 0;
  bool finished_ = false;
};

}  // namespace signmap::vslam
