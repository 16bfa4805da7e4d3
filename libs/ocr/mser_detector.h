// MserDetector: maximally stable extremal regions grouped into text lines
// (paper 000 §3.3, Table 1: "MSER" 9.2 and "MSER + NMS" 6.9 boxes per image,
// Fig. 6(b, c)).
//
// cv::MSER finds dark-on-light and light-on-dark regions of the grey frame
// that stay stable over a range of thresholds. Regions shaped like glyphs
// (height, aspect and fill within limits) are character candidates. Candidates
// of similar height that sit side by side on the same line (vertical overlap,
// small horizontal gap) are chained into line boxes (union-find). With `nms`
// set, duplicate character boxes (the same glyph at several thresholds) are
// suppressed before grouping and overlapping line boxes after it, keeping the
// best-supported one — the "MSER + NMS" variant of the paper.
//
// Thread safety: Detect() is const; cv::MSER is created per call, so one
// instance may be shared by any number of threads.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/text_detector.h"

namespace signmap::ocr {

struct MserDetectorOptions {
  // cv::MSER parameters (OpenCV defaults except the areas): delta is the
  // threshold step over which a region must be stable; areas in pixels.
  int delta = 5;                // >= 1
  int min_area_px = 30;         // >= 1
  int max_area_px = 8000;       // > min_area_px; ~90 px glyphs
  float max_variation = 0.25f;  // > 0
  float min_diversity = 0.2f;   // [0, 1)
  // Character filter on each region's bounding box.
  int min_char_height_px = 8;    // >= 1
  int max_char_height_px = 120;  // >= min_char_height_px
  float min_char_aspect = 0.1f;  // width / height, > 0 ("1", "l" are narrow)
  float max_char_aspect = 2.0f;  // > min_char_aspect
  float min_char_fill = 0.15f;   // region pixels / box area, [0, 1]
  // Line grouping: two characters join when their heights differ by at most
  // this factor, their vertical extents overlap by at least this fraction of
  // the smaller height, and the horizontal gap is at most this many times
  // the larger height (a word space is ~0.3-0.5 em).
  float max_height_ratio = 1.8f;      // >= 1
  float min_vertical_overlap = 0.5f;  // (0, 1]
  float max_gap_per_height = 1.0f;    // >= 0
  // Lines with fewer distinct characters are dropped (after suppression of
  // duplicates when nms is set).
  int min_chars_per_line = 2;  // >= 1
  // Non-maximum suppression (the "mser_nms" detector): a character whose box
  // overlaps a larger kept one with IoU above char_nms_overlap is a duplicate
  // (the same glyph at another threshold); a line overlapping a line with
  // more characters by more than line_nms_overlap (intersection over the
  // smaller box) is dropped.
  bool nms = false;
  float char_nms_overlap = 0.5f;  // (0, 1]
  float line_nms_overlap = 0.5f;  // (0, 1]
  // Frames with a side longer than this are rejected (INVALID_ARGUMENT).
  int max_frame_side_px = 8192;  // >= 16

  // OK, or INVALID_ARGUMENT naming the first field out of range.
  absl::Status Validate() const;
};

class MserDetector final : public TextDetector {
 public:
  // Errors: INVALID_ARGUMENT for bad options.
  static absl::StatusOr<std::unique_ptr<MserDetector>> Create(
      const MserDetectorOptions& options = {});

  // TextDetector::Detect. Quads are axis-aligned line boxes; score =
  // n / (n + 2) for a line of n characters, in [0, 1). Frames need sides of
  // at least 16 px.
  absl::StatusOr<std::vector<TextRegion>> Detect(const cv::Mat& bgr) const override;
  // "mser", or "mser_nms" with options.nms.
  std::string_view name() const override { return options_.nms ? "mser_nms" : "mser"; }

  const MserDetectorOptions& options() const { return options_; }

 private:
  explicit MserDetector(const MserDetectorOptions& options) : options_(options) {}
  const MserDetectorOptions options_;
};

}  // namespace signmap::ocr
