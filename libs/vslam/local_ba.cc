#include "libs/vslam/local_ba.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "libs/optim/bundle_adjustment.h"

namespace signmap::vslam {

namespace {

Eigen::Isometry3d BaseIso(const Pose2D& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << p.x_m, p.y_m, 0.0;
  return T;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

OdometryIncrement OdometryCameraIncrement(const Pose2D& a, const Pose2D& b,
                                          const LocalBaOptions& o) {
  const Eigen::Isometry3d T_b1_b2 = BaseIso(a).inverse() * BaseIso(b);
  OdometryIncrement inc;
  inc.T_c1_c2 = o.T_base_camera.inverse() * T_b1_b2 * o.T_base_camera;
  const double d = T_b1_b2.translation().head<2>().norm();
  const double turn = std::abs(std::remainder(b.yaw_rad - a.yaw_rad, 2 * M_PI));
  const WheelOdometryNoise& n = o.odometry_noise;
  const double var_yaw = std::max(n.alpha1 * turn + n.alpha2 * d, n.min_sigma_rad * n.min_sigma_rad);
  const double var_xy = std::max(n.alpha3 * d + n.alpha4 * turn, n.min_sigma_m * n.min_sigma_m);
  const bool planar = o.planar_sigma_rad > 0 && o.planar_sigma_m > 0;
  const double var_tilt = planar ? o.planar_sigma_rad * o.planar_sigma_rad : var_yaw;
  const double var_z = planar ? o.planar_sigma_m * o.planar_sigma_m : var_xy;
  Eigen::Matrix<double, 6, 1> info_base;  // base_link: roll, pitch, yaw, x, y, z
  info_base << 1 / var_tilt, 1 / var_tilt, 1 / var_yaw, 1 / var_xy, 1 / var_xy, 1 / var_z;
  // The camera-frame error ξ_c maps to base_link as ξ_b = Ad(T_base_camera) ξ_c,
  // Ad = [R 0; [t]× R  R] for (rotation, translation).
  const Eigen::Matrix3d R = o.T_base_camera.linear();
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  A.topLeftCorner<3, 3>() = R;
  A.bottomLeftCorner<3, 3>() = Skew(o.T_base_camera.translation()) * R;
  A.bottomRightCorner<3, 3>() = R;
  inc.information = A.transpose() * info_base.asDiagonal() * A;
  inc.information = 0.5 * (inc.information + inc.information.transpose()).eval();
  return inc;
}

namespace {

// The problem of the `local` keyframes' poses and the points they see, the
// `fixed` keyframes held (copied out of the map).
KeyframeBaProblem BuildKeyframeProblem(const PinholeCamera& camera,
                                       const std::vector<int64_t>& local,
                                       const std::vector<int64_t>& fixed,
                                       const LocalBaOptions& o, const Map& map_ref) {
  const Map* map = &map_ref;
  KeyframeBaProblem kp;
  optim::BaProblem& problem = kp.problem;
  const std::set<int64_t> local_set(local.begin(), local.end());
  std::set<int64_t> point_set;
  for (int64_t kf : local)
    for (int64_t pid : map->keyframe(kf)->map_points)
      if (pid >= 0 && map->point(pid) != nullptr) point_set.insert(pid);
  problem.camera = {camera.fx(), camera.fy(), camera.cx(), camera.cy()};
  std::map<int64_t, int> pose_index;
  std::vector<int64_t>& pose_kf = kp.pose_keyframe;
  auto add_pose = [&](int64_t kf, bool fixed) {
    pose_index[kf] = static_cast<int>(problem.poses.size());
    pose_kf.push_back(kf);
    problem.poses.push_back({map->keyframe(kf)->T_cw, fixed});
  };
  for (int64_t kf : local) add_pose(kf, false);
  for (int64_t kf : fixed) add_pose(kf, true);
  // Gauge: without any fixed keyframe (the first two keyframes after
  // initialization) the oldest local keyframe is held.
  if (fixed.empty()) {
    int64_t oldest = local[0];
    for (int64_t kf : local) oldest = std::min(oldest, kf);
    problem.poses[pose_index[oldest]].fixed = true;
  }
  if (o.odometry_prior_sigma_rad > 0 && o.odometry_prior_sigma_m > 0) {
    Eigen::Matrix<double, 6, 1> info;
    const double ir = 1.0 / (o.odometry_prior_sigma_rad * o.odometry_prior_sigma_rad);
    const double it = 1.0 / (o.odometry_prior_sigma_m * o.odometry_prior_sigma_m);
    info << ir, ir, ir, it, it, it;
    for (size_t i = 0; i < pose_kf.size(); ++i) {
      const KeyFrame* k = map->keyframe(pose_kf[i]);
      if (problem.poses[i].fixed || !k->has_odometry_prior) continue;
      optim::BaPosePrior prior;
      prior.pose = static_cast<int>(i);
      prior.T_cw = k->T_cw_odometry;
      prior.information = info.asDiagonal();
      problem.pose_priors.push_back(prior);
    }
  }
  if (o.odometry_edges) {
    // Consecutive keyframes (by id) with a free one: the neighbour enters as
    // a fixed pose when it is not in the problem yet.
    const auto& kfs = map->keyframes();
    std::vector<std::pair<int64_t, int64_t>> pairs;
    for (int64_t kf : local) {
      auto it = kfs.find(kf);
      if (it != kfs.begin()) pairs.emplace_back(std::prev(it)->first, kf);
      if (std::next(it) != kfs.end() && !local_set.count(std::next(it)->first))
        pairs.emplace_back(kf, std::next(it)->first);
    }
    for (const auto& [a, b] : pairs) {
      const KeyFrame* ka = map->keyframe(a);
      const KeyFrame* kb = map->keyframe(b);
      if (!ka->has_odometry_prior || !kb->has_odometry_prior) continue;  // visual-only
      if (o.odometry_breaks.count(b)) continue;  // odometry not continuous (relocalized)
      if (!pose_index.count(a)) add_pose(a, true);
      if (!pose_index.count(b)) add_pose(b, true);
      const OdometryIncrement inc = OdometryCameraIncrement(ka->odometry, kb->odometry, o);
      optim::BaRelativePose rp;
      rp.pose_a = pose_index[a];
      rp.pose_b = pose_index[b];
      rp.T_ab = inc.T_c1_c2;
      rp.information = inc.information;
      problem.relative_poses.push_back(rp);
    }
  }
  kp.point_id.assign(point_set.begin(), point_set.end());
  for (size_t i = 0; i < kp.point_id.size(); ++i) {
    const MapPoint* p = map->point(kp.point_id[i]);
    problem.points.push_back({p->p_w, false});
    for (const auto& [kf, idx] : p->observations) {
      auto it = pose_index.find(kf);
      if (it == pose_index.end()) continue;
      const KeyFrame* k = map->keyframe(kf);
      problem.observations.push_back({it->second, static_cast<int>(i), k->uv[idx],
                                      k->pyramid.Scale(k->keypoints[idx].octave)});
      kp.observation_link.emplace_back(kp.point_id[i], kf);
    }
  }
  kp.stats.poses = static_cast<int>(problem.poses.size());
  for (const auto& pose : problem.poses) kp.stats.fixed_poses += pose.fixed ? 1 : 0;
  kp.stats.points = static_cast<int>(problem.points.size());
  kp.stats.observations = static_cast<int>(problem.observations.size());
  return kp;
}

}  // namespace

absl::Status SolveKeyframeProblem(int max_iterations, KeyframeBaProblem* kp) {
  kp->inlier.clear();
  if (kp->problem.observations.empty()) return absl::OkStatus();
  optim::BaOptions bo;
  bo.max_iterations = max_iterations;
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<optim::BaSummary> summary = optim::BundleAdjust(kp->problem, bo);
  kp->stats.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!summary.ok()) return summary.status();
  kp->stats.iterations = summary->iterations;
  kp->stats.initial_rmse_px = summary->initial_rmse_px;
  kp->stats.final_rmse_px = summary->final_rmse_px;
  kp->inlier = std::move(summary->inlier);
  kp->solved = true;
  return absl::OkStatus();
}

void RemoveOutlierObservations(KeyframeBaProblem* kp, Map* map) {
  for (size_t i = 0; i < kp->observation_link.size(); ++i) {
    if (i >= kp->inlier.size() || kp->inlier[i]) continue;
    const auto& [pid, kf] = kp->observation_link[i];
    const MapPoint* p = map->point(pid);
    if (p == nullptr || !p->observations.count(kf)) continue;  // gone since
    map->EraseObservation(pid, kf);
    ++kp->stats.removed_observations;
  }
  for (int64_t pid : kp->point_id)
    if (map->point(pid) != nullptr) map->UpdatePoint(pid);
}

namespace {

// Bundle adjustment of the `local` keyframes' poses and the points they see,
// the `fixed` keyframes held; the map is updated (poses, points, outlier
// observations removed).
absl::StatusOr<LocalBaStats> AdjustKeyframes(const PinholeCamera& camera,
                                             const std::vector<int64_t>& local,
                                             const std::vector<int64_t>& fixed,
                                             const LocalBaOptions& o, int max_iterations,
                                             Map* map) {
  KeyframeBaProblem kp = BuildKeyframeProblem(camera, local, fixed, o, *map);
  if (absl::Status s = SolveKeyframeProblem(max_iterations, &kp); !s.ok()) return s;
  if (!kp.solved) return kp.stats;
  const optim::BaProblem& problem = kp.problem;
  for (size_t i = 0; i < kp.pose_keyframe.size(); ++i)
    if (!problem.poses[i].fixed) map->keyframe(kp.pose_keyframe[i])->T_cw = problem.poses[i].T_cw;
  for (size_t i = 0; i < kp.point_id.size(); ++i)
    map->point(kp.point_id[i])->p_w = problem.points[i].p_w;
  RemoveOutlierObservations(&kp, map);
  return kp.stats;
}

// Keyframes outside `local` that observe its keyframes' points, most shared
// first, at most `max_fixed`.
std::vector<int64_t> FixedKeyframes(const std::vector<int64_t>& local, int max_fixed,
                                    const Map& map) {
  const std::set<int64_t> local_set(local.begin(), local.end());
  std::map<int64_t, int> fixed_count;
  std::set<int64_t> seen;
  for (int64_t kf : local)
    for (int64_t pid : map.keyframe(kf)->map_points) {
      if (pid < 0 || map.point(pid) == nullptr || !seen.insert(pid).second) continue;
      for (const auto& obs : map.point(pid)->observations)
        if (!local_set.count(obs.first)) ++fixed_count[obs.first];
    }
  std::vector<std::pair<int, int64_t>> fixed_sorted;
  for (const auto& [id, n] : fixed_count) fixed_sorted.emplace_back(-n, id);
  std::sort(fixed_sorted.begin(), fixed_sorted.end());
  if (static_cast<int>(fixed_sorted.size()) > max_fixed) fixed_sorted.resize(max_fixed);
  std::vector<int64_t> fixed;
  for (const auto& [neg, kf] : fixed_sorted) fixed.push_back(kf);
  return fixed;
}

}  // namespace

absl::StatusOr<LocalBaStats> LocalBundleAdjust(const PinholeCamera& camera, int64_t keyframe_id,
                                               const LocalBaOptions& o, Map* map) {
  if (map->keyframe(keyframe_id) == nullptr)
    return absl::NotFoundError("local BA: no such keyframe");
  // Local keyframes: the keyframe and its best covisible ones.
  std::vector<int64_t> local = {keyframe_id};
  for (const auto& [id, w] : map->Covisible(keyframe_id, o.window_keyframes - 1)) local.push_back(id);
  return AdjustKeyframes(camera, local, FixedKeyframes(local, o.max_fixed_keyframes, *map), o,
                         o.max_iterations, map);
}

absl::StatusOr<KeyframeBaProblem> BuildWindowProblem(const PinholeCamera& camera,
                                                     int64_t keyframe_id, int num_keyframes,
                                                     const LocalBaOptions& o, const Map& map) {
  if (map.keyframe(keyframe_id) == nullptr)
    return absl::NotFoundError("window BA: no such keyframe");
  if (num_keyframes < 2) return absl::InvalidArgumentError("window BA: num_keyframes must be >= 2");
  // Free: the keyframe and the num_keyframes − 1 keyframes before it (by id).
  std::vector<int64_t> local;
  const auto& kfs = map.keyframes();
  for (auto it = kfs.find(keyframe_id);; --it) {
    local.push_back(it->first);
    if (static_cast<int>(local.size()) >= num_keyframes || it == kfs.begin()) break;
  }
  return BuildKeyframeProblem(camera, local, FixedKeyframes(local, o.max_fixed_keyframes, map), o,
                              map);
}

absl::StatusOr<LocalBaStats> WindowBundleAdjust(const PinholeCamera& camera, int64_t keyframe_id,
                                                int num_keyframes, const LocalBaOptions& o,
                                                int max_iterations, Map* map) {
  if (map->keyframe(keyframe_id) == nullptr)
    return absl::NotFoundError("window BA: no such keyframe");
  if (num_keyframes < 2) return absl::InvalidArgumentError("window BA: num_keyframes must be >= 2");
  if (max_iterations < 1) return absl::InvalidArgumentError("window BA: max_iterations must be >= 1");
  absl::StatusOr<KeyframeBaProblem> kp = BuildWindowProblem(camera, keyframe_id, num_keyframes, o, *map);
  if (!kp.ok()) return kp.status();
  if (absl::Status s = SolveKeyframeProblem(max_iterations, &*kp); !s.ok()) return s;
  if (!kp->solved) return kp->stats;
  for (size_t i = 0; i < kp->pose_keyframe.size(); ++i)
    if (!kp->problem.poses[i].fixed)
      map->keyframe(kp->pose_keyframe[i])->T_cw = kp->problem.poses[i].T_cw;
  for (size_t i = 0; i < kp->point_id.size(); ++i)
    map->point(kp->point_id[i])->p_w = kp->problem.points[i].p_w;
  RemoveOutlierObservations(&*kp, map);
  return kp->stats;
}

absl::StatusOr<LocalBaStats> GlobalBundleAdjust(const PinholeCamera& camera,
                                                const LocalBaOptions& o, int max_iterations,
                                                Map* map) {
  if (map->num_keyframes() < 2) return LocalBaStats{};
  if (max_iterations < 1) return absl::InvalidArgumentError("global BA: max_iterations must be >= 1");
  std::vector<int64_t> local;
  for (const auto& [id, kf] : map->keyframes()) local.push_back(id);
  const std::vector<int64_t> fixed = {local.front()};  // the oldest holds the gauge
  local.erase(local.begin());
  return AdjustKeyframes(camera, local, fixed, o, max_iterations, map);
}

}  // namespace signmap::vslam
