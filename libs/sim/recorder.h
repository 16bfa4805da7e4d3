// The data-set recorder behind `signmap sim drive`: drives the robot along the
// world's tour (World::tour, pure pursuit on the corridor midlines), panning
// the camera toward the doorplate at door areas as in paper 000 ("rotates the
// camera toward the doorplate"), and writes a TUM-style folder:
//
//   rgb/<stamp>.png, rgb.txt        camera frames ("timestamp filename"), when
//                                   images are on and the camera is built
//   depth/<stamp>.png, depth.txt    16-bit PNG, depth [m] × 5000 (TUM), 0 = none;
//                                   only with write_depth
//   groundtruth.txt                 TUM trajectory of the camera optical frame in
//                                   map: "timestamp tx ty tz qx qy qz qw"
//   base_groundtruth.txt            the same for base_link (z = 0)
//   odometry.txt                    "timestamp x y yaw v w": base_link in odom [m,
//                                   rad, m/s, rad/s]; odom = map at the start
//   scans.txt                       one scan per line: "timestamp angle_min
//                                   angle_increment range_min range_max N
//                                   r_1 … r_N i_1 … i_N" (laser frame; ranges [m]
//                                   with REP-117 "inf"/"-inf", intensities [0, 1])
//   camera.yaml                     intrinsics, camera and laser mounts, rates,
//                                   seed, difficulty, depth factor
//   texts.txt                       per frame, the plates/signs in view (camera
//                                   ground truth); only with images
//   plates.yaml, plates.txt, doors.txt, zones.txt   (ground_truth.h)
//   world.yaml                      the world (world_yaml.h)
//
// Every stream is recorded at rate_hz with a deterministic clock starting at
// 0 s; the same world, options and seed produce the same bytes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/sim/camera.h"
#include "libs/sim/laser.h"
#include "libs/sim/robot.h"
#include "libs/sim/world.h"

namespace signmap::sim {

struct RecorderOptions {
  std::string out_dir;                        // created if missing; existing files are overwritten
  uint64_t seed = 1;                          // seeds laser, odometry and camera noise
  Difficulty difficulty = Difficulty::kEasy;  // camera degradations; also scales the
                                              // laser (σ 0.005/0.01/0.02/0.03 m) and odometry
                                              // noise (×0/0.5/1/2) for clean/easy/medium/hard
  double rate_hz = 10.0;                      // frames, scans, odometry and poses
  double control_rate_hz = 50.0;              // path follower and integration
  int max_frames = 0;                         // stop after this many frames; 0 = the whole tour
  double max_duration_s = 1800.0;             // safety stop (a stuck robot)
  bool write_images = true;                   // rgb/ (ignored when the camera is not built)
  bool write_depth = false;                   // depth/
  CameraIntrinsics intrinsics;                // 640x480, f = 525
  CameraMount mount;                          // pan is driven by the recorder
  LaserOptions laser;                         // seed and noise are set from the fields above
  RobotOptions robot;                         // seed and odometry noise set from the fields above
  PathFollowerOptions follower;
  // Door-area camera policy: a door is "in view range" while the robot is in
  // front of it (0 < distance from the wall < door_area_depth_m) and within
  // door_area_half_length_m along the wall of the midpoint between door and
  // plate. The camera then pans toward one such plate, holds it for
  // look_time_s, moves on to the next (e.g. the opposite door) and returns to
  // forward (pan 0) when every plate in range has been looked at.
  bool pan_at_doors = true;
  double door_area_half_length_m = 1.0;
  double door_area_depth_m = 2.0;
  double look_time_s = 0.8;
  double max_pan_rad = 2.0;     // |pan| limit
  double pan_rate_rad_s = 3.0;  // pan slew rate
  // Called after each frame with (frames done, estimated total); may be empty.
  std::function<void(int, int)> progress;

  absl::Status Validate() const;
};

struct RecordingSummary {
  int frames = 0;
  double duration_s = 0.0;
  double distance_m = 0.0;
  bool tour_completed = false;  // false when stopped by max_frames / max_duration
  int collision_steps = 0;      // control steps in which a wall stopped the robot
  bool images_written = false;
};

// Records the tour of `world` (which must validate and have a non-empty tour)
// into options.out_dir. Not thread-safe with respect to the output folder.
absl::StatusOr<RecordingSummary> RecordDataset(const World& world, const RecorderOptions& options);

// The camera optical frame in map for a robot pose and mount (REP-103 optical:
// z forward, x right, y down). Same as CameraRenderer::CameraPose.
Eigen::Isometry3d CameraPoseInMap(const Pose2D& T_map_base, const CameraMount& mount);

// Parses "clean", "easy", "medium", "hard".
absl::StatusOr<Difficulty> ParseDifficulty(const std::string& name);
const char* DifficultyName(Difficulty d);

}  // namespace signmap::sim
