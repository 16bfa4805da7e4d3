// Loop closing for the monocular visual SLAM (ORB-SLAM's LoopClosing, run
// synchronously after local mapping of each keyframe):
//
//  1. Detection. The new keyframe's BoW vector (KeyFrame::bow) queries the
//     keyframe database (libs/bow, L1 score of paper 000 eq 23) with a filter
//     that drops the keyframe itself, its covisible keyframes and the last
//     `recent_keyframes` ones; candidates must score at least the lowest
//     score between the keyframe and its covisible keyframes (weight >=
//     covisible_min_weight). A candidate is accepted when its covisibility
//     group (it and its covisible keyframes) shares a keyframe with a group
//     of the previous keyframe's candidates over `consistency` consecutive
//     keyframes.
//  2. Verification, SE(3): the wheel odometry gives the map a metric scale,
//     so no Sim(3) is needed. The keyframe's keypoints are matched to the
//     candidate's map points by descriptor (Hamming <= max_distance, ratio
//     test); cv::solvePnPRansac gives the keyframe's pose in the candidate's
//     (older, less drifted) frame; motion-only refinement (pose_optimizer.h);
//     a projection search of the candidate group's points adds matches and
//     the pose is refined again; accepted with >= min_inliers inliers and a
//     correction within max_correction_m / max_correction_deg (wheel odometry
//     bounds the drift).
//  3. Correction. The keyframe and its covisible group are moved rigidly by
//     the correction (poses and the points they see); the candidate group's
//     points are projected into them and duplicates fused (the older point
//     is kept); the essential graph — consecutive keyframes (spanning chain),
//     covisibility edges with weight >= essential_min_weight (as before the
//     fusion), the loop edges (new connections made by the fusion) and the
//     wheel-odometry increments between consecutive keyframes (with local
//     BA's odometry noise model when its odometry_edges are on, else the
//     fixed odometry_edge_sigma_*) — is optimized with libs/optim's SE(3)
//     pose graph, the first keyframe fixed; each map point then moves with
//     its reference keyframe's correction, and the keyframes' odometry
//     priors move with their keyframe. Finally a local BA around the keyframe
//     (local_ba.h), or a full BA with global_ba_iterations > 0.
//
// Frames: poses T_cw (map → camera optical frame), points in `map` [m];
// the reported correction is T_map_new_map_old of the current keyframe
// (T_wc_new = correction · T_wc_old). Not thread-safe (one per tracker).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/bow/keyframe_database.h"
#include "libs/vslam/camera.h"
#include "libs/vslam/local_ba.h"
#include "libs/vslam/map.h"
#include "libs/vslam/matching.h"

namespace signmap::vslam {

struct LoopClosingOptions {
  // Off by default: with it on and a vocabulary given (the keyframe
  // database), every keyframe is checked for a loop.
  bool enabled = false;
  int min_keyframes = 12;          // map size before any detection
  int recent_keyframes = 30;       // candidates must be older than id − this
  int covisible_min_weight = 15;   // "connected" (ORB-SLAM: 15)
  int consistency = 3;             // consecutive consistent keyframes (ORB-SLAM: 3)
  int max_candidates = 10;         // BoW query results
  int min_keyframes_between_loops = 10;
  // Matching and geometric verification.
  int max_distance = kDescriptorLow;  // [bits]
  double ratio = 0.75;
  int min_matches = 20;            // descriptor matches before PnP
  double pnp_threshold_px = 4.0;
  int pnp_iterations = 300;
  int min_pnp_inliers = 15;
  double search_radius_px = 8.0;   // projection search with the PnP pose
  int loop_group_keyframes = 10;   // candidate + covisible keyframes searched / fused
  int min_inliers = 40;
  double max_correction_m = 3.0;
  double max_correction_deg = 20.0;
  // Correction.
  double fuse_radius_px = 4.0;     // × the level scale
  int essential_min_weight = 50;   // covisibility edges of the essential graph (ORB-SLAM: 100)
  // Edge standard deviations [m, rad]: visual edges (spanning chain,
  // covisibility, loop) and wheel-odometry edges between consecutive
  // keyframes (<= 0: none).
  double visual_edge_sigma_m = 0.05, visual_edge_sigma_rad = 0.01;
  double odometry_edge_sigma_m = 0.02, odometry_edge_sigma_rad = 0.05;
  int pose_graph_iterations = 20;
  bool local_ba_after = true;
  // Full BA (local_ba.h GlobalBundleAdjust: all keyframes and points, with
  // the odometry priors and edges) after the pose graph, this many
  // Levenberg–Marquardt iterations; replaces the local BA. 0 = off.
  int global_ba_iterations = 0;

  absl::Status Validate() const;  // INVALID_ARGUMENT "loop_closing.<field>: …"
};

struct LoopVerification {
  bool ok = false;
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();  // current keyframe, loop-consistent
  // Inlier matches (keypoint of the current keyframe, map point id).
  std::vector<std::pair<int, int64_t>> matches;
  int descriptor_matches = 0, pnp_inliers = 0, inliers = 0;
  std::string reason;  // why not ok
};

struct LoopCorrectionStats {
  int fused_points = 0;     // duplicates replaced by the loop's points
  int added_observations = 0;
  int moved_points = 0;
  int graph_nodes = 0, graph_edges = 0, loop_edges = 0;
  double initial_chi2 = 0, final_chi2 = 0;
  bool global_ba_ran = false;
  // Of the current keyframe: T_map_new_map_old.
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
};

struct LoopClosureEvent {
  bool checked = false;   // detection ran for this keyframe
  bool detected = false;  // a consistent candidate was verified
  bool closed = false;    // verification passed and the map was corrected
  int64_t keyframe_id = -1, loop_keyframe_id = -1;
  double bow_score = 0;
  int candidates = 0;           // BoW results after the filter
  int consistent_candidates = 0;
  int inliers = 0;
  double correction_m = 0, correction_deg = 0;  // size of `correction`
  LoopCorrectionStats correction_stats;
  double time_ms = 0;  // wall time of the whole step
  std::string reason;  // why no loop was closed (empty when closed)
};

// Geometric verification of `candidate_id` for `keyframe_id` (step 2).
absl::StatusOr<LoopVerification> VerifyLoopCandidate(const PinholeCamera& camera, const Map& map,
                                                     int64_t keyframe_id, int64_t candidate_id,
                                                     const LoopClosingOptions& options);

// Correction (step 3) from a successful verification. `ba` may be null (no
// local BA afterwards).
absl::StatusOr<LoopCorrectionStats> CorrectLoop(const PinholeCamera& camera, int64_t keyframe_id,
                                                int64_t candidate_id,
                                                const LoopVerification& verification,
                                                const LoopClosingOptions& options,
                                                const LocalBaOptions* ba, Map* map);

class LoopCloser {
 public:
  LoopClosingOptions options;

  // Detects, verifies and corrects a loop for the new keyframe `keyframe_id`
  // (its BoW vector must be filled and it may already be in `database`).
  // Without a database or a BoW vector nothing is done (reason says why).
  LoopClosureEvent ProcessKeyFrame(const PinholeCamera& camera, int64_t keyframe_id,
                                   const bow::KeyframeDatabase* database,
                                   const LocalBaOptions* ba, Map* map);
  void Reset();
  int loops_closed() const { return loops_closed_; }

 private:
  struct Group {
    std::set<int64_t> keyframes;
    int consistency = 0;
  };
  std::vector<Group> groups_;  // of the previous keyframe's candidates
  int64_t last_loop_keyframe_ = -1;
  int loops_closed_ = 0;
};

}  // namespace signmap::vslam
