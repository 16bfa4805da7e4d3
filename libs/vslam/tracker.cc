#include "libs/vslam/tracker.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/vslam/matching.h"
#include "libs/vslam/pose_optimizer.h"

namespace signmap::vslam {
namespace {

Eigen::Isometry3d BaseIso(const Pose2D& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << p.x_m, p.y_m, 0.0;
  return T;
}

double RotationDeg(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
}

double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (a.norm() < 1e-12 || b.norm() < 1e-12) return 180.0;
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

const char* TrackingStateName(TrackingState s) {
  switch (s) {
    case TrackingState::kNotInitialized: return "NOT_INITIALIZED";
    case TrackingState::kOk: return "OK";
    case TrackingState::kLost: return "LOST";
  }
  return "?";
}

absl::Status VisualOdometryOptions::Validate() const {
  if (absl::Status s = orb.Validate(); !s.ok()) return s;
  if (absl::Status s = initializer.Validate(); !s.ok()) return s;
  if (absl::Status s = keyframes.Validate(); !s.ok()) return s;
  if (absl::Status s = visual_only.Validate(); !s.ok()) return s;
  if (!T_base_camera.matrix().allFinite())
    return absl::InvalidArgumentError("vo: T_base_camera is not finite");
  if (!(init_min_baseline_m > 0))
    return absl::InvalidArgumentError("vo: init_min_baseline_m must be > 0");
  if (init_max_frames < 2) return absl::InvalidArgumentError("vo: init_max_frames must be >= 2");
  if (init_min_matches < 8) return absl::InvalidArgumentError("vo: init_min_matches must be >= 8");
  if (init_min_points < 0) return absl::InvalidArgumentError("vo: init_min_points must be >= 0");
  if (weak_tracking_points < 0)
    return absl::InvalidArgumentError("vo: weak_tracking_points must be >= 0");
  if (mapping.scale_window_period < 0)
    return absl::InvalidArgumentError("vo: mapping.scale_window_period must be >= 0");
  if (mapping.scale_window_period > 0 &&
      (mapping.scale_window_keyframes < 2 || mapping.scale_window_iterations < 1))
    return absl::InvalidArgumentError(
        "vo: mapping.scale_window_keyframes must be >= 2 and mapping.scale_window_iterations >= 1");
  if (mapping.scale_window_period > 0 && mapping.scale_window_deferred &&
      (mapping.scale_window_merge_keyframes < 1 ||
       mapping.scale_window_merge_keyframes > mapping.scale_window_period))
    return absl::InvalidArgumentError(absl::StrFormat(
        "vo: mapping.scale_window_merge_keyframes %d must be in [1, scale_window_period %d]",
        mapping.scale_window_merge_keyframes, mapping.scale_window_period));
  if (!(odometry_pose_prior_max_chi2 > 0))
    return absl::InvalidArgumentError("vo: odometry_pose_prior_max_chi2 must be > 0");
  if (min_features < 1) return absl::InvalidArgumentError("vo: min_features must be >= 1");
  if (min_tracked < 6) return absl::InvalidArgumentError("vo: min_tracked must be >= 6");
  if (!(search_radius_px > 0)) return absl::InvalidArgumentError("vo: search_radius_px must be > 0");
  if (local_keyframes < 1) return absl::InvalidArgumentError("vo: local_keyframes must be >= 1");
  if (lost_frames_before_reset < 1)
    return absl::InvalidArgumentError("vo: lost_frames_before_reset must be >= 1");
  if (absl::Status s = relocalization.Validate(); !s.ok()) return s;
  if (!(relocalization_check_ratio >= 0.0 && relocalization_check_ratio <= 1.0))
    return absl::InvalidArgumentError("vo: relocalization_check_ratio must be in [0, 1]");
  if (relocalization_max_lost_frames < 1)
    return absl::InvalidArgumentError("vo: relocalization_max_lost_frames must be >= 1");
  if (bow_direct_index_levels_up < 0)
    return absl::InvalidArgumentError("vo: bow_direct_index_levels_up must be >= 0");
  if (!(pnp_threshold_px > 0) || pnp_iterations < 1)
    return absl::InvalidArgumentError("vo: pnp_threshold_px and pnp_iterations must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<VisualOdometry>> VisualOdometry::Create(
    const VisualOdometryOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  absl::StatusOr<PinholeCamera> camera = PinholeCamera::Create(options.intrinsics);
  if (!camera.ok()) return camera.status();
  absl::StatusOr<std::unique_ptr<vision::OrbExtractor>> extractor =
      vision::CreateOrbExtractor(options.orb);
  if (!extractor.ok()) return extractor.status();
  std::unique_ptr<VisualOdometry> vo(new VisualOdometry(options, *camera, *std::move(extractor)));
  if (absl::Status s = vo->InitBow(); !s.ok()) return s;  // tracker_bow.cc
  return vo;
}

VisualOdometry::VisualOdometry(const VisualOdometryOptions& options, PinholeCamera camera,
                               std::unique_ptr<vision::OrbExtractor> extractor)
    : options_(options), camera_(camera), extractor_(std::move(extractor)) {
  options_.mapping.ba.T_base_camera = options.T_base_camera;  // odometry edges (local_ba.h)
  mapper_.options = options_.mapping;
}

Eigen::Isometry3d VisualOdometry::OdometryCameraDelta(const Pose2D& a, const Pose2D& b) const {
  return options_.T_base_camera.inverse() * BaseIso(a).inverse() * BaseIso(b) *
         options_.T_base_camera;
}

void VisualOdometry::SetOdometryPrior(KeyFrame* kf) const {
  kf->has_odometry_prior = !options_.visual_only.enabled;
  if (options_.visual_only.enabled) return;
  kf->T_cw_odometry = (T_map_odom_ * BaseIso(kf->odometry) * options_.T_base_camera).inverse();
}

void VisualOdometry::Reset() {
  map_.Clear();
  SyncKeyframeDatabase();
  mapper_.Reset();
  initialized_ = false;
  init_ref_.reset();
  last_frame_.reset();
  last_keyframe_id_ = last_keyframe_index_ = reference_keyframe_id_ = -1;
  lost_count_ = 0;
  anchor_ = {};
  odometry_break_pending_ = false;
  mapper_.options.ba.odometry_breaks.clear();
  ++resets_;
}

bool VisualOdometry::OdometryPosePrior(const Pose2D& odometry, PosePrior* prior) const {
  if (!options_.odometry_pose_prior || options_.visual_only.enabled || !anchor_.valid) return false;
  Eigen::Isometry3d T_cw_anchor = anchor_.T_cw;
  if (anchor_.keyframe_id >= 0) {
    const KeyFrame* kf = map_.keyframe(anchor_.keyframe_id);
    if (kf == nullptr) return false;
    T_cw_anchor = kf->T_cw;
  }
  // T_c1_c2 from odometry and its information for E = T_c1_c2⁻¹ · T_c1_c2(est)
  // in frame c2 (local_ba.h); with T_c1_c2(est) = T_cw_anchor · T_cw⁻¹ that is
  // E = T_cw_prior · T_cw⁻¹ with T_cw_prior = T_c1_c2⁻¹ · T_cw_anchor.
  const OdometryIncrement inc = OdometryCameraIncrement(anchor_.odometry, odometry, mapper_.options.ba);
  prior->T_cw = inc.T_c1_c2.inverse() * T_cw_anchor;
  prior->information = inc.information;
  return true;
}

absl::StatusOr<TrackResult> VisualOdometry::Track(double stamp_s, const cv::Mat& image,
                                                  const Pose2D& odometry) {
  if (!std::isfinite(stamp_s)) return absl::InvalidArgumentError("vo: stamp_s is not finite");
  if (last_stamp_ && stamp_s <= *last_stamp_) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "vo: stamp_s %.6f is not after the previous frame's %.6f (out of order or duplicated)",
        stamp_s, *last_stamp_));
  }
  if (!std::isfinite(odometry.x_m) || !std::isfinite(odometry.y_m) ||
      !std::isfinite(odometry.yaw_rad))
    return absl::InvalidArgumentError("vo: odometry pose has a NaN or Inf component");
  absl::StatusOr<Frame> made = MakeFrame(next_index_, stamp_s, image, *extractor_, camera_);
  if (!made.ok()) return made.status();
  Frame frame = *std::move(made);
  ++next_index_;

