#include "services/slam/conversions.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "libs/laser/occupancy_grid_mapper.h"

namespace signmap::slam_service {

absl::StatusOr<int64_t> StampFromProto(const google::protobuf::Timestamp& t, bool present,
                                       const std::string& field) {
  if (!present) return absl::InvalidArgumentError(absl::StrCat(field, ": required"));
  // RFC 3339 range (0001-01-01 .. 9999-12-31) is wider than int64 ns
  // (1677 .. 2262): keep the part int64 nanoseconds can hold.
  constexpr int64_t kMaxSeconds = std::numeric_limits<int64_t>::max() / 1'000'000'000 - 1;
  if (t.nanos() < 0 || t.nanos() >= 1'000'000'000) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".nanos: must be in [0, 1e9)"));
  }
  if (t.seconds() < 0 || t.seconds() > kMaxSeconds) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".seconds: must be in [0, ", kMaxSeconds, "]"));
  }
  return t.seconds() * 1'000'000'000 + t.nanos();
}

google::protobuf::Timestamp StampToProto(int64_t ns) {
  google::protobuf::Timestamp t;
  t.set_seconds(ns / 1'000'000'000);
  t.set_nanos(static_cast<int32_t>(ns % 1'000'000'000));
  return t;
}

Pose2D PoseFromProto(const v1::Pose2& p) { return {p.x_m(), p.y_m(), p.yaw_rad()}; }

void PoseToProto(const Pose2D& p, v1::Pose2* out) {
  out->set_x_m(p.x_m);
  out->set_y_m(p.y_m);
  out->set_yaw_rad(p.yaw_rad);
}

LaserGeometry LaserFromProto(const v1::LaserDescription& d) {
  LaserGeometry g;
  g.angle_min_rad = d.angle_min_rad();
  g.angle_max_rad = d.angle_max_rad();
  g.angle_increment_rad = d.angle_increment_rad();
  g.range_min_m = d.range_min_m();
  g.range_max_m = d.range_max_m();
  g.T_base_laser = PoseFromProto(d.mount());
  return g;
}

void LaserToProto(const LaserGeometry& g, v1::LaserDescription* out) {
  out->set_angle_min_rad(g.angle_min_rad);
  out->set_angle_max_rad(g.angle_max_rad);
  out->set_angle_increment_rad(g.angle_increment_rad);
  out->set_range_min_m(g.range_min_m);
  out->set_range_max_m(g.range_max_m);
  PoseToProto(g.T_base_laser, out->mutable_mount());
}

absl::StatusOr<OdometryInput> OdometryFromProto(const v1::Odometry& o) {
  OdometryInput in;
  absl::StatusOr<int64_t> stamp = StampFromProto(o.stamp(), o.has_stamp(), "odometry.stamp");
  if (!stamp.ok()) return stamp.status();
  in.stamp_ns = *stamp;
  if (!o.has_pose()) return absl::InvalidArgumentError("odometry.pose: required");
  in.T_odom_base = PoseFromProto(o.pose());
  in.has_twist = o.has_twist();
  in.vx_m_s = o.twist().linear_x_m_s();
  in.vy_m_s = o.twist().linear_y_m_s();
  in.wz_rad_s = o.twist().angular_z_rad_s();
  return in;
}

absl::StatusOr<ScanInput> ScanFromProto(const v1::LaserScan& s) {
  ScanInput in;
  absl::StatusOr<int64_t> stamp = StampFromProto(s.stamp(), s.has_stamp(), "scan.stamp");
  if (!stamp.ok()) return stamp.status();
  in.stamp_ns = *stamp;
  in.ranges_m.assign(s.ranges_m().begin(), s.ranges_m().end());
  in.intensities.assign(s.intensities().begin(), s.intensities().end());
  return in;
}

namespace {

v1::TrackingState StateToProto(TrackingState s) {
  switch (s) {
    case TrackingState::kInitializing:
      return v1::TRACKING_STATE_INITIALIZING;
    case TrackingState::kOk:
      return v1::TRACKING_STATE_OK;
    case TrackingState::kLost:
      return v1::TRACKING_STATE_LOST;
  }
  return v1::TRACKING_STATE_UNSPECIFIED;
}

v1::PlaceType PlaceToProto(laser::PlaceClass c) {
  switch (c) {
    case laser::PlaceClass::kCorridorMiddle:
      return v1::PLACE_TYPE_CORRIDOR;
    case laser::PlaceClass::kDoorArea:
      return v1::PLACE_TYPE_DOOR_AREA;
    case laser::PlaceClass::kCorridorEnd:
      return v1::PLACE_TYPE_CORRIDOR_END;
    case laser::PlaceClass::kJunction:
      return v1::PLACE_TYPE_JUNCTION;
    case laser::PlaceClass::kOpenArea:
      return v1::PLACE_TYPE_OPEN_AREA;
    case laser::PlaceClass::kUnknown:
      break;
  }
  return v1::PLACE_TYPE_UNSPECIFIED;
}

v1::TrackingState CameraStateToProto(CameraState s) {
  switch (s) {
    case CameraState::kInitializing:
      return v1::TRACKING_STATE_INITIALIZING;
    case CameraState::kOk:
      return v1::TRACKING_STATE_OK;
    case CameraState::kLost:
      return v1::TRACKING_STATE_LOST;
  }
  return v1::TRACKING_STATE_UNSPECIFIED;
}

v1::VisualKeyframeReason KeyframeReasonToProto(const VisualKeyframeCreated& k) {
  if (k.initialization) return v1::VISUAL_KEYFRAME_REASON_INITIALIZATION;
  switch (k.reason) {
    case vslam::KeyframeReason::kMaxFrames:
      return v1::VISUAL_KEYFRAME_REASON_MAX_FRAMES;
    case vslam::KeyframeReason::kTrackedRatio:
      return v1::VISUAL_KEYFRAME_REASON_TRACKED_RATIO;
    case vslam::KeyframeReason::kRotation:
      return v1::VISUAL_KEYFRAME_REASON_ROTATION;
    case vslam::KeyframeReason::kNone:
      break;
  }
  return v1::VISUAL_KEYFRAME_REASON_UNSPECIFIED;
}

}  // namespace

absl::StatusOr<Eigen::Isometry3d> Pose3FromProto(const v1::Pose3& p, const std::string& field) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const v1::Point3& t = p.position();
  if (!std::isfinite(t.x_m()) || !std::isfinite(t.y_m()) || !std::isfinite(t.z_m())) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".position: not finite"));
  }
  T.translation() << t.x_m(), t.y_m(), t.z_m();
  if (p.has_orientation()) {
    const v1::Quaternion& q = p.orientation();
    Eigen::Quaterniond e(q.w(), q.x(), q.y(), q.z());
    if (!e.coeffs().allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".orientation: not finite"));
    }
    if (e.norm() < 1e-9) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".orientation: all zeros (not a rotation)"));
    }
    T.linear() = e.normalized().toRotationMatrix();
  }
  return T;
}

