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
//  4. local bundle adjustment (local_ba.h) when available.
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
  LoopClosingOptions loop_closing;  // off by default
};

struct LocalMappingStats {
  int new_points = 0;
  int culled_points = 0;
  bool ba_ran = false;
  LocalBaStats ba;
  LoopClosureEvent loop;  // filled by CloseLoop
};

// State kept between keyframes: the recently created points under probation.
struct LocalMapper {
  LocalMappingOptions options;
  std::vector<int64_t> recent_points;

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
    loop_closer.Reset();
  }
  LoopCloser loop_closer;
};

}  // namespace signmap::vslam
