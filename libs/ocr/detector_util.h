// Helpers shared by the classical text detectors of signmap::ocr (morph,
// MSER, patch classifier, doorplate filter): input checks, box/quad
// conversions, reading-order sorting and non-maximum suppression.
//
// Thread safety: free functions without shared state.
#pragma once

#include <array>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/ocr/text_types.h"

namespace signmap::ocr {

// Checks a caller frame for a classical detector and returns it as 8-bit
// single-channel grey (BGR, BGRA and grey inputs accepted).
//   detector: the detector's name, used in error messages.
//   min_side_px: frames with a side shorter than this are rejected (a 1x1
//     frame cannot hold text and would break window-based features).
//   max_side_px: frames with a side longer than this are rejected.
// Errors: INVALID_ARGUMENT naming the field "image" for an empty frame, a
// side outside [min_side_px, max_side_px], a depth other than CV_8U or a
// channel count other than 1, 3 or 4.
absl::StatusOr<cv::Mat> PrepareGrey(const cv::Mat& image, std::string_view detector,
                                    int min_side_px, int max_side_px);

// As PrepareGrey, but returns 8-bit BGR (for the colour-based doorplate filter).
absl::StatusOr<cv::Mat> PrepareBgr(const cv::Mat& image, std::string_view detector, int min_side_px,
                                   int max_side_px);

// The corners of an axis-aligned box in TextRegion order (TL, TR, BR, BL).
std::array<cv::Point2f, 4> RectToQuad(const cv::Rect2f& box);

// The corners of a rotated rectangle in TextRegion order (the two leftmost
// corners form the left edge, the upper of each pair is on top; right for
// text rotated by less than 45°).
std::array<cv::Point2f, 4> RotatedRectToQuad(const cv::RotatedRect& rect);

// Sorts regions top to bottom (by the upper of the two top corners), then
// left to right, like DbPostProcess.
void SortReadingOrder(std::vector<TextRegion>* regions);

// Greedy non-maximum suppression of axis-aligned boxes: visits boxes by
// decreasing score and drops every box whose overlap with an already kept
// box exceeds `max_overlap`. Overlap is intersection over union, or, when
// `over_smaller` is true, intersection over the smaller box's area (which
// also removes boxes nested inside a kept one).
// Returns the indices of the kept boxes, by decreasing score.
std::vector<int> NonMaxSuppression(const std::vector<cv::Rect2f>& boxes,
                                   const std::vector<float>& scores, float max_overlap,
                                   bool over_smaller = false);

// Axis-aligned bounds of a region's quad [px] (exact, not rounded to pixels).
cv::Rect2f RegionBounds(const TextRegion& region);

// Intersection over union of two axis-aligned boxes (0 when both are empty).
float BoxIoU(const cv::Rect2f& a, const cv::Rect2f& b);

}  // namespace signmap::ocr
