// Sensor and pose types shared by the simulator, the domain libraries and the
// data-set readers. Plain structs in SI units and REP-103 frames (x forward,
// y left, z up; yaw counter-clockwise); the camera optical frame is z forward,
// x right, y down.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace signmap {

// A planar pose: position [m] and heading [rad] of a frame in a parent frame
// (usually `map` or `odom` → `base_link`).
struct Pose2D {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // counter-clockwise from +x, in (-pi, pi]

  // Composition: this ∘ other (other expressed in this pose's frame).
  Pose2D operator*(const Pose2D& other) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {x_m + c * other.x_m - s * other.y_m, y_m + s * other.x_m + c * other.y_m,
            NormalizeAngle(yaw_rad + other.yaw_rad)};
  }
  // The inverse transform.
  Pose2D Inverse() const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {-c * x_m - s * y_m, s * x_m - c * y_m, NormalizeAngle(-yaw_rad)};
  }
  // Maps a point from this pose's frame to the parent frame.
  Eigen::Vector2d Apply(const Eigen::Vector2d& p) const {
    const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
    return {x_m + c * p.x() - s * p.y(), y_m + s * p.x() + c * p.y()};
  }
  static double NormalizeAngle(double a) {
    a = std::fmod(a + M_PI, 2.0 * M_PI);
    if (a <= 0.0) a += 2.0 * M_PI;
    return a - M_PI;
  }
};

// A 2D laser scan in the sensor frame, as sensor_msgs/LaserScan. Ranges follow
// REP-117: -inf = closer than range_min, +inf = no return within range_max,
// NaN = measurement error. Beam i points at angle_min + i * angle_increment.
struct LaserScan {
  double stamp_s = 0.0;          // time of the first beam [s]
  double angle_min_rad = 0.0;    // angle of the first beam [rad]
  double angle_max_rad = 0.0;    // angle of the last beam [rad]
  double angle_increment_rad = 0.0;  // between beams [rad], > 0 counter-clockwise
  double time_increment_s = 0.0;     // between beams [s]
  double scan_time_s = 0.0;          // between scans [s]
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  std::vector<float> ranges_m;       // one per beam [m]
  std::vector<float> intensities;    // one per beam, or empty [device units, 0..1 here]

  double BeamAngle(size_t i) const { return angle_min_rad + angle_increment_rad * i; }
  // True when ranges_m[i] is a valid measurement in [range_min, range_max].
  bool IsValid(size_t i) const {
    const float r = ranges_m[i];
    return std::isfinite(r) && r >= range_min_m && r <= range_max_m;
  }
};

// Pinhole intrinsics with plumb_bob distortion, as sensor_msgs/CameraInfo.
struct CameraIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double fx = 525.0, fy = 525.0;    // focal lengths [px]; fx == 0 means uncalibrated
  double cx = 319.5, cy = 239.5;    // principal point [px]
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;  // plumb_bob

  bool IsCalibrated() const { return fx > 0.0 && fy > 0.0; }
  bool HasDistortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
};

// Wheel odometry reading: the pose of base_link in odom, with velocities.
struct Odometry {
  double stamp_s = 0.0;
  Pose2D pose_odom_base;
  double linear_velocity_m_s = 0.0;
  double angular_velocity_rad_s = 0.0;
};

}  // namespace signmap
