#include "libs/vslam/evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "absl/strings/str_format.h"
#include "libs/trajectory_eval/alignment.h"

namespace signmap::vslam {
namespace {

Eigen::Isometry3d BaseIso(const Pose2D& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << p.x_m, p.y_m, 0.0;
  return T;
}

// SE(3)-aligned ATE of keyframe poses (id → frame index, T_cw) and of the
// odometry at their frames; -1 when fewer than 3 or degenerate.
std::pair<double, double> KeyframeAte(
    const std::map<int64_t, std::pair<int64_t, Eigen::Isometry3d>>& poses,
    const std::vector<double>& stamps, const std::vector<Eigen::Isometry3d>& truth,
    const std::vector<Eigen::Isometry3d>& odometry) {
  std::map<int64_t, Eigen::Isometry3d> by_frame;
  for (const auto& [id, fp] : poses)
    if (fp.first >= 0 && fp.first < static_cast<int64_t>(stamps.size())) by_frame[fp.first] = fp.second;
  trajectory_eval::Trajectory est, ref, odo;
  for (const auto& [index, T_cw] : by_frame) {
    est.stamps_s.push_back(stamps[index]);
    est.poses.push_back(T_cw.inverse());
    ref.stamps_s.push_back(stamps[index]);
    ref.poses.push_back(truth[index]);
    odo.stamps_s.push_back(stamps[index]);
    odo.poses.push_back(odometry[index]);
  }
  if (est.size() < 3) return {-1, -1};
  trajectory_eval::ApeOptions ape;
  ape.alignment.mode = trajectory_eval::AlignmentMode::kSe3;
  auto a = trajectory_eval::ComputeApe(ref, est, ape);
  auto b = trajectory_eval::ComputeApe(ref, odo, ape);
  if (!a.ok() || !b.ok()) return {-1, -1};
  return {a->stats.rmse, b->stats.rmse};
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

absl::StatusOr<SlamEvalResult> EvaluateOnSimulator(const SimEvalOptions& options) {
  absl::StatusOr<std::unique_ptr<SimDrive>> drive = SimDrive::Create(options.drive);
  if (!drive.ok()) return drive.status();
  VisualOdometryOptions vo_options = options.vo;
  vo_options.intrinsics = (*drive)->intrinsics();
  vo_options.T_base_camera = (*drive)->T_base_camera();
  absl::StatusOr<std::unique_ptr<VisualOdometry>> vo = VisualOdometry::Create(vo_options);
  if (!vo.ok()) return vo.status();
  SlamEvalResult r;
  trajectory_eval::Trajectory& odom_traj = r.odometry;
  // Per frame index: stamp, truth and odometry camera poses (keyframe ATE).
  std::vector<double> all_stamps;
  std::vector<Eigen::Isometry3d> all_truth, all_odometry;
  bool ever_ok = false;
  std::map<int64_t, std::pair<int64_t, Eigen::Isometry3d>> snapshot;  // loop: before
  SimFrame f;
  while ((*drive)->Next(&f)) {
    if (options.max_distance_m > 0 && f.distance_m > options.max_distance_m) break;
    if (options.max_frames > 0 && r.frames >= options.max_frames) break;
    const auto t0 = std::chrono::steady_clock::now();
    absl::StatusOr<TrackResult> t = (*vo)->Track(f.stamp_s, f.grey, f.odometry.pose_odom_base);
    const auto t1 = std::chrono::steady_clock::now();
    if (!t.ok()) return t.status();
    if (f.index == static_cast<int64_t>(all_stamps.size())) {
      all_stamps.push_back(f.stamp_s);
      all_truth.push_back(f.T_map_camera);
      all_odometry.push_back(BaseIso(f.odometry.pose_odom_base) * vo_options.T_base_camera);
    }
    r.track_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (t->mapping.loop.closed && ++r.loops_closed == 1) {
      std::map<int64_t, std::pair<int64_t, Eigen::Isometry3d>> after;
      for (const auto& [id, kf] : (*vo)->map().keyframes())
        if (snapshot.count(id)) after[id] = {kf.frame_index, kf.T_cw};
      const auto before_ate = KeyframeAte(snapshot, all_stamps, all_truth, all_odometry);
      r.loop_before_ate_m = before_ate.first;
      r.loop_odometry_ate_m = before_ate.second;
      r.loop_after_ate_m = KeyframeAte(after, all_stamps, all_truth, all_odometry).first;
    }
    if (t->keyframe_inserted && r.loops_closed == 0 && vo_options.mapping.loop_closing.enabled) {
      snapshot.clear();  // the keyframes as they are before the next keyframe
      for (const auto& [id, kf] : (*vo)->map().keyframes()) snapshot[id] = {kf.frame_index, kf.T_cw};
    }
    r.keyframe_frame.push_back(t->keyframe_inserted);
    r.frame_log.push_back(absl::StrFormat(
        "%d %.3f %s %d %d %d %d %.3f %.3f %d %d %d %d %.3f %.3f %d %d %.1f %s", f.index, f.stamp_s,
        TrackingStateName(t->state), t->num_tracked, t->num_features, t->keyframe_inserted ? 1 : 0,
        t->mapping.ba.poses, t->mapping.ba.initial_rmse_px, t->mapping.ba.final_rmse_px,
        t->mapping.ba.removed_observations, t->mapping.new_points, t->mapping.culled_points,
        t->mapping.scale_window.poses, t->mapping.scale_window.initial_rmse_px,
        t->mapping.scale_window.final_rmse_px, t->mapping.scale_window.removed_observations,
        t->mapping.scale_window.iterations, t->mapping.scale_window.time_ms,
        t->reason.empty() ? "-" : t->reason));
    ++r.frames;
    r.distance_m = f.distance_m;
    if (t->keyframe_inserted) ++r.keyframes_inserted;
    if (t->keyframe_reason == KeyframeReason::kRotation) ++r.rotation_keyframes;
    switch (t->state) {
      case TrackingState::kOk:
        if (!ever_ok) r.first_ok_frame = static_cast<int>(f.index);
        ever_ok = true;
        r.estimate_map.push_back((*vo)->num_resets());
        ++r.ok_frames;
        r.estimate.stamps_s.push_back(f.stamp_s);
        r.estimate.poses.push_back(t->T_map_camera);
        r.truth.stamps_s.push_back(f.stamp_s);
        r.truth.poses.push_back(f.T_map_camera);
        odom_traj.stamps_s.push_back(f.stamp_s);
        odom_traj.poses.push_back(BaseIso(f.odometry.pose_odom_base) * vo_options.T_base_camera);
        break;
      case TrackingState::kLost:
        ++r.lost_frames;
        r.lost_reasons.push_back(absl::StrFormat("frame %d: %s", f.index, t->reason));
        break;
      case TrackingState::kNotInitialized:
        if (ever_ok) {
          ++r.lost_frames;  // re-initializing after a reset counts as lost
          r.lost_reasons.push_back(absl::StrFormat("frame %d: %s", f.index, t->reason));
        } else {
          ++r.not_initialized_frames;
        }
        break;
    }
  }
  r.resets = (*vo)->num_resets();
  r.keyframes = static_cast<int>((*vo)->map().num_keyframes());
  r.map_points = static_cast<int>((*vo)->map().num_points());
  const std::vector<sim::WallSegment> walls = sim::ComputeWalls((*drive)->world());
  int on = 0;
  for (const auto& [id, p] : (*vo)->map().points())
    if (DistanceToNearestSurface((*drive)->world(), walls, p.p_w) <= 0.10) ++on;
  r.map_points_on_surface = r.map_points > 0 ? static_cast<double>(on) / r.map_points : 0.0;
  if (r.estimate.size() >= 3) {
    trajectory_eval::ApeOptions ape;
    ape.alignment.mode = trajectory_eval::AlignmentMode::kSe3;
    absl::StatusOr<trajectory_eval::ApeResult> a =
        trajectory_eval::ComputeApe(r.truth, r.estimate, ape);
    if (!a.ok()) {
      // A straight corridor drive has collinear positions (Umeyama needs
      // rank >= 2). `map` is the odometry frame, which is the simulator's map
      // frame at the start, so the unaligned error is meaningful.
      ape.alignment.mode = trajectory_eval::AlignmentMode::kNone;
      r.ate_alignment = "none (collinear positions)";
      a = trajectory_eval::ComputeApe(r.truth, r.estimate, ape);
    }
    if (!a.ok()) return a.status();
    r.ate = a->stats;
    r.ate_rmse_m = a->stats.rmse;
    absl::StatusOr<trajectory_eval::ApeResult> b =
        trajectory_eval::ComputeApe(r.truth, odom_traj, ape);
    if (b.ok()) r.odometry_ate_rmse_m = b->stats.rmse;
    if (absl::Status s = ComputeSim3Ate(r.truth, vo_options.visual_only.enabled, &r); !s.ok())
      return s;
  }
  // Keyframe ATE of the final map (ordered by frame index).
  std::map<int64_t, const KeyFrame*> by_frame;
  for (const auto& [id, kf] : (*vo)->map().keyframes())
    if (kf.frame_index >= 0 && kf.frame_index < static_cast<int64_t>(all_stamps.size()))
      by_frame[kf.frame_index] = &kf;
  for (const auto& [index, kf] : by_frame) {
    r.keyframe_estimate.stamps_s.push_back(all_stamps[index]);
    r.keyframe_estimate.poses.push_back(kf->T_cw.inverse());
    r.keyframe_truth.stamps_s.push_back(all_stamps[index]);
    r.keyframe_truth.poses.push_back(all_truth[index]);
    r.keyframe_odometry.stamps_s.push_back(all_stamps[index]);
    r.keyframe_odometry.poses.push_back(all_odometry[index]);
  }
  if (r.keyframe_estimate.size() >= 3) {
    trajectory_eval::ApeOptions ape;
    ape.alignment.mode = trajectory_eval::AlignmentMode::kSe3;
    absl::StatusOr<trajectory_eval::ApeResult> a =
        trajectory_eval::ComputeApe(r.keyframe_truth, r.keyframe_estimate, ape);
    absl::StatusOr<trajectory_eval::ApeResult> b =
        trajectory_eval::ComputeApe(r.keyframe_truth, r.keyframe_odometry, ape);
    if (a.ok() && b.ok()) {  // not for collinear positions
      r.keyframe_ate_rmse_m = a->stats.rmse;
      r.keyframe_odometry_ate_rmse_m = b->stats.rmse;
      r.keyframe_ate_count = static_cast<int>(a->stats.count);
    }
  }
  return r;
}

absl::Status ComputeSim3Ate(const trajectory_eval::Trajectory& reference, bool single_map,
                            SlamEvalResult* r) {
  r->sim3_ate_rmse_m = r->sim3_static_rmse_m = 0;
  r->sim3_ate_frames = 0;
  trajectory_eval::Trajectory est;
  if (single_map && r->estimate_map.size() == r->estimate.size() && !r->estimate.empty()) {
    std::map<int, int> count;
    for (int m : r->estimate_map) ++count[m];
    int best = count.begin()->first;
    for (const auto& [m, n] : count)
      if (n > count[best]) best = m;
    for (size_t i = 0; i < r->estimate.size(); ++i) {
      if (r->estimate_map[i] != best) continue;
      est.stamps_s.push_back(r->estimate.stamps_s[i]);
      est.poses.push_back(r->estimate.poses[i]);
    }
  } else {
    est = r->estimate;
  }
  if (est.size() < 3) return absl::OkStatus();
  trajectory_eval::ApeOptions ape;
  ape.alignment.mode = trajectory_eval::AlignmentMode::kSim3;
  absl::StatusOr<trajectory_eval::ApeResult> a = trajectory_eval::ComputeApe(reference, est, ape);
  if (!a.ok() && absl::IsFailedPrecondition(a.status())) {
    // Collinear truth positions (a straight corridor): Umeyama is degenerate.
    // Both trajectories are taken relative to their first pose (evo's
    // --align_origin) and the least-squares scale s = Σ p_ref·p_est / Σ |p_est|²
    // is applied.
    ape.alignment.mode = trajectory_eval::AlignmentMode::kNone;
    absl::StatusOr<trajectory_eval::ApeResult> b = trajectory_eval::ComputeApe(reference, est, ape);
    if (!b.ok() || b->synced.ref.size() < 3) return absl::OkStatus();
    const trajectory_eval::Trajectory &ref = b->synced.ref, &e = b->synced.est;
    std::vector<Eigen::Vector3d> pr, pe;
    for (size_t i = 0; i < ref.size(); ++i) {
      pr.push_back((ref.poses[0].inverse() * ref.poses[i]).translation());
      pe.push_back((e.poses[0].inverse() * e.poses[i]).translation());
    }
    double num = 0, den = 0;
    for (size_t i = 0; i < pr.size(); ++i) {
      num += pr[i].dot(pe[i]);
      den += pe[i].squaredNorm();
    }
    const double scale = den > 0 ? num / den : 0.0;
    double sse = 0, sse_static = 0;
    for (size_t i = 0; i < pr.size(); ++i) {
      sse += (pr[i] - scale * pe[i]).squaredNorm();
      sse_static += pr[i].squaredNorm();
    }
    r->sim3_ate_rmse_m = std::sqrt(sse / static_cast<double>(pr.size()));
    r->sim3_static_rmse_m = std::sqrt(sse_static / static_cast<double>(pr.size()));
    r->sim3_ate_frames = static_cast<int>(pr.size());
    r->sim3_alignment = "origin + scale (collinear positions)";
    return absl::OkStatus();
  }
  if (!a.ok()) return absl::IsInvalidArgument(a.status()) ? absl::OkStatus() : a.status();
  r->sim3_alignment = "Sim(3)";
  r->sim3_ate_rmse_m = a->stats.rmse;
  r->sim3_ate_frames = static_cast<int>(a->stats.count);
  const trajectory_eval::Trajectory& ref = a->synced.ref;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < ref.size(); ++i) mean += ref.position(i);
  mean /= static_cast<double>(ref.size());
  double sse = 0;
  for (size_t i = 0; i < ref.size(); ++i) sse += (ref.position(i) - mean).squaredNorm();
  r->sim3_static_rmse_m = std::sqrt(sse / static_cast<double>(ref.size()));
  return absl::OkStatus();
}

std::string FormatSlamEval(const std::string& title, const SlamEvalResult& r) {
  std::vector<double> ms = r.track_ms;
  const double max_ms = ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end());
  return absl::StrFormat(
      "%s: %d frames over %.1f m; OK %d, lost %d (resets %d), not initialized %d; ATE RMSE "
      "%.3f m (alignment %s; odometry only %.3f m), max %.3f m; Sim(3) ATE RMSE %.3f m over %d "
      "frames (%s; motionless estimate %.3f m); keyframes %d in map (%d inserted, %d "
      "by rotation); map points %d (%.1f %% within 0.10 m of a surface); Track median %.1f ms, "
      "max %.1f ms; final keyframe ATE RMSE %.3f m (SE(3); odometry %.3f m; %d keyframes); "
      "loops closed %d, first: keyframe ATE %.3f m before, %.3f m after (odometry %.3f m)",
      title, r.frames, r.distance_m, r.ok_frames, r.lost_frames, r.resets,
      r.not_initialized_frames, r.ate_rmse_m, r.ate_alignment, r.odometry_ate_rmse_m, r.ate.max, r.sim3_ate_rmse_m,
      r.sim3_ate_frames, r.sim3_alignment, r.sim3_static_rmse_m, r.keyframes,
      r.keyframes_inserted, r.rotation_keyframes, r.map_points, 100 * r.map_points_on_surface,
      Median(ms), max_ms, r.keyframe_ate_rmse_m, r.keyframe_odometry_ate_rmse_m,
      r.keyframe_ate_count, r.loops_closed, r.loop_before_ate_m, r.loop_after_ate_m,
      r.loop_odometry_ate_m);
}

}  // namespace signmap::vslam
