// Differential drive, odometry noise and pure pursuit.
#include "libs/sim/robot.h"

#include <algorithm>
#include <cmath>

namespace signmap::sim {
namespace {

double DistanceToSegment(const Eigen::Vector2d& p, const WallSegment& s) {
  const Eigen::Vector2d e = s.b - s.a;
  const double l2 = e.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - s.a).dot(e) / l2, 0.0, 1.0) : 0.0;
  return (p - (s.a + t * e)).norm();
}

// Exact constant-velocity arc over one sub-step: (Δs along the chord heading).
Pose2D Arc(const Pose2D& p, double ds, double dtheta) {
  Pose2D out = p;
  if (std::abs(dtheta) < 1e-9) {
    out.x_m += ds * std::cos(p.yaw_rad);
    out.y_m += ds * std::sin(p.yaw_rad);
  } else {
    // Chord of an arc of length ds and turn dtheta, taken at the mid heading.
    const double chord = ds * std::sin(0.5 * dtheta) / (0.5 * dtheta);
    out.x_m += chord * std::cos(p.yaw_rad + 0.5 * dtheta);
    out.y_m += chord * std::sin(p.yaw_rad + 0.5 * dtheta);
  }
  out.yaw_rad = Pose2D::NormalizeAngle(p.yaw_rad + dtheta);
  return out;
}

}  // namespace

absl::Status RobotOptions::Validate() const {
  if (!(radius_m > 0 && max_linear_m_s > 0 && max_angular_rad_s > 0 && max_step_m > 0 &&
        max_step_rad > 0)) {
    return absl::InvalidArgumentError("robot: radius, speed limits and step sizes must be > 0");
  }
  const OdometryNoise& n = odometry_noise;
  if (!(n.alpha1 >= 0 && n.alpha2 >= 0 && n.alpha3 >= 0 && n.alpha4 >= 0)) {
    return absl::InvalidArgumentError("robot: odometry noise alphas must be >= 0");
  }
  return absl::OkStatus();
}

DiffDriveRobot::DiffDriveRobot(const World& world, const RobotOptions& options, const Pose2D& start)
    : options_(options),
      walls_(ComputeWalls(world)),
      world_(world),
      pose_(start),
      odom_pose_(start),
      rng_(MixSeed(options.seed, 0x0D0)) {}

bool DiffDriveRobot::IsPoseFree(const Eigen::Vector2d& p) const {
  if (!IsFree(world_, p)) return false;
  for (const WallSegment& s : walls_) {
    if (DistanceToSegment(p, s) < options_.radius_m) return false;
  }
  return true;
}

bool DiffDriveRobot::Step(double v, double w, double dt) {
  collided_ = false;
  if (!(dt > 0)) return true;
  v = std::clamp(v, -options_.max_linear_m_s, options_.max_linear_m_s);
  w = std::clamp(w, -options_.max_angular_rad_s, options_.max_angular_rad_s);
  const int n =
      std::max(1, static_cast<int>(std::ceil(std::max(std::abs(v) * dt / options_.max_step_m,
                                                      std::abs(w) * dt / options_.max_step_rad))));
  const double h = dt / n;
  const OdometryNoise& a = options_.odometry_noise;
  bool blocked = false;
  double moved_m = 0;
  for (int i = 0; i < n; ++i) {
    double ds = blocked ? 0.0 : v * h;
    const double dth = w * h;
    Pose2D next = Arc(pose_, ds, dth);
    if (ds != 0.0 && !IsPoseFree({next.x_m, next.y_m})) {
      blocked = true;
      collided_ = true;
      ds = 0.0;
      next = Arc(pose_, 0.0, dth);
    }
    pose_ = next;
    moved_m += std::abs(ds);
    // Odometry: the same increments with random-walk noise (always drawn, so
    // the stream only depends on the number of sub-steps).
    const double n_th =
        rng_.Gaussian(std::sqrt(a.alpha1 * std::abs(dth) + a.alpha2 * std::abs(ds)));
    const double n_s = rng_.Gaussian(std::sqrt(a.alpha3 * std::abs(ds) + a.alpha4 * std::abs(dth)));
    odom_pose_ = Arc(odom_pose_, ds + n_s, dth + n_th);
  }
  distance_m_ += moved_m;
  time_s_ += dt;
  v_ = blocked ? moved_m / dt * (v < 0 ? -1 : 1) : v;
  w_ = w;
  return !blocked;
}

Odometry DiffDriveRobot::odometry() const {
  Odometry o;
  o.stamp_s = time_s_;
  o.pose_odom_base = odom_pose_;
  o.linear_velocity_m_s = v_;
  o.angular_velocity_rad_s = w_;
  return o;
}

PathFollower::PathFollower(std::vector<Eigen::Vector2d> waypoints,
                           const PathFollowerOptions& options)
    : path_(std::move(waypoints)), options_(options) {
  if (path_.empty()) done_ = true;
  if (path_.size() == 1) path_.push_back(path_.back());
}

double PathFollower::Length() const {
  double l = 0;
  for (size_t i = 1; i < path_.size(); ++i) l += (path_[i] - path_[i - 1]).norm();
  return l;
}

VelocityCommand PathFollower::Update(const Pose2D& pose) {
  if (done_) return {};
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  const size_t last = path_.size() - 1;
  while (segment_ + 1 < last && (path_[segment_ + 1] - p).norm() < options_.lookahead_m) ++segment_;
  const Eigen::Vector2d& goal = path_[last];
  const double to_goal = (goal - p).norm();
  if (segment_ + 1 == last && to_goal < options_.goal_tolerance_m) {
    done_ = true;
    return {};
  }
  // Project onto the current segment, then walk lookahead_m along the path.
  const Eigen::Vector2d a = path_[segment_], b = path_[segment_ + 1];
  const Eigen::Vector2d e = b - a;
  const double len = e.norm();
  double t = len > 1e-9 ? std::clamp((p - a).dot(e) / (len * len), 0.0, 1.0) : 1.0;
  double remaining = options_.lookahead_m;
  Eigen::Vector2d target = a + t * e;
  size_t k = segment_;
  while (true) {
    const Eigen::Vector2d end = path_[k + 1];
    const double left = (end - target).norm();
    if (remaining <= left) {
      target += remaining * (end - target) / std::max(left, 1e-12);
      break;
    }
    remaining -= left;
    target = end;
    if (k + 1 == last) break;
    ++k;
  }
  const Eigen::Vector2d d = target - p;
  const double dist = d.norm();
  if (dist < 1e-9) {
    done_ = true;
    return {};
  }
  const double alpha = Pose2D::NormalizeAngle(std::atan2(d.y(), d.x()) - pose.yaw_rad);
  VelocityCommand cmd;
  if (std::abs(alpha) > options_.rotate_in_place_rad) {
    cmd.angular_rad_s = std::copysign(options_.max_angular_rad_s, alpha);
    return cmd;
  }
  double v = options_.cruise_speed_m_s * std::max(std::cos(alpha), 0.2);
  if (segment_ + 1 == last) v = std::min(v, options_.approach_gain * to_goal + 0.05);
  const double curvature = 2.0 * std::sin(alpha) / dist;
  double w = v * curvature;
  if (std::abs(w) > options_.max_angular_rad_s) {
    v *= options_.max_angular_rad_s / std::abs(w);
    w = std::copysign(options_.max_angular_rad_s, w);
  }
  cmd.linear_m_s = v;
  cmd.angular_rad_s = w;
  return cmd;
}

}  // namespace signmap::sim