  TrackResult result;
  result.frame_index = frame.index;
  result.stamp_s = stamp_s;
  result.num_features = static_cast<int>(frame.size());
  // Motion prior from odometry.
  Eigen::Isometry3d T_map_cam_pred;
  if (options_.visual_only.enabled) {
    T_map_cam_pred = velocity_model_.Predict();  // motion_model.h
  } else if (last_odometry_) {
    T_map_cam_pred = last_T_map_camera_ * OdometryCameraDelta(*last_odometry_, odometry);
  } else {
    T_map_cam_pred = BaseIso(odometry) * options_.T_base_camera;  // map = odom
  }
  last_stamp_ = stamp_s;
  last_odometry_ = odometry;
  result.T_map_camera = T_map_cam_pred;

  if (static_cast<int>(frame.size()) < options_.min_features) {
    result.state = initialized_ ? TrackingState::kLost : TrackingState::kNotInitialized;
    result.reason = absl::StrFormat("textureless image: %d features < %d", frame.size(),
                                    options_.min_features);
    if (initialized_ && ++lost_count_ >= LostFramesBeforeReset()) Reset();
  } else if (!initialized_) {
    TryInitialize(frame, odometry, T_map_cam_pred, &result);
  } else {
    if (!need_relocalization_) TrackLocalMap(frame, T_map_cam_pred, odometry, &result);
    if (result.state == TrackingState::kOk && keyframe_db_ != nullptr &&
        result.num_tracked < options_.relocalization_check_ratio * last_num_tracked_)
      VerifyByRelocalization(frame, odometry, &result);
    // Relocalization (tracker_bow.cc) when tracking with the prior failed.
    if (result.state != TrackingState::kOk && keyframe_db_ != nullptr)
      TryRelocalize(frame, odometry, &result);
    if (result.state == TrackingState::kOk) {
      lost_count_ = 0;
      if (options_.localization_only) {
        FollowReferenceKeyframe(frame);
      } else {
        InsertKeyframe(frame, odometry, &result);
      }
      result.reference_keyframe_id = reference_keyframe_id_;
      last_frame_ = std::move(frame);
    } else if (++lost_count_ >= LostFramesBeforeReset()) {
      Reset();
    }
  }
  last_T_map_camera_ = result.T_map_camera;
  last_num_tracked_ = result.state == TrackingState::kOk ? result.num_tracked : 0;
  velocity_model_.Update(result.T_map_camera, result.state == TrackingState::kOk);
  return result;
}

