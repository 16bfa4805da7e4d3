// What happens when a keyframe is inserted (ORB-SLAM's LocalMapping, run
// synchronously in the tracker's thread):
//  1. the frame's tracked map points get the keyframe as an observation;
//  2. recently created points are culled when they were found in fewer than
//     found_ratio of the frames that should have seen them, or when, two
//     keyframes after their creation, fewer than min_observations keyframes
//     observe them;
//  3. new points are triangulated between the keyframe and its best
//     covisible keyframes from epipolar-checked descriptor matches (eq 16 with
//     the positive-depth, reprojection and parallax tests of triangulation.h);
//  4. local bundle adjustment (local_ba.h) when available;
//  5. with wheel odometry, every scale_window_period keyframes the scale
//     window: BA of the last scale_window_keyframes keyframes (by id) with
//     their odometry edges, the keyframes before them fixed. Local BA's
//     fixed keyframes hold the visual scale (the 10 odometry edges of its
//     window, ~2 m, weigh ~1 % of scale); 50 keyframes (~9 m at 640×480,
//     0.5 m/s) of edges pin it to ~0.5 %. Without it the keyframe path was
//     up to 2.6 % short per 5 m on `loop` and office (SE(3) ATE 0.187 m / 0.144 m
//     against odometry 0.092 m / 0.104 m); with it 0.088 m / 0.040 m. 100
//     keyframes every 20 lost the scale once on office (ATE 1.96 m) in the
//     low-texture stretch at 34 s; it costs ~0.5-1.6 s per run at 640×480.
//     Seeds 2 / 3 (2026-12-14): office 40 m ATE 0.035 / 0.033 m with it,
//     0.118 / 0.055 m without (odometry 0.153 / 0.059 m); loop one lap
//     0.055 / 0.078 m with, 0.125 / 0.149 m without (odometry 0.538 /
//     0.321 m); keyframe path within 0.2 % of the truth's with it, 0.75-1.3 %
//     short without; no lost frames.
//     scale_window_deferred: the window is solved on a worker thread and
//     merged scale_window_merge_keyframes keyframes later (scale_window.h),
//     so tracking does not wait for it; deterministic.
// After that, the tracker calls CloseLoop (loop_closing.h) with its keyframe
// database: loop detection, SE(3) verification and pose-graph correction
// when options.loop_closing.enabled.
#pragma once

#include <cstdint>
#include <vector>

#include "libs/vslam/camera.h"
#include "libs/vslam/local_ba.h"
#include "libs/vslam/loop_closing.h"
#include "libs/vslam/map.h"
#include "libs/vslam/scale_window.h"
#include "libs/vslam/triangulation.h"

namespace signmap::vslam {

struct LocalMappingOptions {
  // Covisible keyframes to triangulate with (ORB-SLAM monocular: 20). 10
  // rather than 6 gives more baseline to points entering the view in turns.
  int triangulation_neighbours = 10;
  // Skip a neighbour when baseline / median scene depth is below this (too
  // little parallax to triangulate anything reliably).
  double min_baseline_depth_ratio = 0.01;
  TriangulationCheck triangulation;
  double found_ratio = 0.25;   // ORB-SLAM: 0.25
  int min_observations = 2;    // monocular ORB-SLAM: 2
  bool local_ba = true;        // run local BA when libs/optim is linked
  LocalBaOptions ba;
  // Scale window (step 5; with odometry edges and wheel odometry): every
  // scale_window_period keyframes, a BA of the last scale_window_keyframes
  // keyframes (local_ba.h WindowBundleAdjust), scale_window_iterations LM
  // iterations per round. Period 0 = off.
  int scale_window_period = 10;
  int scale_window_keyframes = 50;
  int scale_window_iterations = 5;
  // Deferred scale window (scale_window.h): the window is copied out of the
  // map and solved on a worker thread; its result is merged at the start of
  // the scale_window_merge_keyframes-th keyframe insertion after (1 ..
  // scale_window_period), the tracker's thread waiting only if the solve is
  // not done. false: solved in the tracker's thread (blocking). Off by
  // default (measured 2026-12-14, signmap-eval-vslam, 640x480, merge 5
  // keyframes later): SE(3) ATE office 40 m seeds 1/2/3 deferred 0.045 /
  // 0.036 / 0.038 m, synchronous 0.040 / 0.035 / 0.033 m (merge 2: seed 1
  // 0.047 m); loop (one lap) deferred 0.128 / 0.084 / 0.046 m, synchronous
  // seeds 2/3 0.055 / 0.078 m, odometry 0.092 / 0.538 / 0.321 m; seed 1
  // ended above odometry (cause not isolated; a guess: the frames tracked
  // between snapshot and merge see the uncorrected map). vslam_bench (hotel5, 200 frames): max keyframe-
  // frame CPU of the tracking thread 173 ms against 444 ms synchronous, the
  // tracker waited 0.15 ms in all for the worker.
  bool scale_window_deferred = false;
  int scale_window_merge_keyframes = 5;
  LoopClosingOptions loop_closing;  // off by default
};

struct LocalMappingStats {
  int new_points = 0;
  int culled_points = 0;
  bool ba_ran = false;
  LocalBaStats ba;
  // Synchronous: the window was solved at this keyframe. Deferred: a result
  // was merged at this keyframe (scale_window: its solve, time_ms on the
  // worker), and scale_window_started says a new solve started here.
  bool scale_window_ran = false;
  LocalBaStats scale_window;
  bool scale_window_started = false;
  double scale_window_wait_ms = 0;  // deferred: the tracker's wait for the worker (wall)
  LoopClosureEvent loop;  // filled by CloseLoop
};

// State kept between keyframes: the recently created points under probation.
struct LocalMapper {
  LocalMappingOptions options;
  std::vector<int64_t> recent_points;
  int keyframes_since_scale_window = 0;

  // `keyframe_id` was just added with its keypoints' map_points copied from
  // the tracked frame (but not yet registered as observations).
  LocalMappingStats ProcessKeyFrame(const PinholeCamera& camera, int64_t keyframe_id, Map* map);
  // Loop closing for the keyframe just processed (`database` may be null:
  // nothing is done). When the event says `closed`, keyframe poses, points
  // and odometry priors have moved by the correction (loop_closing.h).
  LoopClosureEvent CloseLoop(const PinholeCamera& camera, int64_t keyframe_id,
                             const bow::KeyframeDatabase* database, Map* map);
  void Reset() {
    recent_points.clear();
    keyframes_since_scale_window = 0;
    deferred_window.Discard();
    loop_closer.Reset();
  }
  LoopCloser loop_closer;
  DeferredScaleWindow deferred_window;  // scale_window_deferred
};

}  // namespace signmap::vslam
