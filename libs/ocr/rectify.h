// Image preparation shared by the text detectors and recognizers:
// perspective rectification of a detected quad into an upright line crop
// with a quiet-zone margin (paper 003 §4.2; DESIGN.md "Text recognition"),
// and validation/conversion of caller images to 8-bit BGR.
//
// Thread safety: free functions without shared state.
#pragma once

#include <array>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::ocr {

struct RectifyOptions {
  // Quiet zone added on every side, as a fraction of the rectified text
  // height. It is taken from the image around the quad (not painted), so the
  // recognizer sees the real background. Tesseract wants about 0.5; the
  // PP-OCR recognizer reads the DB detector's (already unclipped) quads best
  // with a small one.
  float margin_ratio = 0.1f;  // >= 0
  // Height of the output crop in pixels, margins included; 0 keeps the
  // quad's own height (no resampling beyond the perspective warp). The
  // width follows the quad's aspect ratio.
  int output_height_px = 0;  // >= 0
  // Upper bound on the output side lengths, against degenerate quads.
  int max_side_px = 4096;  // > 0

  // OK, or INVALID_ARGUMENT naming the first field out of range.
  absl::Status Validate() const;
};

// Warps the quadrilateral `quad_px` of `image` (corners top-left, top-right,
// bottom-right, bottom-left in image pixels, as in TextRegion) to an upright
// rectangle plus margins. Parts of the margin outside the image repeat the
// border pixels.
//   image: any depth/channels; the output has the same type.
// Output size: width = longer of the top/bottom edges, height = longer of the
// left/right edges (each at least 1), plus 2·margin; scaled to
// output_height_px when set.
// Errors: INVALID_ARGUMENT for an empty image, non-finite corners, a quad
// with an edge shorter than 1 px, or a result larger than max_side_px.
absl::StatusOr<cv::Mat> RectifyQuad(const cv::Mat& image, const std::array<cv::Point2f, 4>& quad_px,
                                    const RectifyOptions& options = {});

// Where RectifyQuad puts a quad: for mapping positions found in the crop
// (e.g. word extents) back to image pixels.
struct RectifyGeometry {
  cv::Matx33d image_to_crop;  // homography, image px -> crop px
  cv::Size crop_size;         // the crop RectifyQuad returns [px]
  cv::Rect2f text_rect;       // the quad itself inside the crop (margins around it) [crop px]
};

// The geometry RectifyQuad(image, quad_px, options) uses, without warping.
// Errors: as RectifyQuad (bad options, non-finite or degenerate quad, too
// large a result).
absl::StatusOr<RectifyGeometry> ComputeRectifyGeometry(const std::array<cv::Point2f, 4>& quad_px,
                                                       const RectifyOptions& options = {});

// Contrast normalisation of a line crop: the grey values between the 2nd
// and 98th percentile of the crop's luminance are stretched linearly to
// 0..255 (the same gain and offset on every channel, so colours keep their
// order); a crop whose range is under 8 grey levels is returned unchanged
// (nothing to stretch but noise). For dark, flat crops (light falloff,
// vignetting) that the recognizers read with low confidence.
//   crop: 8-bit, 1 or 3 channels. Returns a new image of the same type.
cv::Mat StretchContrast(const cv::Mat& crop);

// Checks a caller image and returns it as 8-bit 3-channel BGR (grey and BGRA
// are converted; a BGR input is returned without copying).
//   max_side_px: inputs with a side longer than this are rejected.
// Errors: INVALID_ARGUMENT for an empty image, a side of 0 or > max_side_px,
// a depth other than 8-bit unsigned or a channel count other than 1, 3, 4.
absl::StatusOr<cv::Mat> ToBgr8(const cv::Mat& image, int max_side_px);

}  // namespace signmap::ocr