void VisualOdometry::TryInitialize(Frame& frame, const Pose2D& odometry,
                                   const Eigen::Isometry3d& T_map_cam_pred, TrackResult* result) {
  result->state = TrackingState::kNotInitialized;
  auto set_reference = [&](const std::string& why) {
    init_ref_ = frame;
    init_ref_odometry_ = odometry;
    init_ref_T_map_camera_ = T_map_cam_pred;
    result->reason = why;
  };
  if (!init_ref_ || frame.index - init_ref_->index > options_.init_max_frames) {
    set_reference("initializing: new reference frame");
    return;
  }
  const Eigen::Isometry3d T_c1_c2_odom = OdometryCameraDelta(init_ref_odometry_, odometry);
  const double baseline = T_c1_c2_odom.translation().norm();
  const bool visual_only = options_.visual_only.enabled;
  if (visual_only && frame.index - init_ref_->index < options_.visual_only.init_min_frames) {
    result->reason = absl::StrFormat("initializing: %d frames since the reference < %d",
                                     frame.index - init_ref_->index,
                                     options_.visual_only.init_min_frames);
    return;
  }
  if (!visual_only && baseline < options_.init_min_baseline_m) {
    result->reason = absl::StrFormat("initializing: baseline %.2f m < %.2f m (no motion)",
                                     baseline, options_.init_min_baseline_m);
    return;
  }
  const auto matches = MatchForInitialization(*init_ref_, frame);
  if (static_cast<int>(matches.size()) < options_.init_min_matches) {
    set_reference(absl::StrFormat("initializing: %d matches < %d, reference replaced",
                                  matches.size(), options_.init_min_matches));
    return;
  }
  std::vector<Eigen::Vector2d> u1, u2;
  for (const auto& [i, j] : matches) {
    u1.push_back(init_ref_->uv[i]);
    u2.push_back(frame.uv[j]);
  }
  absl::StatusOr<TwoViewResult> tv = InitializeTwoView(camera_, u1, u2, options_.initializer);
  if (!tv.ok()) {
    result->reason = absl::StrCat("initializing: ", tv.status().message());
    return;
  }
  // Cross-check with odometry: a wrong decomposition or a degenerate scene
  // disagrees with the wheels.
  const Eigen::Isometry3d T_c2_c1_odom = T_c1_c2_odom.inverse();
  const double rot_err = RotationDeg(tv->T_c2_c1.linear().transpose() * T_c2_c1_odom.linear());
  const double dir_err = AngleBetweenDeg(tv->T_c2_c1.translation(), T_c2_c1_odom.translation());
  if (!visual_only && (rot_err > options_.init_max_rotation_error_deg ||
                       dir_err > options_.init_max_direction_error_deg)) {
    set_reference(absl::StrFormat(
        "initializing: two-view motion disagrees with odometry (rotation %.1f deg, direction "
        "%.1f deg), reference replaced",
        rot_err, dir_err));
    return;
  }
  const int num_points = static_cast<int>(
      std::count(tv->triangulated.begin(), tv->triangulated.end(), true));
  if (!visual_only && num_points < options_.init_min_points) {
    // Keep the reference: a later frame has more baseline, more parallax.
    result->reason = absl::StrFormat("initializing: %d triangulated points < %d", num_points,
                                     options_.init_min_points);
    return;
  }
  // Metric scale from odometry; map points in `map`.
  // (visual_only: median depth of the initial points = init_median_depth.)
  const double scale = visual_only ? MedianDepthScale(tv->points_c1, tv->triangulated,
                                                      options_.visual_only.init_median_depth)
                                   : baseline;
  Eigen::Isometry3d T21 = tv->T_c2_c1;
  T21.translation() *= scale;
  init_ref_->T_cw = init_ref_T_map_camera_.inverse();
  frame.T_cw = T21 * init_ref_->T_cw;
  T_map_odom_ = init_ref_T_map_camera_ *
                (BaseIso(init_ref_odometry_) * options_.T_base_camera).inverse();
  KeyFrame& kf1 = map_.AddKeyFrame(*init_ref_, init_ref_odometry_);
  const int64_t kf1_id = kf1.id;
  SetOdometryPrior(&kf1);
  KeyFrame& kf2 = map_.AddKeyFrame(frame, odometry);
  const int64_t kf2_id = kf2.id;
  SetOdometryPrior(&kf2);
  const Eigen::Isometry3d T_map_c1 = init_ref_T_map_camera_;
  for (size_t m = 0; m < matches.size(); ++m) {
    if (!tv->triangulated[m]) continue;
    const auto [i, j] = matches[m];
    MapPoint& p = map_.AddMapPoint(T_map_c1 * (tv->points_c1[m] * scale),
                                   init_ref_->descriptors.row(i), kf1_id);
    const int64_t pid = p.id;
    map_.AddObservation(pid, kf1_id, i);
    map_.AddObservation(pid, kf2_id, j);
    map_.UpdatePoint(pid);
    frame.map_points[j] = pid;
  }
  if (options_.mapping.local_ba) {
    // Both keyframes fixed would leave nothing for the poses; hold the first
    // (the odometry baseline keeps the scale close, see local_ba.h).
    absl::StatusOr<LocalBaStats> ba = LocalBundleAdjust(camera_, kf2_id, options_.mapping.ba, &map_);
    if (ba.ok()) {
      result->mapping.ba_ran = true;
      result->mapping.ba = *ba;
    }
    frame.T_cw = map_.keyframe(kf2_id)->T_cw;
    for (int64_t& pid : frame.map_points)
      if (pid >= 0 && map_.point(pid) == nullptr) pid = -1;
  }
  result->mapping.new_points = static_cast<int>(map_.num_points());
  initialized_ = ever_initialized_ = true;
  IndexKeyFrame(kf1_id);  // BoW vectors + database (tracker_bow.cc)
  IndexKeyFrame(kf2_id);
  init_ref_.reset();
  last_keyframe_id_ = reference_keyframe_id_ = kf2_id;
  last_keyframe_index_ = frame.index;
  anchor_ = {true, kf2_id, Eigen::Isometry3d::Identity(), odometry};
  result->state = TrackingState::kOk;
  result->reason.clear();
  result->initialized_now = true;
  result->keyframe_inserted = true;
  result->T_map_camera = frame.T_map_camera();
  result->num_tracked = static_cast<int>(
      std::count_if(frame.map_points.begin(), frame.map_points.end(), [](int64_t p) { return p >= 0; }));
  for (int64_t pid : frame.map_points)
    if (pid >= 0) mapper_.recent_points.push_back(pid);
  last_frame_ = std::move(frame);
}

