#include "clients/demo_robot/conversions.h"

#include "absl/strings/str_cat.h"

namespace signmap::demo_robot {

absl::Time SimEpoch() {
  return absl::FromCivil(absl::CivilSecond(2026, 1, 1, 0, 0, 0), absl::UTCTimeZone());
}

void ToProto(absl::Time t, google::protobuf::Timestamp* out) {
  const int64_t ns = absl::ToUnixNanos(t);
  out->set_seconds(ns / 1000000000);
  out->set_nanos(static_cast<int32_t>(ns % 1000000000));
}

v1::Pose2 ToProto(const Pose2D& p) {
  v1::Pose2 out;
  out.set_x_m(p.x_m);
  out.set_y_m(p.y_m);
  out.set_yaw_rad(Pose2D::NormalizeAngle(p.yaw_rad));
  return out;
}

Pose2D FromProto(const v1::Pose2& p) { return Pose2D{p.x_m(), p.y_m(), p.yaw_rad()}; }

v1::Pose3 ToProto(const Eigen::Isometry3d& T) {
  v1::Pose3 out;
  out.mutable_position()->set_x_m(T.translation().x());
  out.mutable_position()->set_y_m(T.translation().y());
  out.mutable_position()->set_z_m(T.translation().z());
  const Eigen::Quaterniond q(T.linear());
  out.mutable_orientation()->set_w(q.w());
  out.mutable_orientation()->set_x(q.x());
  out.mutable_orientation()->set_y(q.y());
  out.mutable_orientation()->set_z(q.z());
  return out;
}

v1::LaserDescription LaserDescriptionOf(const LaserScan& scan, const Pose2D& T_base_laser) {
  v1::LaserDescription d;
  d.set_angle_min_rad(scan.angle_min_rad);
  d.set_angle_max_rad(scan.angle_max_rad);
  d.set_angle_increment_rad(scan.angle_increment_rad);
  d.set_range_min_m(scan.range_min_m);
  d.set_range_max_m(scan.range_max_m);
  *d.mutable_mount() = ToProto(T_base_laser);
  return d;
}

v1::LaserScan ToProto(const LaserScan& scan, double stamp_s) {
  v1::LaserScan out;
  ToProto(SimEpoch() + absl::Seconds(stamp_s), out.mutable_stamp());
  out.mutable_ranges_m()->Add(scan.ranges_m.begin(), scan.ranges_m.end());
  out.mutable_intensities()->Add(scan.intensities.begin(), scan.intensities.end());
  return out;
}

v1::Odometry ToProto(const Odometry& odometry, double stamp_s) {
  v1::Odometry out;
  ToProto(SimEpoch() + absl::Seconds(stamp_s), out.mutable_stamp());
  *out.mutable_pose() = ToProto(odometry.pose_odom_base);
  out.mutable_twist()->set_linear_x_m_s(odometry.linear_velocity_m_s);
  out.mutable_twist()->set_angular_z_rad_s(odometry.angular_velocity_rad_s);
  return out;
}

absl::StatusOr<datasets::OccupancyGrid> FromProto(const v1::OccupancyGrid& grid) {
  if (grid.width() <= 0 || grid.height() <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("grid.width, grid.height: must be > 0 (got ",
                                                   grid.width(), " x ", grid.height(), ")"));
  }
  if (grid.cells().size() != static_cast<size_t>(grid.width()) * grid.height()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "grid.cells: ", grid.cells().size(), " bytes for ", grid.width(), " x ", grid.height()));
  }
  datasets::OccupancyGrid out;
  out.width = grid.width();
  out.height = grid.height();
  out.resolution_m = grid.resolution_m();
  out.origin = FromProto(grid.origin());
  out.cells.assign(grid.cells().begin(), grid.cells().end());
  return out;
}

}  // namespace signmap::demo_robot
