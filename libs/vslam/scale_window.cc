#include "libs/vslam/scale_window.h"

#include <chrono>
#include <map>
#include <utility>

namespace signmap::vslam {

absl::Status DeferredScaleWindow::Start(const PinholeCamera& camera, int64_t keyframe_id,
                                        int num_keyframes, const LocalBaOptions& options,
                                        int max_iterations, int merge_after_keyframes,
                                        const Map& map) {
  if (max_iterations < 1)
    return absl::InvalidArgumentError("scale window: max_iterations must be >= 1");
  if (merge_after_keyframes < 1)
    return absl::InvalidArgumentError("scale window: merge_after_keyframes must be >= 1");
  Discard();
  absl::StatusOr<KeyframeBaProblem> kp =
      BuildWindowProblem(camera, keyframe_id, num_keyframes, options, map);
  if (!kp.ok()) return kp.status();
  problem_ = *std::move(kp);
  T_cw_snapshot_.clear();
  for (const auto& pose : problem_.problem.poses) T_cw_snapshot_.push_back(pose.T_cw);
  p_snapshot_.clear();
  for (const auto& point : problem_.problem.points) p_snapshot_.push_back(point.p_w);
  newest_keyframe_ = keyframe_id;
  max_point_id_ = map.points().empty() ? -1 : map.points().rbegin()->first;
  countdown_ = merge_after_keyframes;
  pending_ = true;
  stale_ = false;
  solve_status_ = absl::OkStatus();
  worker_ = std::thread([this, max_iterations] {
    solve_status_ = SolveKeyframeProblem(max_iterations, &problem_);
  });
  return absl::OkStatus();
}

void DeferredScaleWindow::Discard() {
  if (worker_.joinable()) worker_.join();
  pending_ = stale_ = false;
  countdown_ = 0;
}

ScaleWindowMerge DeferredScaleWindow::OnKeyFrame(Map* map) {
  ScaleWindowMerge out;
  if (!pending_ || --countdown_ > 0) return out;
  const auto t0 = std::chrono::steady_clock::now();
  if (worker_.joinable()) worker_.join();
  out.wait_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.ba = problem_.stats;
  pending_ = false;
  if (stale_ || !solve_status_.ok() || !problem_.solved) {
    out.dropped = true;
    stale_ = false;
    return out;
  }
  Merge(map, &out);
  out.ba = problem_.stats;  // with the removed observations
  out.merged = true;
  return out;
}

void DeferredScaleWindow::Merge(Map* map, ScaleWindowMerge* out) {
  const optim::BaProblem& solved = problem_.problem;
  // World-frame correction of each free keyframe: S = T_wc(solved) · T_wc(snapshot)⁻¹
  // = T_cw(solved)⁻¹ · T_cw(snapshot); applied as T_cw ← T_cw · S⁻¹.
  std::map<int64_t, Eigen::Isometry3d> correction;
  for (size_t i = 0; i < problem_.pose_keyframe.size(); ++i)
    if (!solved.poses[i].fixed)
      correction[problem_.pose_keyframe[i]] = solved.poses[i].T_cw.inverse() * T_cw_snapshot_[i];
  const auto newest = correction.find(newest_keyframe_);
  const Eigen::Isometry3d S_newest =
      newest != correction.end() ? newest->second : Eigen::Isometry3d::Identity();
  for (const auto& [id, S] : correction) {
    KeyFrame* kf = map->keyframe(id);
    if (kf != nullptr) kf->T_cw = kf->T_cw * S.inverse();
  }
  for (auto it = map->mutable_keyframes().upper_bound(newest_keyframe_);
       it != map->mutable_keyframes().end(); ++it) {
    it->second.T_cw = it->second.T_cw * S_newest.inverse();
    ++out->moved_new_keyframes;
  }
  for (size_t i = 0; i < problem_.point_id.size(); ++i) {
    MapPoint* p = map->point(problem_.point_id[i]);
    if (p != nullptr) p->p_w += solved.points[i].p_w - p_snapshot_[i];
  }
  for (auto it = map->mutable_points().upper_bound(max_point_id_);
       it != map->mutable_points().end(); ++it) {
    MapPoint& p = it->second;
    const auto c = correction.find(p.first_keyframe);
    const Eigen::Isometry3d& S = c != correction.end() ? c->second : S_newest;
    if (c == correction.end() && p.first_keyframe <= newest_keyframe_) continue;  // not moved
    p.p_w = S * p.p_w;
    ++out->moved_new_points;
  }
  RemoveOutlierObservations(&problem_, map);
  // Points made since: their normals and distance ranges follow the poses.
  for (auto it = map->mutable_points().upper_bound(max_point_id_);
       it != map->mutable_points().end(); ++it)
    map->UpdatePoint(it->first);
}

}  // namespace signmap::vslam
