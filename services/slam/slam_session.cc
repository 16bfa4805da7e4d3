#include "services/slam/slam_session.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/laser/scan_points.h"

namespace signmap::slam_service {
namespace {

bool Finite(const Pose2D& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad);
}

// Linear interpolation of planar poses (yaw along the shorter arc).
Pose2D Interpolate(const Pose2D& a, const Pose2D& b, double f) {
  return {a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m),
          Pose2D::NormalizeAngle(a.yaw_rad + f * Pose2D::NormalizeAngle(b.yaw_rad - a.yaw_rad))};
}

std::string FormatStamp(int64_t ns) {
  return absl::StrFormat("%d.%09d s", ns / 1'000'000'000, ns % 1'000'000'000);
}

}  // namespace

const char* TrackingStateName(TrackingState s) {
  switch (s) {
    case TrackingState::kInitializing:
      return "initializing";
    case TrackingState::kOk:
      return "ok";
    case TrackingState::kLost:
      return "lost";
  }
  return "?";
}

int LaserGeometry::num_beams() const {
  if (!(angle_increment_rad > 0)) return 0;
  return static_cast<int>(std::lround((angle_max_rad - angle_min_rad) / angle_increment_rad)) + 1;
}

absl::Status LaserGeometry::Validate() const {
  if (!std::isfinite(angle_min_rad) || std::abs(angle_min_rad) > 2 * M_PI) {
    return absl::InvalidArgumentError("laser.angle_min_rad: must be finite, in [-2π, 2π]");
  }
  if (!std::isfinite(angle_increment_rad) || angle_increment_rad <= 0) {
    return absl::InvalidArgumentError("laser.angle_increment_rad: must be > 0");
  }
  if (!std::isfinite(angle_max_rad) || angle_max_rad < angle_min_rad) {
    return absl::InvalidArgumentError("laser.angle_max_rad: must be finite and >= angle_min_rad");
  }
  const double span = angle_max_rad - angle_min_rad;
  if (span + angle_increment_rad > 2 * M_PI + 1.5 * angle_increment_rad) {
    return absl::InvalidArgumentError("laser.angle_max_rad: the beams cover more than one turn");
  }
  if (std::abs(span / angle_increment_rad - std::round(span / angle_increment_rad)) > 0.01) {
    return absl::InvalidArgumentError(
        "laser.angle_increment_rad: (angle_max_rad - angle_min_rad) is not a whole number of "
        "increments");
  }
  if (num_beams() > 100000) {
    return absl::InvalidArgumentError("laser.angle_increment_rad: more than 100000 beams");
  }
  if (!std::isfinite(range_min_m) || range_min_m < 0) {
    return absl::InvalidArgumentError("laser.range_min_m: must be finite and >= 0");
  }
  if (!std::isfinite(range_max_m) || range_max_m <= range_min_m) {
    return absl::InvalidArgumentError("laser.range_max_m: must be finite and > range_min_m");
  }
  if (!Finite(T_base_laser)) return absl::InvalidArgumentError("laser.mount: not finite");
  return absl::OkStatus();
}

