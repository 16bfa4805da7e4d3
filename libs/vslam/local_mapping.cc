#include "libs/vslam/local_mapping.h"

#include <algorithm>

#include "libs/vslam/matching.h"

namespace signmap::vslam {
namespace {

double MedianDepth(const Map& map, const KeyFrame& kf) {
  std::vector<double> z;
  for (int64_t pid : kf.map_points) {
    if (pid < 0) continue;
    const MapPoint* p = map.point(pid);
    if (p != nullptr) z.push_back((kf.T_cw * p->p_w).z());
  }
  if (z.empty()) return -1;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

}  // namespace

LocalMappingStats LocalMapper::ProcessKeyFrame(const PinholeCamera& camera, int64_t kf_id,
                                               Map* map) {
  LocalMappingStats stats;
  KeyFrame* kf = map->keyframe(kf_id);
  if (kf == nullptr) return stats;
  // 0. Deferred scale window due at this keyframe: merged before anything
  // else (this keyframe follows its reference's correction, scale_window.h).
  if (deferred_window.pending()) {
    const ScaleWindowMerge m = deferred_window.OnKeyFrame(map);
    stats.scale_window_wait_ms = m.wait_ms;
    if (m.merged) {
      stats.scale_window_ran = true;
      stats.scale_window = m.ba;
    }
  }
  // 1. Register the tracked points' observations.
  const std::vector<int64_t> tracked = kf->map_points;
  std::fill(kf->map_points.begin(), kf->map_points.end(), -1);
  for (size_t i = 0; i < tracked.size(); ++i) {
    if (tracked[i] < 0 || map->point(tracked[i]) == nullptr) continue;
    if (map->point(tracked[i])->observations.count(kf_id)) continue;  // one keypoint per point
    map->AddObservation(tracked[i], kf_id, static_cast<int>(i));
    map->UpdatePoint(tracked[i]);
  }
  // 2. Cull recent points.
  std::vector<int64_t> keep;
  for (int64_t pid : recent_points) {
    MapPoint* p = map->point(pid);
    if (p == nullptr) continue;
    const int64_t age = kf_id - p->first_keyframe;
    if (p->FoundRatio() < options.found_ratio ||
        (age >= 2 && static_cast<int>(p->observations.size()) <= options.min_observations)) {
      map->ErasePoint(pid);
      ++stats.culled_points;
    } else if (age < 3) {
      keep.push_back(pid);
    }
  }
  recent_points = std::move(keep);
  // 3. Triangulate with covisible neighbours (the previous keyframe when the
  // covisibility graph gives none).
  std::vector<int64_t> neighbours;
  for (const auto& [id, w] : map->Covisible(kf_id, options.triangulation_neighbours))
    neighbours.push_back(id);
  if (neighbours.empty() && kf_id > 0 && map->keyframe(kf_id - 1) != nullptr)
    neighbours.push_back(kf_id - 1);
  for (int64_t nb_id : neighbours) {
    KeyFrame* nb = map->keyframe(nb_id);
    kf = map->keyframe(kf_id);
    if (nb == nullptr) continue;
    const double baseline = (kf->CameraCentre() - nb->CameraCentre()).norm();
    const double depth = MedianDepth(*map, *nb);
    if (depth > 0 && baseline / depth < options.min_baseline_depth_ratio) continue;
    for (const auto& [i, j] : SearchForTriangulation(camera, *kf, *nb)) {
      Eigen::Vector3d p_w;
      const double s1 = kf->pyramid.Sigma2(kf->keypoints[i].octave);
      const double s2 = nb->pyramid.Sigma2(nb->keypoints[j].octave);
      if (!TriangulateChecked(camera, kf->T_cw, nb->T_cw, kf->uv[i], nb->uv[j], s1, s2,
                              options.triangulation, &p_w))
        continue;
      MapPoint& p = map->AddMapPoint(p_w, kf->descriptors.row(i), kf_id);
      const int64_t pid = p.id;
      map->AddObservation(pid, kf_id, i);
      map->AddObservation(pid, nb_id, j);
      map->UpdatePoint(pid);
      recent_points.push_back(pid);
      ++stats.new_points;
    }
  }
  // 4. Local BA.
  if (options.local_ba) {
    absl::StatusOr<LocalBaStats> ba = LocalBundleAdjust(camera, kf_id, options.ba, map);
    if (ba.ok()) {
      stats.ba_ran = true;
      stats.ba = *ba;
    }
  }
  // 5. Scale window (odometry only).
  kf = map->keyframe(kf_id);
  if (options.local_ba && options.ba.odometry_edges && options.scale_window_period > 0 &&
      kf != nullptr && kf->has_odometry_prior &&
      ++keyframes_since_scale_window >= options.scale_window_period) {
    keyframes_since_scale_window = 0;
    if (options.scale_window_deferred) {
      stats.scale_window_started =
          deferred_window
              .Start(camera, kf_id, options.scale_window_keyframes, options.ba,
                     options.scale_window_iterations, options.scale_window_merge_keyframes, *map)
              .ok();
      return stats;
    }
    absl::StatusOr<LocalBaStats> w =
        WindowBundleAdjust(camera, kf_id, options.scale_window_keyframes, options.ba,
                           options.scale_window_iterations, map);
    if (w.ok()) {
      stats.scale_window_ran = true;
      stats.scale_window = *w;
    }
  }
  return stats;
}

LoopClosureEvent LocalMapper::CloseLoop(const PinholeCamera& camera, int64_t keyframe_id,
                                        const bow::KeyframeDatabase* database, Map* map) {
  loop_closer.options = options.loop_closing;
  LoopClosureEvent event = loop_closer.ProcessKeyFrame(camera, keyframe_id, database, &options.ba, map);
  // The correction moved the map under a pending window snapshot.
  if (event.closed) deferred_window.MarkStale();
  return event;
}

}  // namespace signmap::vslam
