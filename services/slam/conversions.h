// ToProto / FromProto between signmap.v1 SLAM messages and the session's
// plain types. FromProto functions validate and return INVALID_ARGUMENT
// whose message starts with the field path given as `field`.
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "google/protobuf/timestamp.pb.h"
#include "libs/datasets/occupancy_map_io.h"
#include "services/slam/slam_session.h"
#include "signmap/v1/slam_service.pb.h"

namespace signmap::slam_service {

// Nanoseconds since the Unix epoch; INVALID_ARGUMENT "<field>: …" when the
// timestamp is unset (`present` false) or out of range.
absl::StatusOr<int64_t> StampFromProto(const google::protobuf::Timestamp& t, bool present,
                                       const std::string& field);
google::protobuf::Timestamp StampToProto(int64_t ns);

Pose2D PoseFromProto(const v1::Pose2& p);
void PoseToProto(const Pose2D& p, v1::Pose2* out);

LaserGeometry LaserFromProto(const v1::LaserDescription& d);
void LaserToProto(const LaserGeometry& g, v1::LaserDescription* out);

absl::StatusOr<OdometryInput> OdometryFromProto(const v1::Odometry& o);
absl::StatusOr<ScanInput> ScanFromProto(const v1::LaserScan& s);

// Pose3 ↔ Eigen (an unset orientation is the identity; a zero or
// non-finite quaternion is INVALID_ARGUMENT "<field>.orientation: …").
absl::StatusOr<Eigen::Isometry3d> Pose3FromProto(const v1::Pose3& p, const std::string& field);
void Pose3ToProto(const Eigen::Isometry3d& T, v1::Pose3* out);

// CameraDescription → CameraGeometry, validated: INVALID_ARGUMENT
// "<field>.fx_px: …" etc. (`field` e.g. "session.camera").
absl::StatusOr<CameraGeometry> CameraFromProto(const v1::CameraDescription& d,
                                               const std::string& field);
void CameraToProto(const CameraGeometry& g, v1::CameraDescription* out);
void CameraOutcomeToProto(const CameraOutcome& o, v1::CameraResult* out);

void ScanOutcomeToProto(const ScanOutcome& o, v1::ScanResult* out);
void DoorEventToProto(const DoorAreaEvent& d, v1::DoorAreaEvent* out);
void SessionStateToProto(const SessionState& s, v1::Session* out);

// Grids: map_service.proto's OccupancyGrid (cells as signed bytes).
void GridToProto(const datasets::OccupancyGrid& g, v1::OccupancyGrid* out);
absl::StatusOr<datasets::OccupancyGrid> GridFromProto(const v1::OccupancyGrid& g);
// map_saver PGM (P5) bytes of a grid, row 0 = top.
std::string GridToPgm(const datasets::OccupancyGrid& g);

}  // namespace signmap::slam_service
