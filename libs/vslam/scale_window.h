// The deferred scale window (local_mapping.h step 5 with
// LocalMappingOptions::scale_window_deferred): the window BA's problem
// (local_ba.h BuildWindowProblem: poses, points, observations, odometry
// edges) is copied out of the map at keyframe K and solved on a worker
// thread while tracking goes on with the map as it is. At the
// merge_after_keyframes-th keyframe insertion after K, before that keyframe's
// local mapping, the tracker's thread joins the worker (waiting only if the
// solve is not done) and merges the result into the map:
//  * a keyframe k of the window: T_wc ← S_k · T_wc, S_k = T_wc(solved) ·
//    T_wc(snapshot)⁻¹ the solve's correction of k in `map` (a keyframe that
//    local BA moved since the snapshot keeps that motion on top);
//  * keyframes made since K (including the one being inserted, which the
//    tracker then follows): K's correction S_K;
//  * a point of the window: p ← p + (p_solved − p_snapshot);
//  * points made since: the correction of the keyframe that created them
//    (S_K for keyframes newer than K);
//  * observations the solve found outliers are removed (those still there).
// The merge point is counted in keyframes, never in time, and the solve
// sees only its copy: the same input gives the same map on every run, however
// long the solve takes on a loaded machine.
//
// Thread safety: all methods are called from the tracker's thread; the worker
// touches only the copied problem.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "libs/vslam/camera.h"
#include "libs/vslam/local_ba.h"
#include "libs/vslam/map.h"

namespace signmap::vslam {

struct ScaleWindowMerge {
  bool merged = false;   // a result was merged at this keyframe
  bool dropped = false;  // a result was due but dropped (stale, or the solve failed)
  LocalBaStats ba;       // the solve's figures (time_ms: on the worker)
  double wait_ms = 0;    // wall time the tracker's thread waited for the worker
  int moved_new_keyframes = 0, moved_new_points = 0;  // made since the snapshot
};

class DeferredScaleWindow {
 public:
  DeferredScaleWindow() = default;
  DeferredScaleWindow(const DeferredScaleWindow&) = delete;
  DeferredScaleWindow& operator=(const DeferredScaleWindow&) = delete;
  ~DeferredScaleWindow() { Discard(); }

  // Copies the window of `keyframe_id` (local_ba.h BuildWindowProblem) and
  // starts solving it (max_iterations per round); the result is merged at the
  // merge_after_keyframes-th following OnKeyFrame (>= 1). A result still
  // pending is dropped first. Errors of BuildWindowProblem are returned
  // (nothing starts).
  absl::Status Start(const PinholeCamera& camera, int64_t keyframe_id, int num_keyframes,
                     const LocalBaOptions& options, int max_iterations,
                     int merge_after_keyframes, const Map& map);
  bool pending() const { return pending_; }
  // Counts one keyframe insertion (the new keyframe is already in `map`); at
  // the merge point joins the worker and merges (see the file comment).
  ScaleWindowMerge OnKeyFrame(Map* map);
  // The map moved as a whole since the snapshot (a loop correction): the
  // result is dropped at its merge point instead of merged.
  void MarkStale() { stale_ = pending_; }
  // Joins the worker and drops any pending result (map reset, destruction).
  void Discard();

 private:
  void Merge(Map* map, ScaleWindowMerge* out);

  std::thread worker_;
  // Owned by the worker between Start and the join.
  KeyframeBaProblem problem_;
  absl::Status solve_status_;
  // Snapshot values of the problem's poses and points (for the corrections).
  std::vector<Eigen::Isometry3d> T_cw_snapshot_;
  std::vector<Eigen::Vector3d> p_snapshot_;
  int64_t newest_keyframe_ = -1;  // K
  int64_t max_point_id_ = -1;     // largest point id in the map at the snapshot
  int countdown_ = 0;
  bool pending_ = false;
  bool stale_ = false;
};

}  // namespace signmap::vslam
