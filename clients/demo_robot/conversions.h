// Domain ↔ proto conversions of the demo robot client: simulator scans,
// odometry and poses to the slam-service's sensor messages, map-service
// grids to libs/datasets grids. Simulator times [s since the run's start]
// become UTC timestamps from a fixed epoch (kSimEpoch) so that stamps are
// reproducible and strictly increasing.
#pragma once

#include <Eigen/Geometry>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "libs/common/sensor_types.h"
#include "libs/datasets/occupancy_map_io.h"
#include "signmap/v1/map_service.pb.h"
#include "signmap/v1/sensors.pb.h"

namespace signmap::demo_robot {

// 2026-01-01T00:00:00Z: simulator time 0.
absl::Time SimEpoch();
void ToProto(absl::Time t, google::protobuf::Timestamp* out);

v1::Pose2 ToProto(const Pose2D& p);
Pose2D FromProto(const v1::Pose2& p);
v1::Pose3 ToProto(const Eigen::Isometry3d& T);

// The scanner's constant geometry of `scan` with its mount T_base_laser.
v1::LaserDescription LaserDescriptionOf(const LaserScan& scan, const Pose2D& T_base_laser);
// A scan at simulator time stamp_s (ranges as REP-117, intensities kept).
v1::LaserScan ToProto(const LaserScan& scan, double stamp_s);
// Odometry at simulator time stamp_s (pose and twist).
v1::Odometry ToProto(const Odometry& odometry, double stamp_s);

// map-service grid → datasets grid. INVALID_ARGUMENT naming the field when
// the cell count is not width × height or the size is not positive.
absl::StatusOr<datasets::OccupancyGrid> FromProto(const v1::OccupancyGrid& grid);

}  // namespace signmap::demo_robot
