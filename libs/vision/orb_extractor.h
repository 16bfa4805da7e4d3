// ORB feature extraction (oFAST keypoints + rBRIEF descriptors, paper 000
// eqs 17–21) in the two variants compared by paper 002:
//
//   G-ORB  FAST with a fixed threshold (the usual empirical value, 20);
//   I-ORB  FAST with the adaptive threshold of paper 002 eq 2,
//            t = α · (1/n) Σ_i (I(x_i) − Ī)²,   α = 0.01,
//          i.e. α times the grey-level variance of the whole image (n is "the
//          total number of pixels of the image", so one t per image, used on
//          every pyramid level), clamped to [min_threshold, max_threshold],
//          with ORB-SLAM's low-texture fallback per grid cell (below).
//
// Low-texture cells (our adaptation, documented; the paper says nothing about
// them). Paper 002 builds on ORB-SLAM ("the same as the traditional ORB SLAM
// system [28]") and replaces its fixed FAST threshold (iniThFAST = 20) by eq
// 2. ORB-SLAM's extractor searches every grid cell that yields no corner at
// iniThFAST again at minThFAST = 7, i.e. at 7/20 = 0.35 of the threshold;
// I-ORB keeps that ratio: a cell of a level without a corner at eq 2's t is
// searched again at round(0.35 · t) (fallback_ratio). Without it eq 2
// starves the low-contrast regions of a high-variance image: on TUM fr1_rpy
// the image variance is 5,500–9,800 grey², t = 55–98 (60 after the clamp),
// and frame 0 keeps 39 keypoints in 10 of 48 80-px cells where G-ORB keeps
// 826 in 30 (orb_extractor_test.cc prints the figures of 13 frames). The
// ratio rather than ORB-SLAM's absolute 7 because at t = 60 a fallback of 7
// turns ~96 % of frame 0's keypoints into weak corners and costs matching
// accuracy (TUM fr1_rpy, 50 pairs at gap 1, share correct at 3 px: 66.7 %
// without a fallback, 59.0 % with 7, 60.8 % with the ratio; G-ORB 57.0 %),
// while the ratio already gives I-ORB G-ORB's tracking on the sequence (0
// LOST frames from frame 0, against 250 without a fallback). G-ORB keeps
// fallback_ratio = 0 (off), so its figures are those of a plain
// fixed-threshold ORB.
//
// Both variants share everything else so that a comparison isolates the
// threshold: an 8-level pyramid (scale 1.2), features per level in proportion
// to the level's linear size (as ORB-SLAM and cv::ORB), a grid distribution
// (FAST corners are bucketed into cells and taken round-robin, best FAST
// score first, so texture-rich cells cannot take all of a level's quota),
// orientation by the intensity centroid of the 31-px circular patch (eqs
// 17–20), and the 256-bit rBRIEF descriptor of OpenCV's ORB (its learned test
// pattern on the 7×7, σ = 2 smoothed level image, eq 21).
//
// Coordinates: keypoints are in level-0 pixels of the input image (x right,
// y down, pixel centres at integers), octave = pyramid level, size = 31 ·
// 1.2^octave, angle in degrees [0, 360). No undistortion is applied.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::vision {

// How the FAST threshold is chosen.
enum class FastThresholdMode {
  kFixed,              // G-ORB: OrbExtractorOptions::fixed_threshold
  kAdaptiveVariance,   // I-ORB: paper 002 eq 2, t = α · Var(I)
};

struct OrbExtractorOptions {
  // Keypoints wanted over all levels (ORB-SLAM's default for 640×480).
  int num_features = 1000;
  // Pyramid: level l is the image scaled by 1/scale_factor^l.
  float scale_factor = 1.2f;
  int num_levels = 8;
  // Side [px] of the grid cells in which FAST corners are bucketed, on every
  // level (ORB-SLAM uses 30 px cells); smaller spreads the points more evenly.
  int cell_size_px = 32;