absl::Status SessionOptions::Validate() const {
  if (absl::Status s = slam.Validate(); !s.ok()) return s;
  if (absl::Status s = localizer.Validate(); !s.ok()) return s;
  if (absl::Status s = tracker.Validate(); !s.ok()) return s;
  if (!(keyframe_distance_m >= 0) || !(keyframe_angle_rad >= 0)) {
    return absl::InvalidArgumentError("keyframe_distance_m / keyframe_angle_rad: must be >= 0");
  }
  if (mapping_lost_after_scans < 1) {
    return absl::InvalidArgumentError("mapping_lost_after_scans: must be >= 1");
  }
  if (!(max_odometry_extrapolation_s >= 0 && max_odometry_extrapolation_s <= 10)) {
    return absl::InvalidArgumentError("max_odometry_extrapolation_s: must be in [0, 10]");
  }
  if (max_trajectory_poses < 1) {
    return absl::InvalidArgumentError("max_trajectory_poses: must be >= 1");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<SlamSession>> SlamSession::CreateMapping(
    const SessionConfig& config, const SessionOptions& options, int64_t first_keyframe_id,
    int64_t first_map_point_id) {
  if (first_keyframe_id < 1) {
    return absl::InvalidArgumentError("first_keyframe_id: must be > 0");
  }
  if (first_map_point_id < 1) {
    return absl::InvalidArgumentError("first_map_point_id: must be > 0");
  }
  std::unique_ptr<SlamSession> s(new SlamSession(config, options));
  if (absl::Status st = s->Init(first_keyframe_id, first_map_point_id, nullptr, 0, nullptr);
      !st.ok()) {
    return st;
  }
  return s;
}

absl::StatusOr<std::unique_ptr<SlamSession>> SlamSession::CreateLocalization(
    const SessionConfig& config, const SessionOptions& options, const datasets::OccupancyGrid& map,
    int64_t map_version, const vslam::MapData* visual_map) {
  std::unique_ptr<SlamSession> s(new SlamSession(config, options));
  if (absl::Status st = s->Init(1, 1, &map, map_version, visual_map); !st.ok()) return st;
  return s;
}

absl::Status SlamSession::Init(int64_t first_keyframe_id, int64_t first_map_point_id,
                               const datasets::OccupancyGrid* map, int64_t map_version,
                               const vslam::MapData* visual_map) {
  if (absl::Status s = config_.laser.Validate(); !s.ok()) return s;
  if (absl::Status s = options_.Validate(); !s.ok()) return s;
  if (config_.camera) {
    absl::MutexLock cam_lock(&cam_mu_);
    absl::StatusOr<std::unique_ptr<CameraStream>> camera;
    if (config_.mode == SessionMode::kLocalization) {
      if (visual_map == nullptr || visual_map->keyframes.empty()) {
        return absl::FailedPreconditionError(
            absl::StrCat("session.camera: map '", config_.map_id,
                         "' has no visual keyframes with features to localize the camera in "
                         "(map it with a camera in a MAPPING session first, or leave "
                         "session.camera unset for laser-only localization)"));
      }
      camera = CameraStream::CreateLocalization(*config_.camera, options_.visual,
                                                options_.visual.vocabulary, *visual_map);
    } else {
      vslam::VisualOdometryOptions visual = options_.visual;
      visual.mapping.loop_closing.enabled = options_.camera_loop_closing;
      camera = CameraStream::Create(*config_.camera, visual, options_.visual.vocabulary,
                                    first_map_point_id);
    }
    if (!camera.ok()) return camera.status();
    camera_ = *std::move(camera);
    absl::MutexLock lock(&mu_);
    UpdateCameraSnapshot();  // a loaded visual map is counted from the start
  }
  absl::MutexLock lock(&mu_);
  absl::StatusOr<laser::CorridorTracker> tracker = laser::CorridorTracker::Create(options_.tracker);
  if (!tracker.ok()) return tracker.status();
  tracker_.emplace(*std::move(tracker));
  next_keyframe_id_ = first_keyframe_id;
  if (config_.mode == SessionMode::kMapping) {
    laser::LaserSlam2DOptions o = options_.slam;
    o.T_base_laser = config_.laser.T_base_laser;
    absl::StatusOr<std::unique_ptr<laser::LaserSlam2D>> slam = laser::LaserSlam2D::Create(o);
    if (!slam.ok()) return slam.status();
    slam_ = *std::move(slam);
    return absl::OkStatus();
  }
  if (map == nullptr) return absl::InvalidArgumentError("map: required for LOCALIZATION");
  laser::LaserLocalizerOptions o = options_.localizer;
  o.T_base_laser = config_.laser.T_base_laser;
  absl::StatusOr<std::unique_ptr<laser::LaserLocalizer>> loc =
      laser::LaserLocalizer::Create(*map, config_.initial_T_map_base, o);
  if (!loc.ok()) return loc.status();
  localizer_ = *std::move(loc);
  fixed_map_ = *map;
  grid_version_ = map_version;
  return absl::OkStatus();
}

double SlamSession::RelativeS(int64_t stamp_ns) const {
  return static_cast<double>(stamp_ns - t0_ns_.value_or(stamp_ns)) * 1e-9;
}

absl::Status SlamSession::AddOdometry(const OdometryInput& o) {
  absl::MutexLock lock(&mu_);
  absl::Status status;
  if (!Finite(o.T_odom_base)) {
    status = absl::InvalidArgumentError("odometry.pose: not finite");
  } else if (o.has_twist &&
             !(std::isfinite(o.vx_m_s) && std::isfinite(o.vy_m_s) && std::isfinite(o.wz_rad_s))) {
    status = absl::InvalidArgumentError("odometry.twist: not finite");
  } else if (has_odometry_ && o.stamp_ns <= last_odometry_ns_) {
    status = absl::InvalidArgumentError(
        absl::StrCat("odometry.stamp: ", FormatStamp(o.stamp_ns),
                     o.stamp_ns == last_odometry_ns_ ? " duplicates" : " is before",
                     " the previous reading's ", FormatStamp(last_odometry_ns_)));
  }
  if (!status.ok()) {
    ++rejected_count_;
    return status;
  }
  if (!t0_ns_) t0_ns_ = o.stamp_ns;
  odometry_.push_back(o);
  has_odometry_ = true;
  last_odometry_ns_ = o.stamp_ns;
  // Keep the readings a later scan or camera frame may still need: each must
  // be newer than the last accepted one of its kind, so one reading at or
  // before the older of the two suffices.
  int64_t keep_from = trajectory_.empty() ? INT64_MIN : trajectory_.back().stamp_ns;
  if (config_.camera) keep_from = std::min(keep_from, last_camera_stamp_ns_.value_or(INT64_MIN));
  while (odometry_.size() > 2 && odometry_[1].stamp_ns <= keep_from) odometry_.pop_front();
  return absl::OkStatus();
}

absl::StatusOr<Pose2D> SlamSession::OdometryAt(int64_t t, const std::string& field) const {
  if (odometry_.empty()) {
    return absl::FailedPreconditionError(absl::StrCat(field, ": no odometry received yet"));
  }
  if (t < odometry_.front().stamp_ns) {
    return absl::FailedPreconditionError(absl::StrCat(field, ": ", FormatStamp(t),
                                                      " is before the oldest odometry reading ",
                                                      FormatStamp(odometry_.front().stamp_ns)));
  }
  for (size_t i = 1; i < odometry_.size(); ++i) {
    if (odometry_[i].stamp_ns >= t) {
      const OdometryInput& a = odometry_[i - 1];
      const OdometryInput& b = odometry_[i];
      const double f = static_cast<double>(t - a.stamp_ns) / (b.stamp_ns - a.stamp_ns);
      return Interpolate(a.T_odom_base, b.T_odom_base, f);
    }
  }
  const OdometryInput& last = odometry_.back();
  const double dt = static_cast<double>(t - last.stamp_ns) * 1e-9;
  if (dt > options_.max_odometry_extrapolation_s) {
    return absl::FailedPreconditionError(
        absl::StrFormat("%s: %.3f s after the last odometry reading (at most %.3f s)", field, dt,
                        options_.max_odometry_extrapolation_s));
  }
  if (!last.has_twist || dt == 0) return last.T_odom_base;
  return last.T_odom_base * Pose2D{last.vx_m_s * dt, last.vy_m_s * dt, last.wz_rad_s * dt};
}

absl::Status SlamSession::CheckScan(const ScanInput& scan) const {
  const int n = config_.laser.num_beams();
  if (static_cast<int>(scan.ranges_m.size()) != n) {
    return absl::InvalidArgumentError(absl::StrCat("scan.ranges_m: ", scan.ranges_m.size(),
                                                   " beams, the session's laser has ", n));
  }
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const float r = scan.ranges_m[i];
    if (std::isnan(r))
      return absl::InvalidArgumentError(absl::StrCat("scan.ranges_m[", i, "]: NaN"));
    if (r < 0 && std::isfinite(r)) {
      return absl::InvalidArgumentError(absl::StrCat("scan.ranges_m[", i, "]: negative (", r, ")"));
    }
  }
  if (!scan.intensities.empty()) {
    if (scan.intensities.size() != scan.ranges_m.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("scan.intensities: ", scan.intensities.size(), " values for ", n, " beams"));
    }
    for (size_t i = 0; i < scan.intensities.size(); ++i) {
      if (!std::isfinite(scan.intensities[i])) {
        return absl::InvalidArgumentError(absl::StrCat("scan.intensities[", i, "]: not finite"));
      }
    }
  }
  if (!trajectory_.empty() && scan.stamp_ns <= trajectory_.back().stamp_ns) {
    return absl::InvalidArgumentError(
        absl::StrCat("scan.stamp: ", FormatStamp(scan.stamp_ns),
                     scan.stamp_ns == trajectory_.back().stamp_ns ? " duplicates" : " is before",
                     " the previous scan's ", FormatStamp(trajectory_.back().stamp_ns)));
  }
  if (static_cast<int64_t>(trajectory_.size()) >= options_.max_trajectory_poses) {
    return absl::ResourceExhaustedError(
        absl::StrCat("scan: the session holds ", trajectory_.size(),
                     " poses (the most allowed); end it and start a new session"));
  }
  return absl::OkStatus();
}

