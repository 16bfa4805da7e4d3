// Relocalization of a frame against the keyframe map (ORB-SLAM's
// Tracking::Relocalization), used by the tracker when LOST and at the start
// of localization-only mode:
//  1. the frame's BoW vector queries the keyframe database (L1 score,
//     paper 000 eq 23) → the best `max_candidates` keyframes;
//  2. per candidate, the frame's keypoints are matched to the candidate's map
//     points by descriptor (Hamming ≤ max_distance, ratio test), only between
//     features filed under the same vocabulary node (direct index; all pairs
//     when the direct index is empty);
//  3. cv::solvePnPRansac on those 3D–2D matches (no prior), ≥ min_pnp_inliers;
//  4. motion-only refinement (pose_optimizer.h), then a projection search of
//     the candidate's local map (it and its covisible keyframes) with the
//     refined pose and a second refinement;
//  5. the candidate with the most final inliers wins if it has
//     ≥ min_inliers.
// Pixels are undistorted; poses T_cw (map → camera optical frame) [m].
// Pure function of its inputs (the map and database are only read).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "libs/bow/keyframe_database.h"
#include "libs/vslam/camera.h"
#include "libs/vslam/frame.h"
#include "libs/vslam/map.h"
#include "libs/vslam/matching.h"

namespace signmap::vslam {

struct RelocalizerOptions {
  int max_candidates = 10;            // BoW query results tried, best score first
  double min_score = 0.0;             // BoW candidates below this L1 score are skipped
  int min_matches = 15;               // descriptor matches needed before PnP
  int max_distance = kDescriptorLow;  // [bits], ORB-SLAM's TH_LOW
  double ratio = 0.75;                // best < ratio · second best
  double pnp_threshold_px = 4.0;
  int pnp_iterations = 300;
  int min_pnp_inliers = 15;
  double search_radius_px = 8.0;  // projection search with the PnP pose
  int local_keyframes = 10;       // candidate + covisible keyframes projected
  int min_inliers = 40;           // final inliers to accept

  absl::Status Validate() const;  // INVALID_ARGUMENT "relocalization.<field>: …"
};

struct RelocalizationResult {
  bool ok = false;
  int64_t keyframe_id = -1;  // the candidate that relocalized the frame (ok)
  double bow_score = 0.0;    // its L1 score
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();  // when ok
  int inliers = 0;                                         // final inliers of the best candidate
  int candidates = 0;                                      // keyframes returned by the BoW query
  std::string reason;                                      // why not ok (empty when ok)
};

// Relocalizes *frame (its keypoints, uv, descriptors, bow and bow_features
// must be filled; see ComputeFrameBow). On success frame->T_cw and
// frame->map_points are set to the relocalized pose and its inlier matches;
// otherwise frame->map_points are all -1. Errors: INVALID_ARGUMENT for bad
// options. "no candidates" etc. are not errors: ok = false with a reason.
absl::StatusOr<RelocalizationResult> Relocalize(const PinholeCamera& camera, const Map& map,
                                                const bow::KeyframeDatabase& database,
                                                const RelocalizerOptions& options, Frame* frame);

}  // namespace signmap::vslam
