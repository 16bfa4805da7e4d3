#include "services/slam/camera_stream.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "libs/bow/keyframe_database.h"
#include "libs/vslam/frame.h"

namespace signmap::slam_service {
namespace {

Eigen::Isometry3d PlanarIso(const Pose2D& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << p.x_m, p.y_m, 0.0;
  return T;
}

bool FiniteIso(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }

}  // namespace

const char* CameraStateName(CameraState s) {
  switch (s) {
    case CameraState::kInitializing:
      return "initializing";
    case CameraState::kOk:
      return "ok";
    case CameraState::kLost:
      return "lost";
  }
  return "?";
}

absl::Status CameraGeometry::Validate() const {
  const CameraIntrinsics& k = intrinsics;
  if (k.width_px < 64 || k.width_px > 8192) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera.width_px: ", k.width_px, " is outside [64, 8192]"));
  }
  if (k.height_px < 64 || k.height_px > 8192) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera.height_px: ", k.height_px, " is outside [64, 8192]"));
  }
  if (!std::isfinite(k.fx) || k.fx <= 0) {
    return absl::InvalidArgumentError("camera.fx_px: must be finite and > 0 (0 = uncalibrated)");
  }
  if (!std::isfinite(k.fy) || k.fy <= 0) {
    return absl::InvalidArgumentError("camera.fy_px: must be finite and > 0 (0 = uncalibrated)");
  }
  if (!std::isfinite(k.cx)) return absl::InvalidArgumentError("camera.cx_px: not finite");
  if (!std::isfinite(k.cy)) return absl::InvalidArgumentError("camera.cy_px: not finite");
  for (double d : {k.k1, k.k2, k.p1, k.p2, k.k3}) {
    if (!std::isfinite(d)) return absl::InvalidArgumentError("camera.distortion: not finite");
  }
  if (!FiniteIso(T_base_camera)) return absl::InvalidArgumentError("camera.mount: not finite");
  const Eigen::Matrix3d R = T_base_camera.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      std::abs(R.determinant() - 1.0) > 1e-6) {
    return absl::InvalidArgumentError("camera.mount.orientation: not a rotation");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<CameraStream>> CameraStream::Create(
    const CameraGeometry& camera, vslam::VisualOdometryOptions options,
    std::shared_ptr<const bow::Vocabulary> vocabulary, int64_t first_map_point_id) {
  if (absl::Status s = camera.Validate(); !s.ok()) return s;
  if (first_map_point_id < 1) {
    return absl::InvalidArgumentError("first_map_point_id: must be > 0");
  }
  options.intrinsics = camera.intrinsics;
  options.T_base_camera = camera.T_base_camera;
  // Loop detection queries the keyframe database: no vocabulary, no loops.
  options.mapping.loop_closing.enabled &= vocabulary != nullptr;
  options.vocabulary = std::move(vocabulary);
  options.vocabulary_path.clear();
  options.localization_only = false;
  std::unique_ptr<CameraStream> s(new CameraStream());
  s->camera_ = camera;
  s->trajectory_ = KeyframeAnchoredTrajectory(camera.T_base_camera);
  s->loop_closing_enabled_ = options.mapping.loop_closing.enabled;
  s->next_point_id_ = first_map_point_id;
  absl::StatusOr<vslam::PinholeCamera> pinhole = vslam::PinholeCamera::Create(camera.intrinsics);
  if (!pinhole.ok()) return pinhole.status();
  s->pinhole_ = *pinhole;
  absl::StatusOr<std::unique_ptr<vision::OrbExtractor>> extractor =
      vision::CreateOrbExtractor(options.orb);
  if (!extractor.ok()) return extractor.status();
  s->query_extractor_ = *std::move(extractor);
  absl::StatusOr<std::unique_ptr<vslam::VisualOdometry>> vo =
      vslam::VisualOdometry::Create(options);
  if (!vo.ok()) return vo.status();
  s->vo_ = *std::move(vo);
  return s;
}

absl::StatusOr<std::unique_ptr<CameraStream>> CameraStream::CreateLocalization(
    const CameraGeometry& camera, vslam::VisualOdometryOptions options,
    std::shared_ptr<const bow::Vocabulary> vocabulary, const vslam::MapData& stored) {
  if (absl::Status s = camera.Validate(); !s.ok()) return s;
  if (vocabulary == nullptr) {
    return absl::FailedPreconditionError(
        "session.camera: localization on a visual map needs the server's BoW vocabulary "
        "(start it with --vocabulary_path)");
  }
  if (stored.keyframes.empty()) {
    return absl::FailedPreconditionError("session.camera: the stored visual map has no keyframes");
  }
  absl::StatusOr<vslam::PinholeCamera> pinhole = vslam::PinholeCamera::Create(camera.intrinsics);
  if (!pinhole.ok()) return pinhole.status();
  absl::StatusOr<std::unique_ptr<vslam::Map>> map = vslam::BuildMap(*pinhole, stored);
  if (!map.ok()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "session.camera: the stored visual map is unusable: ", map.status().message()));
  }
  options.intrinsics = camera.intrinsics;
  options.T_base_camera = camera.T_base_camera;
  options.vocabulary = std::move(vocabulary);
  options.vocabulary_path.clear();
  options.localization_only = true;
  // The stored map must not change (localization-only mode makes no
  // keyframes, so no loop would be checked anyway).
  options.mapping.loop_closing.enabled = false;
  std::unique_ptr<CameraStream> s(new CameraStream());
  s->camera_ = camera;
  s->trajectory_ = KeyframeAnchoredTrajectory(camera.T_base_camera);
  s->pinhole_ = *pinhole;
  s->localization_ = true;
  s->T_map_vmap_ = Eigen::Isometry3d::Identity();
  s->t0_ns_ = 0;  // stored keyframe stamps are seconds since the epoch
  absl::StatusOr<std::unique_ptr<vision::OrbExtractor>> extractor =
      vision::CreateOrbExtractor(options.orb);
  if (!extractor.ok()) return extractor.status();
  s->query_extractor_ = *std::move(extractor);
  absl::StatusOr<std::unique_ptr<vslam::VisualOdometry>> vo =
      vslam::VisualOdometry::Create(options, **map);
  if (!vo.ok()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "session.camera: cannot localize in the stored visual map: ", vo.status().message()));
  }
  s->vo_ = *std::move(vo);
  // The stored ids are the session's ids; nothing is left to store.
  for (const auto& [id, kf] : s->vo_->map().keyframes()) {
    s->keyframe_ids_[id] = id;
    s->stored_keyframes_.insert(id);
  }
  for (const auto& [id, p] : s->vo_->map().points()) {
    s->point_ids_[id] = id;
    s->stored_points_.insert(id);
  }
  return s;
}