absl::StatusOr<ScanOutcome> SlamSession::AddScan(const ScanInput& in) {
  absl::MutexLock lock(&mu_);
  absl::Status status = CheckScan(in);
  absl::StatusOr<Pose2D> T_odom_base = Pose2D{};
  if (status.ok()) {
    T_odom_base = OdometryAt(in.stamp_ns);
    status = T_odom_base.status();
  }
  LaserScan scan;
  if (status.ok()) {
    const LaserGeometry& g = config_.laser;
    scan.stamp_s = RelativeS(in.stamp_ns);
    scan.angle_min_rad = g.angle_min_rad;
    scan.angle_increment_rad = g.angle_increment_rad;
    scan.angle_max_rad = g.angle_min_rad + (g.num_beams() - 1) * g.angle_increment_rad;
    scan.range_min_m = g.range_min_m;
    scan.range_max_m = g.range_max_m;
    scan.ranges_m = in.ranges_m;
    scan.intensities = in.intensities;
    status = laser::ValidateScan(scan);
  }
  if (!status.ok()) {
    ++rejected_count_;
    return status;
  }

  ScanOutcome out;
  out.stamp_ns = in.stamp_ns;
  const bool mapping = config_.mode == SessionMode::kMapping;
  const bool first = trajectory_.empty();
  std::optional<laser::ScanMatchResult> match;
  if (mapping) {
    absl::StatusOr<laser::SlamUpdate> u = slam_->AddScan(scan, *T_odom_base);
    if (!u.ok()) {
      ++rejected_count_;
      return u.status();
    }
    out.T_map_base = u->T_map_base;
    out.T_map_odom = slam_->T_map_odom();
    out.matched = u->matched;
    out.inserted = u->inserted;
    match = u->match;
  } else {
    absl::StatusOr<laser::LocalizationUpdate> u = localizer_->AddScan(scan, *T_odom_base);
    if (!u.ok()) {
      ++rejected_count_;
      return u.status();
    }
    out.T_map_base = u->T_map_base;
    out.T_map_odom = localizer_->T_map_odom();
    out.matched = u->matched;
    match = u->match;
  }
  if (match) {
    out.match_score = match->score;
    out.covariance = match->covariance;
  }

  // Tracking state.
  consecutive_unmatched_ = out.matched ? 0 : consecutive_unmatched_ + 1;
  ever_matched_ |= out.matched;
  const int lost_after =
      mapping ? options_.mapping_lost_after_scans : options_.localizer.lost_after_scans;
  if (mapping && first) {
    state_ = TrackingState::kInitializing;
    reason_ = "first scan: the map starts here";
  } else if (out.matched) {
    state_ = TrackingState::kOk;
    reason_.clear();
  } else if (consecutive_unmatched_ >= lost_after) {
    state_ = TrackingState::kLost;
    reason_ = absl::StrFormat(
        "%d consecutive scans did not match the map (last score %.2f < %.2f)",
        consecutive_unmatched_, out.match_score,
        mapping ? options_.slam.min_match_score : options_.localizer.min_match_score);
  } else if (!ever_matched_) {
    state_ = TrackingState::kInitializing;
    reason_ = "no scan has matched the map yet";
  }
  out.state = state_;
  out.reason = reason_;
  if (out.matched) ++matched_count_;

  // Keyframes (MAPPING).
  TrajectoryEntry entry{in.stamp_ns, out.T_map_base, out.match_score, out.matched, 0};
  if (mapping) {
    bool key = keyframe_index_.empty();
    if (!key) {
      const Pose2D& k = trajectory_[keyframe_index_.back()].T_map_base;
      key = std::hypot(out.T_map_base.x_m - k.x_m, out.T_map_base.y_m - k.y_m) >=
                options_.keyframe_distance_m ||
            std::abs(Pose2D::NormalizeAngle(out.T_map_base.yaw_rad - k.yaw_rad)) >=
                options_.keyframe_angle_rad;
    }
    if (key) {
      entry.keyframe_id = next_keyframe_id_++;
      keyframe_index_.push_back(static_cast<int64_t>(trajectory_.size()));
      out.keyframe = true;
    }
  }
  trajectory_.push_back(entry);

  // Corridor features and door events, in the map frame.
  absl::StatusOr<laser::CorridorTrackerUpdate> tu =
      tracker_->Update(scan, out.T_map_base * config_.laser.T_base_laser);
  if (tu.ok()) {
    out.features_ok = true;
    out.features = std::move(tu->features);
    out.door_events = ToEvents(tu->events);
  }
  return out;
}

