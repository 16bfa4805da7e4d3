// The simulated robot: a differential-drive base (a disc on the floor) that
// integrates velocity commands, stops at walls, and reports noisy wheel
// odometry; and a pure-pursuit path follower that turns waypoints into
// commands (used by `signmap sim drive`).
//
// Frames (REP-105): the true pose is base_link in `map`; odometry is base_link
// in `odom`, where `odom` coincides with `map` at the start pose (so odometry
// without noise equals the truth).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "libs/common/sensor_types.h"
#include "libs/sim/random.h"
#include "libs/sim/world.h"

namespace signmap::sim {

// Odometry noise as a random walk: over a step that translates by Δs [m] and
// rotates by Δθ [rad], the measured increments get zero-mean Gaussian errors
// with variances
//   var(Δθ) = alpha1·|Δθ| + alpha2·|Δs|     [rad²]
//   var(Δs) = alpha3·|Δs| + alpha4·|Δθ|     [m²]
// i.e. the probabilistic-robotics α1..α4 model with variances that grow
// linearly with the motion, so the drift does not depend on the step size.
struct OdometryNoise {
  double alpha1 = 0.002;   // rad² per rad turned
  double alpha2 = 0.0001;  // rad² per m driven
  double alpha3 = 0.0005;  // m² per m driven
  double alpha4 = 0.0001;  // m² per rad turned
  static OdometryNoise None() { return {0, 0, 0, 0}; }
  OdometryNoise Scaled(double k) const { return {k * alpha1, k * alpha2, k * alpha3, k * alpha4}; }
};

struct RobotOptions {
  double radius_m = 0.20;       // collision disc
  double max_linear_m_s = 1.0;  // commands are clamped to these
  double max_angular_rad_s = 2.0;
  double max_step_m = 0.02;    // integration sub-step: translation
  double max_step_rad = 0.02;  //                       rotation
  OdometryNoise odometry_noise;
  uint64_t seed = 1;  // seeds the odometry noise
  absl::Status Validate() const;
};

// A differential-drive robot in one world. Not thread-safe. Holds a copy of
// the world's walls, so the World may be destroyed afterwards.
class DiffDriveRobot {
 public:
  DiffDriveRobot(const World& world, const RobotOptions& options, const Pose2D& start);

  // Applies (v [m/s], ω [rad/s]) for dt [s], clamped to the limits. Exact arc
  // integration in sub-steps; a sub-step whose translation would bring the disc
  // closer than radius_m to a wall is not taken and translation stops for the
  // rest of this call (rotation in place continues). Returns false on collision.
  bool Step(double linear_m_s, double angular_rad_s, double dt_s);

  const Pose2D& pose() const { return pose_; }  // base_link in map (truth)
  Odometry odometry() const;                    // base_link in odom, stamped
  double time_s() const { return time_s_; }
  bool collided() const { return collided_; }  // during the last Step
  double distance_travelled_m() const { return distance_m_; }

  // True when a disc of radius_m at p touches no wall and p is in free space.
  bool IsPoseFree(const Eigen::Vector2d& p) const;

 private:
  RobotOptions options_;
  std::vector<WallSegment> walls_;
  World world_;  // for IsFree
  Pose2D pose_;
  Pose2D odom_pose_;
  double v_ = 0, w_ = 0;
  double time_s_ = 0;
  double distance_m_ = 0;
  bool collided_ = false;
  SeededRng rng_;
};

struct VelocityCommand {
  double linear_m_s = 0.0;
  double angular_rad_s = 0.0;
};

struct PathFollowerOptions {
  double lookahead_m = 0.6;  // pure-pursuit look-ahead distance
  double cruise_speed_m_s = 0.5;
  double max_angular_rad_s = 1.2;
  double rotate_in_place_rad = 0.8;  // heading error above which the robot turns on the spot
  double goal_tolerance_m = 0.10;
  double approach_gain = 1.0;  // v ≤ gain · distance to the goal [1/s]
};

// Pure pursuit along a polyline. Progress is monotone: the follower advances to
// the next segment when the robot is within lookahead_m of its end, so paths
// that double back on themselves (there-and-back tours) work. Not thread-safe.
class PathFollower {
 public:
  // `waypoints` [m, map], at least one.
  PathFollower(std::vector<Eigen::Vector2d> waypoints, const PathFollowerOptions& options = {});

  // The command for the robot at `pose` (map). Zero once done().
  VelocityCommand Update(const Pose2D& pose);
  bool done() const { return done_; }
  // Index of the segment being followed (waypoints[i] → waypoints[i+1]).
  size_t segment() const { return segment_; }
  // Length of the polyline [m].
  double Length() const;

 private:
  std::vector<Eigen::Vector2d> path_;
  PathFollowerOptions options_;
  size_t segment_ = 0;
  bool done_ = false;
};

}  // namespace signmap::sim