int64_t CameraStream::SessionKeyframeId(int64_t vslam_id) const {
  auto it = keyframe_ids_.find(vslam_id);
  return it == keyframe_ids_.end() ? 0 : it->second;
}

LoopClosure CameraStream::ToLoopClosure(const vslam::LoopClosureEvent& ev) const {
  LoopClosure c;
  c.keyframe_id = SessionKeyframeId(ev.keyframe_id);
  c.loop_keyframe_id = SessionKeyframeId(ev.loop_keyframe_id);
  const auto stamp_ns = [this](const vslam::KeyFrame* kf) {
    return kf == nullptr ? int64_t{0}
                         : t0_ns_ + static_cast<int64_t>(std::llround(kf->stamp_s * 1e9));
  };
  const vslam::Map& map = vo_->map();
  c.stamp_ns = stamp_ns(map.keyframe(ev.keyframe_id));
  c.loop_keyframe_stamp_ns = stamp_ns(map.keyframe(ev.loop_keyframe_id));
  // The tracker's correction is T_vmap_new_vmap_old; in `map` it is the
  // same motion conjugated by the fixed T_map_vmap.
  const Eigen::Isometry3d& C = ev.correction_stats.correction;
  c.correction = *T_map_vmap_ * C * T_map_vmap_->inverse();
  if (const vslam::KeyFrame* kf = map.keyframe(ev.keyframe_id); kf != nullptr) {
    const Eigen::Vector3d p = (*T_map_vmap_ * kf->T_cw.inverse()).translation();
    c.correction_m = (p - c.correction.inverse() * p).norm();
  }
  c.correction_deg = Eigen::AngleAxisd(c.correction.linear()).angle() * 180.0 / M_PI;
  c.inliers = ev.inliers;
  c.bow_score = ev.bow_score;
  c.fused_points = ev.correction_stats.fused_points;
  c.graph_keyframes = ev.correction_stats.graph_nodes;
  return c;
}