std::vector<int64_t> VisualOdometry::LocalKeyframes(const Frame& previous) const {
  // Keyframes observing the previous frame's points, by count.
  std::map<int64_t, int> counts;
  for (int64_t pid : previous.map_points) {
    if (pid < 0) continue;
    const MapPoint* p = map_.point(pid);
    if (p == nullptr) continue;
    for (const auto& obs : p->observations) ++counts[obs.first];
  }
  std::vector<std::pair<int, int64_t>> sorted;
  for (const auto& [id, n] : counts) sorted.emplace_back(-n, id);
  std::sort(sorted.begin(), sorted.end());
  std::vector<int64_t> out;
  std::set<int64_t> seen;
  auto add = [&](int64_t id) {
    if (static_cast<int>(out.size()) < options_.local_keyframes && map_.keyframe(id) && seen.insert(id).second)
      out.push_back(id);
  };
  if (last_keyframe_id_ >= 0) add(last_keyframe_id_);
  for (const auto& [n, id] : sorted) add(id);
  if (!out.empty())
    for (const auto& [id, w] : map_.Covisible(out[0], options_.local_keyframes)) add(id);
  return out;
}

void VisualOdometry::TrackLocalMap(Frame& frame, const Eigen::Isometry3d& T_map_cam_pred,
                                   const Pose2D& odometry, TrackResult* result) {
  result->state = TrackingState::kLost;
  const std::vector<int64_t> local_kfs =
      last_frame_ ? LocalKeyframes(*last_frame_) : std::vector<int64_t>{last_keyframe_id_};
  std::set<int64_t> point_set;
  for (int64_t kf : local_kfs)
    for (int64_t pid : map_.keyframe(kf)->map_points)
      if (pid >= 0) point_set.insert(pid);
  const std::vector<int64_t> local_points(point_set.begin(), point_set.end());
  if (!local_kfs.empty()) reference_keyframe_id_ = local_kfs[0];

  frame.T_cw = T_map_cam_pred.inverse();
  ProjectionSearchOptions search;
  search.radius_px = options_.search_radius_px * (lost_count_ > 0 ? 2.0 : 1.0);
  std::vector<int64_t> visible;
  int matches = SearchByProjection(camera_, map_, local_points, search, &frame, &visible);
  if (matches < 2 * options_.min_tracked) {
    std::fill(frame.map_points.begin(), frame.map_points.end(), -1);
    search.radius_px *= 3.0;
    visible.clear();
    matches = SearchByProjection(camera_, map_, local_points, search, &frame, &visible);
  }
  if (matches < options_.min_tracked) {
    result->reason = absl::StrFormat("too few matches: %d of %zu local map points < %d", matches,
                                     local_points.size(), options_.min_tracked);
    return;
  }
  // PnP + RANSAC on the matches.
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  std::vector<int> kp_of;
  for (size_t i = 0; i < frame.size(); ++i) {
    if (frame.map_points[i] < 0) continue;
    const Eigen::Vector3d& p = map_.point(frame.map_points[i])->p_w;
    obj.emplace_back(p.x(), p.y(), p.z());
    img.emplace_back(frame.uv[i].x(), frame.uv[i].y());
    kp_of.push_back(static_cast<int>(i));
  }
  Eigen::Isometry3d T_cw = frame.T_cw;
  try {
    cv::Mat rvec, tvec;
    cv::Mat Rm;
    cv::eigen2cv(Eigen::Matrix3d(T_cw.linear()), Rm);
    cv::Rodrigues(Rm, rvec);
    cv::eigen2cv(Eigen::Vector3d(T_cw.translation()), tvec);
    std::vector<int> inliers;
    if (cv::solvePnPRansac(obj, img, camera_.K(), cv::noArray(), rvec, tvec, true,
                           options_.pnp_iterations, options_.pnp_threshold_px, 0.99, inliers,
                           cv::SOLVEPNP_ITERATIVE) &&
        static_cast<int>(inliers.size()) >= options_.min_tracked / 2) {
      const Eigen::Isometry3d T_pnp = IsometryFromRvecTvec(rvec, tvec);
      // Accept the PnP pose only when consistent with the odometry prior.
      const Eigen::Isometry3d d = T_pnp * T_cw.inverse();
      if (T_pnp.matrix().allFinite() && d.translation().norm() < 0.5 &&
          RotationDeg(d.linear()) < 15.0)
        T_cw = T_pnp;
    }
  } catch (const cv::Exception&) {
    // Keep the odometry prediction.
  }
  PosePrior prior;
  const bool have_prior = OdometryPosePrior(odometry, &prior);
  auto refine = [&](Eigen::Isometry3d* T, bool with_prior) {
    std::vector<PoseObservation> obs;
    std::vector<int> idx;
    for (size_t i = 0; i < frame.size(); ++i) {
      if (frame.map_points[i] < 0) continue;
      obs.push_back({map_.point(frame.map_points[i])->p_w, frame.uv[i],
                     frame.pyramid.InvSigma2(frame.keypoints[i].octave)});
      idx.push_back(static_cast<int>(i));
    }
    const PoseRefineResult r = RefinePose(camera_, obs, T, {}, with_prior ? &prior : nullptr);
    for (size_t k = 0; k < idx.size(); ++k)
      if (!r.inlier[k]) frame.map_points[idx[k]] = -1;
    return r.inliers;
  };
  int inliers = refine(&T_cw, false);
  if (inliers >= options_.min_tracked) {
    // Narrow second search with the refined pose, then refine again, with
    // the odometry prior unless the visual pose contradicts it (a kidnap, a
    // wrong anchor).
    frame.T_cw = T_cw;
    ProjectionSearchOptions narrow = search;
    narrow.radius_px = 3.0;
    visible.clear();
    SearchByProjection(camera_, map_, local_points, narrow, &frame, &visible);
    bool use_prior = false;
    if (have_prior) {
      const Eigen::Isometry3d E = prior.T_cw * T_cw.inverse();
      const Eigen::AngleAxisd aa(E.linear());
      Eigen::Matrix<double, 6, 1> r;
      r.head<3>() = aa.angle() * aa.axis();
      r.tail<3>() = E.translation();
      use_prior = r.dot(prior.information * r) <= options_.odometry_pose_prior_max_chi2;
    }
    inliers = refine(&T_cw, use_prior);
  }
  frame.T_cw = T_cw;
  if (!options_.localization_only)
    for (int64_t pid : visible) ++map_.point(pid)->visible;
  if (inliers < options_.min_tracked) {
    result->reason = absl::StrFormat("too few inliers after pose refinement: %d < %d", inliers,
                                     options_.min_tracked);
    std::fill(frame.map_points.begin(), frame.map_points.end(), -1);
    return;
  }
  if (!options_.localization_only)
    for (int64_t pid : frame.map_points)
      if (pid >= 0) ++map_.point(pid)->found;
  result->state = TrackingState::kOk;
  result->num_tracked = inliers;
  result->T_map_camera = frame.T_map_camera();
}