std::vector<DoorAreaEvent> SlamSession::ToEvents(const std::vector<laser::DoorEvent>& events) {
  std::vector<DoorAreaEvent> out;
  for (const laser::DoorEvent& e : events) {
    out.push_back({e, t0_ns_.value_or(0) + static_cast<int64_t>(std::llround(e.stamp_s * 1e9))});
  }
  door_event_count_ += static_cast<int64_t>(out.size());
  return out;
}

std::vector<DoorAreaEvent> SlamSession::FlushDoors() {
  absl::MutexLock lock(&mu_);
  return ToEvents(tracker_->Flush());
}

void SlamSession::CountRejected() {
  absl::MutexLock lock(&mu_);
  ++rejected_count_;
}

SessionState SlamSession::State() const {
  absl::MutexLock lock(&mu_);
  SessionState s;
  s.config = config_;
  s.state = state_;
  s.reason = reason_;
  s.has_pose = !trajectory_.empty();
  if (s.has_pose) {
    s.T_map_base = trajectory_.back().T_map_base;
    s.last_scan_stamp_ns = trajectory_.back().stamp_ns;
  }
  s.scan_count = static_cast<int64_t>(trajectory_.size());
  s.matched_count = matched_count_;
  s.rejected_count = rejected_count_;
  s.door_event_count = door_event_count_;
  s.keyframe_count = static_cast<int64_t>(keyframe_index_.size());
  s.stored_keyframe_count = stored_keyframes_end_;
  s.grid_version = grid_version_;
  s.streaming = streaming_;
  s.camera_frame_count = camera_frame_count_;
  s.camera_tracked_count = camera_snapshot_.tracked;
  s.camera_state = camera_snapshot_.state;
  s.camera_reason = camera_snapshot_.reason;
  s.T_map_camera = camera_snapshot_.T_map_camera;
  s.visual_keyframe_count = camera_snapshot_.keyframes;
  s.map_point_count = camera_snapshot_.points;
  s.stored_visual_keyframe_count = camera_snapshot_.stored_keyframes;
  s.stored_map_point_count = camera_snapshot_.stored_points;
  s.loop_closure_count = camera_snapshot_.loop_closures;
  return s;
}