absl::StatusOr<CameraOutcome> CameraStream::Track(
    int64_t stamp_ns, double stamp_s, int64_t t0_ns, const cv::Mat& grey,
    const Pose2D& T_odom_base, const Pose2D& T_map_odom,
    const std::function<int64_t()>& allocate_keyframe_id) {
  if (last_stamp_ns_ && stamp_ns <= *last_stamp_ns_) {
    return absl::InvalidArgumentError("camera_frame.stamp: not after the previous camera frame's");
  }
  absl::StatusOr<vslam::TrackResult> r = vo_->Track(stamp_s, grey, T_odom_base);
  if (!r.ok()) {
    return absl::Status(r.status().code(), absl::StrCat("camera_frame: ", r.status().message()));
  }
  if (!T_map_vmap_) {
    T_map_vmap_ = PlanarIso(T_map_odom);
    t0_ns_ = t0_ns;
  }
  last_stamp_ns_ = stamp_ns;

  CameraOutcome out;
  out.stamp_ns = stamp_ns;
  switch (r->state) {
    case vslam::TrackingState::kOk:
      out.state = CameraState::kOk;
      ++tracked_count_;
      break;
    case vslam::TrackingState::kLost:
      out.state = CameraState::kLost;
      break;
    case vslam::TrackingState::kNotInitialized:
      out.state = CameraState::kInitializing;
      break;
  }
  out.reason = out.state == CameraState::kOk ? "" : r->reason;
  if (out.state != CameraState::kOk && out.reason.empty()) {
    out.reason = out.state == CameraState::kLost ? "tracking failed" : "not initialized yet";
  }
  out.T_map_camera = *T_map_vmap_ * r->T_map_camera;
  out.T_map_base = out.T_map_camera * camera_.T_base_camera.inverse();
  out.pose_from_odometry = out.state != CameraState::kOk;
  out.feature_count = r->num_features;
  out.tracked_point_count = r->num_tracked;

  // New keyframes: the map's ids only grow (Map never reuses one), so every
  // id without a session id is new — the two of an initialization included.
  std::vector<int64_t> new_keyframes;  // vslam ids
  for (const auto& [id, kf] : vo_->map().keyframes()) {
    if (keyframe_ids_.count(id)) continue;
    const int64_t session_id = allocate_keyframe_id();
    keyframe_ids_[id] = session_id;
    new_keyframes.push_back(id);
    VisualKeyframeCreated e;
    e.keyframe_id = session_id;
    e.initialization = r->initialized_now;
    e.reason = r->initialized_now ? vslam::KeyframeReason::kNone : r->keyframe_reason;
    out.keyframes.push_back(e);
  }
  if (r->relocalized_keyframe_id >= 0) {
    out.relocalized_keyframe_id = SessionKeyframeId(r->relocalized_keyframe_id);
  }
  // After the id assignment: the loop's new keyframe is this frame's.
  if (r->keyframe_inserted && r->mapping.loop.closed) {
    out.loop_closure = ToLoopClosure(r->mapping.loop);
    ++loop_closure_count_;
  }
  out.map_point_count = static_cast<int64_t>(vo_->map().num_points());
  out.keyframe_count = static_cast<int64_t>(vo_->map().num_keyframes());

  state_ = out.state;
  reason_ = out.reason;
  AppendToTrajectory(out, r->T_map_camera, r->reference_keyframe_id, new_keyframes);
  return out;
}

void CameraStream::AppendToTrajectory(const CameraOutcome& out,
                                      const Eigen::Isometry3d& T_vmap_camera,
                                      int64_t reference_keyframe,
                                      const std::vector<int64_t>& new_keyframes) {
  const vslam::Map& map = vo_->map();
  // Keyframes that left the map since the last frame (a reset clears it).
  const bool reset = vo_->num_resets() != resets_seen_;
  resets_seen_ = vo_->num_resets();
  trajectory_.Sync(map, reset);
  // The frame's anchor (camera_trajectory.h): a keyframe it made is set
  // below; an OK frame is relative to the tracker's reference keyframe; a
  // LOST one was predicted from the previous frame, i.e. relative to the
  // last anchor; before the initialization there is no map.
  int64_t anchor = -1;
  if (out.state == CameraState::kOk) {
    anchor = reference_keyframe;
  } else if (out.state == CameraState::kLost) {
    anchor = trajectory_.last_anchor_keyframe();
  }
  const CameraTrajectoryEntry entry{out.stamp_ns, out.T_map_camera, out.T_map_base,
                                    out.state == CameraState::kOk, !out.keyframes.empty()};
  trajectory_.Append(entry, T_vmap_camera, anchor, map);
  // Each new keyframe is the pose of the frame with its stamp: this one, or
  // (the first keyframe of an initialization) an earlier one.
  for (int64_t id : new_keyframes) {
    const vslam::KeyFrame* kf = map.keyframe(id);
    if (kf == nullptr) continue;
    const int64_t stamp = t0_ns_ + static_cast<int64_t>(std::llround(kf->stamp_s * 1e9));
    if (std::optional<int64_t> i = trajectory_.IndexOfStamp(stamp)) {
      trajectory_.AnchorOnKeyframe(*i, id, map);
    }
  }
}

CameraTrajectoryEntry CameraStream::TrajectoryEntry(int64_t index) const {
  return trajectory_.Entry(index, vo_->map(), T_map_vmap_.value_or(Eigen::Isometry3d::Identity()));
}

