// Matching-accuracy evaluation of G-ORB vs I-ORB (paper 002 Table 3) on image
// pairs with depth and exact or motion-capture poses: TUM RGB-D sequences and
// simulator renders.
//
// True correspondences. A keypoint at raw (distorted) pixel u_A of view A with
// depth z_A (optical-axis depth at the pixel nearest u_A) is back-projected
// through the inverse plumb_bob model (cv::undistortPoints) to the 3D point
// X_A = z_A · (x_n, y_n, 1) in A's optical frame, moved to B by
// T_B_A = T_world_B⁻¹ · T_world_A, and projected into B with the full plumb_bob
// model (as cv::projectPoints). Keypoints stay in raw pixels on both sides:
// distortion is removed on the way in and applied on the way out, so the
// comparison with B's keypoint is made where the detector saw it. A match
// (i → j) is correct at τ px when ‖π_B(X_B) − u_B,j‖ ≤ τ and the depth is
// consistent (below). The TUM convention: ground truth is T_world_camera of
// the RGB optical centre (README of fr1_rpy, TUM file-format page), and the
// depth images are registered to the RGB pixel grid.
//
// Depth validity (A). The depth at u_A must be finite, in [min_depth_m,
// max_depth_m], and its 3×3 neighbourhood must be complete and smooth (max −
// min ≤ depth_step_tolerance); a keypoint on a depth edge has no trustworthy
// depth (Kinect depth at silhouettes mixes foreground and background and is
// mis-registered by a few pixels). Matches without valid depth are excluded
// from the accuracy and counted (`no_depth`).
// Depth consistency (B). If B has a depth at the predicted pixel and it
// differs from the predicted depth by more than the tolerance, the point is
// occluded in B (or the depth was wrong): the match counts as wrong. Without
// depth in B the reprojection test alone decides. A prediction outside B or
// behind it also makes the match wrong (B's keypoint is in the image).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/vision/matcher.h"
#include "libs/vision/orb_extractor.h"