void Pose3ToProto(const Eigen::Isometry3d& T, v1::Pose3* out) {
  out->mutable_position()->set_x_m(T.translation().x());
  out->mutable_position()->set_y_m(T.translation().y());
  out->mutable_position()->set_z_m(T.translation().z());
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // one sign, w >= 0
  out->mutable_orientation()->set_w(q.w());
  out->mutable_orientation()->set_x(q.x());
  out->mutable_orientation()->set_y(q.y());
  out->mutable_orientation()->set_z(q.z());
}

absl::StatusOr<CameraGeometry> CameraFromProto(const v1::CameraDescription& d,
                                               const std::string& field) {
  CameraGeometry g;
  constexpr uint32_t kMaxSide = 8192;  // keeps the int conversion exact
  g.intrinsics.width_px = static_cast<int>(std::min(d.width_px(), kMaxSide + 1));
  g.intrinsics.height_px = static_cast<int>(std::min(d.height_px(), kMaxSide + 1));
  g.intrinsics.fx = d.fx_px();
  g.intrinsics.fy = d.fy_px();
  g.intrinsics.cx = d.cx_px();
  g.intrinsics.cy = d.cy_px();
  if (d.distortion_size() != 0 && d.distortion_size() != 5) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ".distortion: ", d.distortion_size(), " values (empty or k1, k2, p1, p2, k3)"));
  }
  if (d.distortion_size() == 5) {
    g.intrinsics.k1 = d.distortion(0);
    g.intrinsics.k2 = d.distortion(1);
    g.intrinsics.p1 = d.distortion(2);
    g.intrinsics.p2 = d.distortion(3);
    g.intrinsics.k3 = d.distortion(4);
  }
  if (!d.has_mount()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".mount: required (T_base_camera of the optical frame)"));
  }
  absl::StatusOr<Eigen::Isometry3d> mount = Pose3FromProto(d.mount(), field + ".mount");
  if (!mount.ok()) return mount.status();
  g.T_base_camera = *mount;
  if (absl::Status s = g.Validate(); !s.ok()) {
    // Validate names "camera.<field>"; put the request's path in front.
    std::string message(s.message());
    if (message.rfind("camera.", 0) == 0) message = message.substr(7);
    return absl::InvalidArgumentError(absl::StrCat(field, ".", message));
  }
  return g;
}