void VisualOdometry::InsertKeyframe(Frame& frame, const Pose2D& odometry, TrackResult* result) {
  const KeyFrame* last_kf = map_.keyframe(last_keyframe_id_);
  const KeyFrame* ref_kf = map_.keyframe(reference_keyframe_id_);
  KeyframeQuery q;
  q.frames_since_keyframe = static_cast<int>(frame.index - last_keyframe_index_);
  q.tracked_points = result->num_tracked;
  q.reference_tracked_points = ref_kf ? ref_kf->NumTrackedPoints(2) : 0;
  q.rotation_since_keyframe_deg =
      last_kf ? RotationDeg(last_kf->T_cw.linear() * frame.T_cw.linear().transpose()) : 0.0;
  result->keyframe_reason = DecideKeyframe(options_.keyframes, q);
  if (result->keyframe_reason == KeyframeReason::kNone && q.frames_since_keyframe > 0 &&
      q.tracked_points < options_.weak_tracking_points &&
      q.tracked_points > options_.keyframes.min_tracked)
    result->keyframe_reason = KeyframeReason::kTrackedRatio;  // weak tracking
  if (result->keyframe_reason == KeyframeReason::kNone) return;
  KeyFrame& kf = map_.AddKeyFrame(frame, odometry);
  kf.map_points = frame.map_points;  // registered by the mapper
  SetOdometryPrior(&kf);
  const int64_t kf_id = kf.id;
  if (odometry_break_pending_) {
    mapper_.options.ba.odometry_breaks.insert(kf_id);
    odometry_break_pending_ = false;
  }
  anchor_ = {true, kf_id, Eigen::Isometry3d::Identity(), odometry};
  IndexKeyFrame(kf_id);  // BoW vector + database (tracker_bow.cc)
  result->mapping = mapper_.ProcessKeyFrame(camera_, kf_id, &map_);
  SyncKeyframeDatabase();  // keyframes culled by local mapping leave the database
  // Loop closing (loop_closing.h, options.mapping.loop_closing): a correction
  // moves `map` against `odom`; later keyframes' odometry priors follow it.
  result->mapping.loop = mapper_.CloseLoop(camera_, kf_id, keyframe_db_.get(), &map_);
  if (result->mapping.loop.closed) {
    T_map_odom_ = result->mapping.loop.correction_stats.correction * T_map_odom_;
    SyncKeyframeDatabase();
  }
  // The keyframe pose may have moved in local BA: the frame follows it.
  frame.T_cw = map_.keyframe(kf_id)->T_cw;
  frame.map_points = map_.keyframe(kf_id)->map_points;
  result->T_map_camera = frame.T_map_camera();
  result->keyframe_inserted = true;
  last_keyframe_id_ = kf_id;
  last_keyframe_index_ = frame.index;
}

}  // namespace signmap::vslam