namespace signmap::vision {

// One image with depth and its pose.
struct RgbdView {
  cv::Mat image;    // CV_8UC3 BGR or CV_8UC1
  cv::Mat depth_m;  // CV_32FC1 optical-axis depth [m]; NaN, 0 or < 0 = no measurement
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  // optical frame
  double stamp_s = 0.0;
};

// Two views of one camera; the matching goes from a to b.
struct ViewPair {
  RgbdView a, b;
  std::string label;  // e.g. "tum 12->15" (for logs)
};

struct CorrespondenceOptions {
  double min_depth_m = 0.2;  // Kinect v1 gives nothing nearer than ~0.5 m
  double max_depth_m = 8.0;  // and nothing useful beyond ~5 m
  // Depth tolerance for both the 3×3 smoothness test at A and the
  // consistency test at B: abs + rel · z. Kinect v1 noise is σ ≈ 1.5 mm · z²;
  // 3 cm + 3 % passes its noise up to 5 m and catches any occlusion by an
  // object ≥ 3 cm in front.
  double depth_tolerance_abs_m = 0.03;
  double depth_tolerance_rel = 0.03;
};

// Where a pixel of view a lands in view b.
enum class CorrespondenceStatus {
  kNoDepth,    // no valid depth at the pixel in a: excluded from the accuracy
  kOutOfView,  // behind b or outside its image
  kOccluded,   // b's depth at the predicted pixel disagrees with the prediction
  kVisible,    // predicted pixel valid (b's depth agrees or is missing)
};

struct Correspondence {
  CorrespondenceStatus status = CorrespondenceStatus::kNoDepth;
  Eigen::Vector2d pixel_b = Eigen::Vector2d::Constant(NAN);  // raw pixel in b
  double depth_b_m = NAN;                                    // predicted depth in b
  bool depth_checked_b = false;                              // b had a depth there
};

// The true correspondence of raw pixel `pixel_a` of pair.a in pair.b (file
// comment). `intrinsics` is shared by both views.
Correspondence PredictCorrespondence(const ViewPair& pair, const CameraIntrinsics& intrinsics,
                                     const cv::Point2f& pixel_a,
                                     const CorrespondenceOptions& options = {});

// The verdict on one match.
struct MatchCheck {
  CorrespondenceStatus status = CorrespondenceStatus::kNoDepth;
  double error_px = NAN;  // ‖predicted − keypoint in b‖ when kVisible, else NaN
  // True when the match is correct at `threshold_px`.
  bool CorrectAt(double threshold_px) const {
    return status == CorrespondenceStatus::kVisible && error_px <= threshold_px;
  }
};

// Verdicts for `matches` (queryIdx into keypoints_a, trainIdx into
// keypoints_b). INVALID_ARGUMENT for an out-of-range index, uncalibrated
// intrinsics, or depth images that are not CV_32FC1 of the intrinsics' size.
absl::StatusOr<std::vector<MatchCheck>> CheckMatches(const ViewPair& pair,
                                                     const CameraIntrinsics& intrinsics,
                                                     const std::vector<cv::KeyPoint>& keypoints_a,
                                                     const std::vector<cv::KeyPoint>& keypoints_b,
                                                     const std::vector<cv::DMatch>& matches,
                                                     const CorrespondenceOptions& options = {});

// Ground-truth refinement for motion-capture poses. On fr1_rpy the mocap
// pose interpolated at the rgb stamp is off by up to ~0.5° between two frames
// (stamp jitter of a few ms at up to ~90°/s; a global offset does not help:
// the best constant offset, −5 ms, moves the median error by < 0.1 px), i.e.
// 3–6 px of systematic shift in some pairs, which would swamp a 3 px test.
// The refinement estimates the small rotation δR of view b that best aligns
// the predicted and observed bearings of SIFT matches (an independent
// detector/descriptor, ratio 0.7, so neither ORB variant is favoured):
// Kabsch on inliers at 10, 6, then 4 px, and sets T_world_b ← T_world_b · δR⁻¹.
struct GroundTruthRefinement {
  bool applied = false;          // false: too few SIFT inliers or |δR| too large
  int inliers = 0;               // SIFT matches within 4 px after refinement
  double correction_deg = 0.0;   // |δR|
  double median_error_before_px = NAN, median_error_after_px = NAN;  // of SIFT matches < 10 px
};
struct RefinementOptions {
  int min_inliers = 30;
  double max_correction_deg = 1.5;  // beyond this the mocap pose is left alone
};
GroundTruthRefinement RefineRotationWithSift(ViewPair* pair, const CameraIntrinsics& intrinsics,
                                             const RefinementOptions& options = {},
                                             const CorrespondenceOptions& correspondence = {});

// One extractor + matcher combination to evaluate.
struct MethodSpec {
  std::string name;  // row label, e.g. "I-ORB"
  OrbExtractorOptions extractor;
  MatcherOptions matcher;
};

// The G-ORB / I-ORB variants of the Table 3 comparison, with ablations:
//   G-ORB            t = 20, brute force + cross check
//   G-ORB bf         t = 20, brute force only (no cross check: "violent matching")
//   G-ORB ratio      t = 20, brute force + cross check + ratio 0.8
//   I-ORB eq2        adaptive t, brute force + cross check (no constraint)
//   I-ORB eq2+3      + geometric-characteristic constraint
//   I-ORB eq2+4-5    + affine-invariant constraint only
//   I-ORB            adaptive t + eq 3 + eqs 4–5 (paper 002)
//   I-ORB no clamp   the same with eq 2 unclamped above (max_threshold 254)
//   I-ORB no fallback  the same without the per-cell minThFAST fallback
//                    (eq 2 alone, as before; orb_extractor.h)
//   G-ORB+constr.    t = 20 + eq 3 + eqs 4–5 (constraints without eq 2)
std::vector<MethodSpec> Table3Methods(int k = 20);

struct MatchingStats {
  std::string method;
  int pairs = 0;
  int64_t keypoints = 0;     // summed over both frames of every pair
  int64_t rough_matches = 0; // before the I-ORB constraints
  int64_t matches = 0;       // the method's output
  int64_t no_depth = 0;      // excluded: no valid depth at A
  int64_t evaluated = 0;     // matches - no_depth
  std::vector<double> thresholds_px;  // as EvalOptions
  std::vector<int64_t> correct;       // per threshold
  double mean_fast_threshold = 0.0;   // over frames [grey levels]
  // Mean CPU time of this thread (CLOCK_THREAD_CPUTIME_ID: one core's work,
  // insensitive to other processes sharing the machine).
  double extract_ms_per_frame = 0.0;  // one Extract
  double match_ms_per_pair = 0.0;     // one Match
  double Accuracy(size_t threshold_index) const {  // correct / evaluated, [0, 1]; NaN if none
    return evaluated > 0 ? static_cast<double>(correct[threshold_index]) / evaluated : NAN;
  }
};

struct EvalOptions {
  std::vector<double> thresholds_px = {3.0, 5.0, 10.0};
  CorrespondenceOptions correspondence;
};

// Runs every method on every pair (single-threaded, in this thread; call
// cv::setNumThreads(1) first so that OpenCV does not spread work either).
// INVALID_ARGUMENT from the methods' options or malformed pairs.
absl::StatusOr<std::vector<MatchingStats>> EvaluateMatching(const std::vector<ViewPair>& pairs,
                                                            const CameraIntrinsics& intrinsics,
                                                            const std::vector<MethodSpec>& methods,
                                                            const EvalOptions& options = {});

// TUM "freiburg1" RGB calibration (TUM benchmark documentation; checked
// against data/tum_fr1_rpy/README.txt): 640×480, fx 517.3, fy 516.5,
// cx 318.6, cy 255.3, d = 0.2624 −0.9531 −0.0054 0.0026 1.1633.
CameraIntrinsics TumFreiburg1Intrinsics();

// `num_pairs` pairs (i, i + gap) of associated frames (rgb + depth) of the TUM
// sequence in `folder`, start frames evenly spread over the sequence. Poses
// are the ground truth interpolated (slerp / linear) at the rgb stamp; frames
// with no ground truth within 50 ms on both sides are skipped. NOT_FOUND /
// INVALID_ARGUMENT from the reader; INVALID_ARGUMENT for gap < 1 or
// num_pairs < 1; FAILED_PRECONDITION when the sequence is too short.
// `groundtruth_time_offset_s` is added to the rgb stamp before the
// ground-truth lookup (pose = ground truth at stamp + offset).
absl::StatusOr<std::vector<ViewPair>> LoadTumPairs(const std::string& folder, int num_pairs,
                                                   int gap, double groundtruth_time_offset_s = 0.0);

// Simulator pairs: robot poses along a built-in world's corridor (hotel5 by
// default), the second view moved by gap × (0.10 m forward, 0.03 m left,
// 3° yaw) — a robot at ~1.5 m/s and 45°/s seen at 15 Hz. Rendered with depth,
// kEasy degradations (noise, exposure jitter) and the default 640×480 fx 525
// pinhole; poses exact. `intrinsics` receives the camera used.
struct SimPairOptions {
  std::string world = "hotel5";
  int num_pairs = 50;
  int gap = 1;
  uint64_t seed = 7;
};
absl::StatusOr<std::vector<ViewPair>> RenderSimPairs(const SimPairOptions& options,
                                                     CameraIntrinsics* intrinsics);

// A Markdown table of `stats` (one row per method) with paper 002's Table 3
// figures beside (G-ORB 56.6 %, I-ORB 99.8 %).
// CPU time of the calling thread [ms] (for timings under machine load).
double ThreadCpuMs();

std::string MarkdownTable(const std::string& title, const std::vector<MatchingStats>& stats);

}  // namespace signmap::vision
