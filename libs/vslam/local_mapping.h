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
  LoopClosingOptions loop_closing;  // off by default
};

struct LocalMappingStats {
  int new_points = 0;
  int culled_points = 0;
  bool ba_ran = false;
  LocalBaStats ba;
  bool scale_window_ran = false;
  LocalBaStats scale_window;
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
    loop_closer.Reset();
  }
  LoopCloser loop_closer;
};

}  // namespace signmap::vslam