void CameraToProto(const CameraGeometry& g, v1::CameraDescription* out) {
  const CameraIntrinsics& k = g.intrinsics;
  out->set_width_px(static_cast<uint32_t>(k.width_px));
  out->set_height_px(static_cast<uint32_t>(k.height_px));
  out->set_fx_px(k.fx);
  out->set_fy_px(k.fy);
  out->set_cx_px(k.cx);
  out->set_cy_px(k.cy);
  if (k.HasDistortion()) {
    for (double v : {k.k1, k.k2, k.p1, k.p2, k.k3}) out->add_distortion(v);
  }
  Pose3ToProto(g.T_base_camera, out->mutable_mount());
}

void CameraOutcomeToProto(const CameraOutcome& o, v1::CameraResult* out) {
  *out->mutable_stamp() = StampToProto(o.stamp_ns);
  out->mutable_tracking_status()->set_state(CameraStateToProto(o.state));
  out->mutable_tracking_status()->set_reason(o.reason);
  Pose3ToProto(o.T_map_camera, out->mutable_camera_pose());
  Pose3ToProto(o.T_map_base, out->mutable_base_pose());
  out->set_pose_from_odometry(o.pose_from_odometry);
  for (const VisualKeyframeCreated& k : o.keyframes) {
    v1::VisualKeyframeEvent* e = out->add_keyframe_events();
    e->set_keyframe_id(k.keyframe_id);
    e->set_reason(KeyframeReasonToProto(k));
  }
  out->set_feature_count(o.feature_count);
  out->set_tracked_point_count(o.tracked_point_count);
  out->set_map_point_count(o.map_point_count);
  out->set_keyframe_count(o.keyframe_count);
  out->set_relocalized_keyframe_id(o.relocalized_keyframe_id);
  if (o.loop_closure) {
    const LoopClosure& c = *o.loop_closure;
    v1::LoopClosureEvent* e = out->mutable_loop_closure();
    e->set_keyframe_id(c.keyframe_id);
    e->set_loop_keyframe_id(c.loop_keyframe_id);
    *e->mutable_stamp() = StampToProto(c.stamp_ns);
    *e->mutable_loop_keyframe_stamp() = StampToProto(c.loop_keyframe_stamp_ns);
    Pose3ToProto(c.correction, e->mutable_correction());
    e->set_correction_m(c.correction_m);
    e->set_correction_deg(c.correction_deg);
    e->set_inlier_count(c.inliers);
    e->set_bow_score(c.bow_score);
    e->set_fused_point_count(c.fused_points);
    e->set_corrected_keyframe_count(c.graph_keyframes);
  }
}

void ScanOutcomeToProto(const ScanOutcome& o, v1::ScanResult* out) {
  *out->mutable_stamp() = StampToProto(o.stamp_ns);
  out->mutable_tracking_status()->set_state(StateToProto(o.state));
  out->mutable_tracking_status()->set_reason(o.reason);
  PoseToProto(o.T_map_base, out->mutable_pose());
  PoseToProto(o.T_map_odom, out->mutable_map_to_odom());
  out->set_match_score(o.match_score);
  out->set_matched(o.matched);
  if (o.covariance) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) out->mutable_covariance()->add_values((*o.covariance)(r, c));
    }
  }
  out->set_inserted(o.inserted);
  out->set_keyframe(o.keyframe);
  if (o.features_ok) {
    v1::CorridorObservation* c = out->mutable_corridor();
    c->set_place_type(PlaceToProto(o.features.place));
    c->set_has_corridor(o.features.has_corridor);
    if (o.features.has_corridor) {
      c->set_corridor_width_m(o.features.width_m);
      c->set_lateral_offset_m(o.features.lateral_offset_m);
      c->set_heading_rad(o.features.heading_rad);
    }
  }
  for (const DoorAreaEvent& d : o.door_events) DoorEventToProto(d, out->add_door_events());
}

void DoorEventToProto(const DoorAreaEvent& d, v1::DoorAreaEvent* e) {
  {
    e->set_side(d.event.side == laser::Side::kLeft ? v1::DOOR_SIDE_LEFT : v1::DOOR_SIDE_RIGHT);
    e->mutable_center()->set_x_m(d.event.center_odom.x());
    e->mutable_center()->set_y_m(d.event.center_odom.y());
    e->set_width_m(d.event.width_m);
    e->set_depth_m(d.event.depth_m);
    e->set_open(d.event.open);
    e->set_along_m(d.event.along_m);
    *e->mutable_stamp() = StampToProto(d.stamp_ns);
    e->set_observation_count(d.event.num_observations);
  }
}