absl::StatusOr<PlaceQueryResult> CameraStream::RecognizePlace(const cv::Mat& grey, int max_results,
                                                              double min_score) const {
  const bow::KeyframeDatabase* db = vo_->keyframe_database();
  if (db == nullptr || vo_->vocabulary() == nullptr) {
    return absl::FailedPreconditionError(
        "the server has no BoW vocabulary (start it with --vocabulary_path)");
  }
  if (max_results < 1) return absl::InvalidArgumentError("max_results: must be >= 1");
  if (!(min_score >= 0 && min_score <= 1)) {
    return absl::InvalidArgumentError("min_score: must be in [0, 1]");
  }
  absl::StatusOr<vslam::Frame> frame = vslam::MakeFrame(0, 0.0, grey, *query_extractor_, *pinhole_);
  if (!frame.ok()) {
    return absl::Status(frame.status().code(), absl::StrCat("image: ", frame.status().message()));
  }
  PlaceQueryResult out;
  out.feature_count = static_cast<int>(frame->size());
  out.database_size = static_cast<int64_t>(db->size());
  if (frame->descriptors.empty() || !T_map_vmap_) return out;
  absl::StatusOr<bow::BowVector> bow = vo_->vocabulary()->Transform(frame->descriptors);
  if (!bow.ok()) return bow.status();
  bow::QueryOptions q;
  q.max_results = max_results;
  q.min_score = min_score;
  absl::StatusOr<std::vector<bow::KeyframeMatch>> matches = db->Query(*bow, q);
  if (!matches.ok()) return matches.status();
  for (const bow::KeyframeMatch& m : *matches) {
    const vslam::KeyFrame* kf = vo_->map().keyframe(static_cast<int64_t>(m.keyframe_id));
    if (kf == nullptr) continue;  // erased since (the database follows the map)
    PlaceCandidate c;
    c.keyframe_id = SessionKeyframeId(kf->id);
    c.score = m.score;
    c.T_map_camera = *T_map_vmap_ * kf->T_cw.inverse();
    c.T_map_base = c.T_map_camera * camera_.T_base_camera.inverse();
    c.stamp_ns = t0_ns_ + static_cast<int64_t>(std::llround(kf->stamp_s * 1e9));
    out.candidates.push_back(c);
  }
  return out;
}

VisualMapExport CameraStream::Export() {
  VisualMapExport out;
  if (!T_map_vmap_ || localization_) return out;
  const vslam::Map& map = vo_->map();
  // Point ids first: the keyframes' features refer to them.
  for (const auto& [id, p] : map.points()) {
    if (p.p_w.allFinite() && !point_ids_.count(id)) point_ids_.emplace(id, next_point_id_++);
  }
  // vslam::ExportMapData: the keyframes as they are stored (keypoints in raw
  // pixels, descriptors, associations).
  for (vslam::StoredKeyFrame& kf : vslam::ExportMapData(map).keyframes) {
    const int64_t sid = SessionKeyframeId(kf.id);
    if (sid == 0 || stored_keyframes_.count(sid)) continue;
    VisualMapExport::Keyframe k;
    k.id = sid;
    k.stamp_ns = t0_ns_ + static_cast<int64_t>(std::llround(kf.stamp_s * 1e9));
    k.T_map_camera = *T_map_vmap_ * kf.T_cw.inverse();
    k.bow = map.keyframe(kf.id)->bow;
    k.keypoints = std::move(kf.keypoints);
    k.descriptors = kf.descriptors;
    k.map_point_ids.reserve(kf.map_points.size());
    for (int64_t pid : kf.map_points) {
      auto it = pid >= 0 ? point_ids_.find(pid) : point_ids_.end();
      k.map_point_ids.push_back(it == point_ids_.end() ? 0 : it->second);
    }
    out.keyframes.push_back(std::move(k));
  }
  for (const auto& [id, p] : map.points()) {
    if (!p.p_w.allFinite()) continue;
    auto it = point_ids_.find(id);
    if (stored_points_.count(it->second)) continue;
    VisualMapExport::Point q;
    q.id = it->second;
    q.p_map = *T_map_vmap_ * p.p_w;
    if (p.descriptor.rows == 1 && p.descriptor.cols == 32 && p.descriptor.type() == CV_8UC1) {
      q.descriptor.assign(reinterpret_cast<const char*>(p.descriptor.ptr<uint8_t>(0)), 32);
    }
    for (const auto& [kf_id, keypoint] : p.observations) {
      const int64_t sid = SessionKeyframeId(kf_id);
      if (sid > 0) q.keyframe_ids.push_back(sid);
    }
    out.points.push_back(std::move(q));
  }
  std::sort(out.keyframes.begin(), out.keyframes.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  std::sort(out.points.begin(), out.points.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

void CameraStream::MarkStored(const std::vector<int64_t>& keyframe_ids,
                              const std::vector<int64_t>& point_ids) {
  stored_keyframes_.insert(keyframe_ids.begin(), keyframe_ids.end());
  stored_points_.insert(point_ids.begin(), point_ids.end());
}

}  // namespace signmap::slam_service
