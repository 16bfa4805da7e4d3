// The 12 text features of paper 001 §IV-B (footnote 3), computed on 10x10
// windows every 3 px, and the labelled patches used to train the patch
// classifier (patch_lr_detector.h).
//
// Per-pixel feature maps, on the grey frame I scaled to [0, 1]:
//   variance        V = S * (I - S * I)^2        local variance
//   edge strength   E = S * |D * I|              local edge density/strength
//   horizontal      H = |Dy * I| on short horizontal Canny edges, else 0
//   vertical        W = |Dx * I| on short vertical Canny edges, else 0
// where S is a normalised disk filter of radius disk_radius_px (the pixels of
// cv::getStructuringElement(MORPH_ELLIPSE, 2r+1), equal weights), D the 3x3
// Sobel operator scaled by 1/8 (so a 0→1 step gives |D * I| = 0.5 on the two
// pixels beside it), |D * I| the L2 gradient magnitude. A Canny edge pixel is
// horizontal when |Dy| >= |Dx|, vertical otherwise; "short" edges are
// 8-connected Canny components whose bounding box has no side longer than
// max_edge_length_px ("we keep only edges shorter than a fixed threshold, as
// these tend to be associated with text"). Borders are reflected (101).
//
// Window features, in this order: for each map (V, E, H, W) its max, min and
// mean over the window → 4 x 3 = 12 values.
//
// Thread safety: free functions without shared state.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::ocr {

inline constexpr int kNumPatchFeatures = 12;
using PatchFeatureVector = std::array<float, kNumPatchFeatures>;

// Names of the 12 features in order, e.g. "variance_max" (for the weights
// file comments and the tool's report).
const std::array<const char*, kNumPatchFeatures>& PatchFeatureNames();

struct PatchFeatureOptions {
  int window_px = 10;      // paper 001: 10x10 windows, >= 2
  int stride_px = 3;       // paper 001: "each 3 pixels apart", >= 1
  int disk_radius_px = 2;  // S; >= 1
  // Canny hysteresis thresholds on the 8-bit grey frame (OpenCV's L1
  // gradient of the unscaled 3x3 Sobel, i.e. up to 8 x 255 = 2040).
  double canny_low = 60.0;    // >= 0
  double canny_high = 160.0;  // >= canny_low
  // Edges longer than this (bounding-box side) are not text strokes: door
  // frames, plate borders, skirting.
  int max_edge_length_px = 48;  // >= 1

  // OK, or INVALID_ARGUMENT naming the first field out of range.
  absl::Status Validate() const;
};

// The four per-pixel maps, each CV_32FC1 of the frame's size.
struct PatchFeatureMaps {
  cv::Mat variance;
  cv::Mat edge_strength;
  cv::Mat horizontal_edges;
  cv::Mat vertical_edges;
};

// Computes the maps of an 8-bit grey frame.
// Errors: INVALID_ARGUMENT for bad options, or a frame that is not a
// non-empty CV_8UC1 with sides >= window_px.
absl::StatusOr<PatchFeatureMaps> ComputePatchFeatureMaps(const cv::Mat& grey,
                                                         const PatchFeatureOptions& options);

// Max, min and mean of each map over the window_px x window_px window whose
// top-left pixel is `top_left` (which must lie fully inside the maps).
PatchFeatureVector WindowFeatures(const PatchFeatureMaps& maps, cv::Point top_left, int window_px);

// Features of every window of the frame on the stride grid: window (c, r)
// has its top-left pixel at (c·stride_px, r·stride_px); cols = (width -
// window_px) / stride_px + 1, rows likewise. features is row-major.
struct PatchGrid {
  int cols = 0;
  int rows = 0;
  int stride_px = 0;
  int window_px = 0;
  std::vector<PatchFeatureVector> features;
  const PatchFeatureVector& at(int c, int r) const { return features[r * cols + c]; }
};
absl::StatusOr<PatchGrid> ComputePatchGrid(const cv::Mat& grey, const PatchFeatureOptions& options);

// A labelled training patch.
struct PatchSample {
  PatchFeatureVector features{};
  bool text = false;
};

// How windows of an annotated frame become training samples.
struct PatchSamplingOptions {
  // A window is text when at least this fraction of its pixels lies inside a
  // ground-truth quad, and background when none does; windows in between are
  // ambiguous and skipped.
  float min_text_coverage = 0.5f;  // (0, 1]
  // Per frame, at most this many of each class are kept (uniform random
  // subsample; 0 = all).
  int max_text_per_image = 600;
  int max_background_per_image = 1500;
  uint64_t seed = 1;

  absl::Status Validate() const;
};

// Samples of one frame with ground-truth text quads (image pixels, any
// corner order of a convex quad).
//   grey: CV_8UC1 frame.
// Errors: as ComputePatchGrid, or bad sampling options.
absl::StatusOr<std::vector<PatchSample>> ExtractPatchSamples(
    const cv::Mat& grey, const std::vector<std::array<cv::Point2f, 4>>& text_quads,
    const PatchFeatureOptions& features, const PatchSamplingOptions& sampling);

}  // namespace signmap::ocr