void SessionStateToProto(const SessionState& s, v1::Session* out) {
  out->set_name(absl::StrCat("sessions/", s.config.session_id));
  out->set_robot_id(s.config.robot_id);
  out->set_mode(s.config.mode == SessionMode::kMapping ? v1::SESSION_MODE_MAPPING
                                                       : v1::SESSION_MODE_LOCALIZATION);
  LaserToProto(s.config.laser, out->mutable_laser());
  out->set_map(absl::StrCat("maps/", s.config.map_id));
  if (s.config.mode == SessionMode::kLocalization) {
    PoseToProto(s.config.initial_T_map_base, out->mutable_initial_pose());
  }
  *out->mutable_create_time() = StampToProto(s.config.create_time_ns);
  out->mutable_tracking_status()->set_state(StateToProto(s.state));
  out->mutable_tracking_status()->set_reason(s.reason);
  if (s.has_pose) {
    PoseToProto(s.T_map_base, out->mutable_pose());
    *out->mutable_last_scan_stamp() = StampToProto(s.last_scan_stamp_ns);
  }
  out->set_scan_count(s.scan_count);
  out->set_matched_scan_count(s.matched_count);
  out->set_rejected_count(s.rejected_count);
  out->set_door_event_count(s.door_event_count);
  out->set_keyframe_count(s.keyframe_count);
  out->set_stored_keyframe_count(s.stored_keyframe_count);
  out->set_grid_version(s.grid_version);
  out->set_streaming(s.streaming);
  if (s.config.camera) {
    CameraToProto(*s.config.camera, out->mutable_camera());
    out->mutable_camera()->set_camera_id(s.config.camera_id);
    out->set_camera_frame_count(s.camera_frame_count);
    out->set_camera_tracked_frame_count(s.camera_tracked_count);
    out->mutable_camera_tracking_status()->set_state(CameraStateToProto(s.camera_state));
    out->mutable_camera_tracking_status()->set_reason(s.camera_reason);
    if (s.T_map_camera) Pose3ToProto(*s.T_map_camera, out->mutable_camera_pose());
    out->set_visual_keyframe_count(s.visual_keyframe_count);
    out->set_map_point_count(s.map_point_count);
    out->set_stored_visual_keyframe_count(s.stored_visual_keyframe_count);
    out->set_stored_map_point_count(s.stored_map_point_count);
    out->set_loop_closure_count(s.loop_closure_count);
  }
}

void GridToProto(const datasets::OccupancyGrid& g, v1::OccupancyGrid* out) {
  out->set_width(g.width);
  out->set_height(g.height);
  out->set_resolution_m(g.resolution_m);
  PoseToProto(g.origin, out->mutable_origin());
  out->set_cells(std::string(reinterpret_cast<const char*>(g.cells.data()), g.cells.size()));
}

absl::StatusOr<datasets::OccupancyGrid> GridFromProto(const v1::OccupancyGrid& p) {
  datasets::OccupancyGrid g;
  g.width = p.width();
  g.height = p.height();
  g.resolution_m = p.resolution_m();
  g.origin = PoseFromProto(p.origin());
  if (g.width <= 0 || g.height <= 0 ||
      p.cells().size() != static_cast<size_t>(g.width) * static_cast<size_t>(g.height)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "grid.cells: ", p.cells().size(), " bytes for a ", g.width, " x ", g.height, " grid"));
  }
  g.cells.resize(p.cells().size());
  for (size_t i = 0; i < g.cells.size(); ++i) {
    const int8_t v = static_cast<int8_t>(p.cells()[i]);
    if (v < -1 || v > 100) {
      return absl::InvalidArgumentError(
          absl::StrCat("grid.cells[", i, "]: ", int{v}, " (must be -1 or 0..100)"));
    }
    g.cells[i] = v;
  }
  return g;
}

std::string GridToPgm(const datasets::OccupancyGrid& g) {
  if (g.width <= 0 || g.height <= 0) return "";
  const cv::Mat image = laser::RenderOccupancyGrid(g);
  std::string out = absl::StrCat("P5\n", image.cols, " ", image.rows, "\n255\n");
  for (int r = 0; r < image.rows; ++r) {
    out.append(reinterpret_cast<const char*>(image.ptr<uint8_t>(r)), image.cols);
  }
  return out;
}

}  // namespace signmap::slam_service