  FastThresholdMode threshold_mode = FastThresholdMode::kFixed;
  // G-ORB's threshold [grey levels]: 20 is the customary value (cv::ORB's and
  // ORB-SLAM's iniThFAST default).
  int fixed_threshold = 20;
  // I-ORB's scale coefficient α of eq 2; paper 002 uses 0.01.
  double alpha = 0.01;
  // Clamp of the adaptive threshold [grey levels]. Eq 2 alone gives t ≈ 0 on
  // a nearly uniform image (every noise speck becomes a corner) and t > 100
  // on a high-contrast one (hardly any corner survives). Measured: the
  // simulator's corridors have variance ~500–1,000 (t ≈ 5–10, inside the
  // range); TUM fr1_rpy frames 5,500–9,800 (t ≈ 55–98), so the upper clamp
  // binds there and I-ORB runs at t = 60 (max_threshold = 254 gives eq 2
  // unclamped; see the "I-ORB no clamp" row of the evaluation).
  int min_threshold = 5;
  int max_threshold = 60;
  // Low-texture fallback: a grid cell of a level with no FAST corner at the
  // threshold t is searched again at round(fallback_ratio · t) when that is
  // at least fallback_floor (and below t). fallback_ratio 0 = off (G-ORB's
  // default); I-ORB: 0.35, ORB-SLAM's minThFAST / iniThFAST = 7 / 20. The
  // floor [grey levels] is ORB-SLAM's minThFAST itself, so the fallback
  // works only from t ≈ 20 (ORB-SLAM's own operating point) up: below, eq 2's
  // t is already low and a cell without a corner is blank. Measured on the
  // simulator's office corridor (t ≈ 8–10): a fallback of 7 there adds noise
  // corners on blank walls and the two-view initialization's points on a
  // true surface drop from 94.7 % to 89.2 % (initializer_test.cc).
  double fallback_ratio = 0.0;
  int fallback_floor = 7;

  // INVALID_ARGUMENT naming the field when a value is out of range
  // (num_features in [1, 100000], scale_factor in (1, 4], num_levels in
  // [1, 16], cell_size_px in [8, 512], thresholds in [1, 254] with
  // min ≤ max, fallback_ratio in [0, 1), fallback_floor in [1, 254], alpha
  // finite and > 0).
  absl::Status Validate() const;
};

// Features of one image.
struct OrbFeatures {
  std::vector<cv::KeyPoint> keypoints;  // level-0 pixels, see the file comment
  cv::Mat descriptors;                  // CV_8UC1, keypoints.size() × 32 (256 bits)
  int fast_threshold = 0;               // the threshold used [grey levels]
  int fallback_threshold = 0;           // the fallback threshold used (0: none) [grey levels]
  int fallback_keypoints = 0;           // keypoints from cells searched at it
  double image_variance = 0.0;          // grey-level variance of the image [grey²]
};

// Extracts ORB features. Implementations are immutable after construction:
// Extract is const and safe to call from several threads at once.
class OrbExtractor {
 public:
  virtual ~OrbExtractor() = default;

  // Features of `image` (CV_8UC1 grey or CV_8UC3 BGR, any size ≥ 64×64).
  // INVALID_ARGUMENT for an empty image, another type, or a smaller size. A
  // textureless image gives OK with no keypoints.
  virtual absl::StatusOr<OrbFeatures> Extract(const cv::Mat& image) const = 0;

  // "G-ORB" or "I-ORB" (from the options' threshold mode).
  virtual std::string Name() const = 0;

  virtual const OrbExtractorOptions& options() const = 0;
};

// An extractor for `options` (see FastThresholdMode); INVALID_ARGUMENT from
// options.Validate().
absl::StatusOr<std::unique_ptr<OrbExtractor>> CreateOrbExtractor(
    const OrbExtractorOptions& options);

// The G-ORB and I-ORB defaults: OrbExtractorOptions{} with threshold_mode
// kFixed (t = 20, no fallback) or kAdaptiveVariance (α = 0.01, fallback
// ratio 0.35).
OrbExtractorOptions GOrbExtractorOptions();
OrbExtractorOptions IOrbExtractorOptions();

// Grey-level variance (1/n) Σ (I(x_i) − Ī)² of a CV_8UC1 image [grey²]
// (population variance, as eq 2); 0 for an empty image.
double GreyVariance(const cv::Mat& grey);

// Paper 002 eq 2: round(α · variance), clamped to [min_threshold,
// max_threshold] of `options`.
int AdaptiveFastThreshold(double variance, const OrbExtractorOptions& options);

}  // namespace signmap::vision