std::vector<TrajectoryEntry> SlamSession::Trajectory(int64_t start, int64_t max,
                                                     bool keyframes_only, int64_t* next) const {
  absl::MutexLock lock(&mu_);
  std::vector<TrajectoryEntry> out;
  const int64_t total =
      static_cast<int64_t>(keyframes_only ? keyframe_index_.size() : trajectory_.size());
  int64_t i = std::max<int64_t>(start, 0);
  for (; i < total && static_cast<int64_t>(out.size()) < max; ++i) {
    out.push_back(trajectory_[keyframes_only ? keyframe_index_[i] : i]);
  }
  *next = i < total ? i : -1;
  return out;
}

datasets::OccupancyGrid SlamSession::Grid() const {
  absl::MutexLock lock(&mu_);
  if (config_.mode == SessionMode::kLocalization) return fixed_map_;
  if (trajectory_.empty()) return {};
  return slam_->map().ToOccupancyGrid();
}

int64_t SlamSession::ScansSinceStored() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int64_t>(trajectory_.size()) - stored_scan_count_;
}

PendingResults SlamSession::Pending() const {
  absl::MutexLock lock(&mu_);
  PendingResults p;
  if (config_.mode != SessionMode::kMapping) return p;
  if (!trajectory_.empty()) p.grid = slam_->map().ToOccupancyGrid();
  for (size_t k = stored_keyframes_end_; k < keyframe_index_.size(); ++k) {
    p.keyframes.push_back(trajectory_[keyframe_index_[k]]);
  }
  p.keyframes_end = static_cast<int64_t>(keyframe_index_.size());
  return p;
}

void SlamSession::MarkStored(int64_t grid_version, int64_t keyframes_end) {
  absl::MutexLock lock(&mu_);
  if (grid_version > 0) grid_version_ = grid_version;
  stored_keyframes_end_ = std::max(stored_keyframes_end_, keyframes_end);
  stored_scan_count_ = static_cast<int64_t>(trajectory_.size());
}

bool SlamSession::AttachStream(std::function<void()> cancel) {
  absl::MutexLock lock(&mu_);
  if (streaming_) return false;
  streaming_ = true;
  cancel_stream_ = std::move(cancel);
  return true;
}

void SlamSession::DetachStream() {
  absl::MutexLock lock(&mu_);
  streaming_ = false;
  cancel_stream_ = nullptr;
}

void SlamSession::CancelStream() {
  absl::MutexLock lock(&mu_);
  if (cancel_stream_) cancel_stream_();
}

}  // namespace signmap::slam_service
