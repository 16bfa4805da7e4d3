// DoorplateDetector: the doorplate candidate filter of paper 003 §4.1 —
// "first the border color is selected in the YCrCb color space, and then the
// image is binarized with an adapted threshold, and preprocessed with
// closing and opening operations. Second, closed line contours are detected
// and approximated by simple polygons. Third, the aspect ratio ... has to be
// around 1.25" (15 x 12 cm plates).
//
// Here: a pixel is a border candidate when its YCrCb colour lies in the
// configured box AND it is darker than its neighbourhood (adaptive mean
// threshold); the mask is closed, then opened; every contour (outer and
// inner) is approximated by a polygon (Douglas-Peucker); convex
// quadrilaterals of plausible size whose width/height lies in the aspect
// range are plates. Each corner is refined by intersecting straight lines
// fitted to the contour points of the adjacent sides. Of nested duplicates
// (the outer and inner edge of one border) the larger is kept.
//
// The output quads are whole plates, not text lines: they are the input for
// RectifyQuad (rectify.h) and a recogniser, or a region of interest for a
// line detector. Cost at 640x480: ~3 ms.
//
// Thread safety: Detect() is const and keeps no state; share freely.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/text_detector.h"

namespace signmap::ocr {

struct DoorplateDetectorOptions {
  // Border colour box in YCrCb (OpenCV 8-bit: Y, Cr, Cb in [0, 255], neutral
  // grey at Cr = Cb = 128). The default is a dark neutral border, as on the
  // simulator's plates (RGB 60, 60, 60 on a 235, 235, 225 plate); measure
  // the histogram of your plates' borders (paper 003 Fig. 9) and set it.
  int y_min = 0, y_max = 130;  // 0 <= min <= max <= 255
  int cr_min = 116, cr_max = 140;
  int cb_min = 116, cb_max = 140;
  // Adaptive mean threshold: a pixel is "dark" when it is more than
  // adaptive_c below the mean of its adaptive_block_px neighbourhood.
  int adaptive_block_px = 21;  // odd, >= 3
  double adaptive_c = 5.0;
  // Square kernels of the closing (bridges gaps in the border) and of the
  // opening (removes specks); 1 disables a step. An opening wider than the
  // imaged border would erase it.
  int close_px = 5;  // >= 1
  int open_px = 2;   // >= 1
  // Douglas-Peucker tolerance as a fraction of the contour perimeter.
  double approx_epsilon = 0.03;  // (0, 0.5)
  // Plate width / height (mean of opposite sides). Paper 003: ~1.25 for
  // 15 x 12 cm; the simulator's office plates are 24 x 14 cm (1.71);
  // perspective changes it further.
  double min_aspect = 1.0;  // > 0
  double max_aspect = 2.2;  // >= min_aspect
  // Plate area limits: pixels, and fraction of the frame.
  double min_area_px = 400.0;      // > 0
  double max_area_fraction = 0.6;  // (0, 1]
  // Of two quads overlapping by more than this (intersection over the
  // smaller box), the smaller is dropped (the inner edge of a border).
  float duplicate_overlap = 0.8f;  // (0, 1]
  // Frames with a side longer than this are rejected (INVALID_ARGUMENT).
  int max_frame_side_px = 8192;  // >= 16

  absl::Status Validate() const;
};

class DoorplateDetector final : public TextDetector {
 public:
  // Errors: INVALID_ARGUMENT for bad options.
  static absl::StatusOr<std::unique_ptr<DoorplateDetector>> Create(
      const DoorplateDetectorOptions& options = {});

  // TextDetector::Detect, but the regions are plates (see the file comment).
  // Quads are the plate corners TL, TR, BR, BL (sub-pixel); score = polygon
  // area / minimum-area rectangle area (rectangularity), in [0, 1]. Frames
  // need sides of at least 16 px; grey frames have Cr = Cb = 128.
  absl::StatusOr<std::vector<TextRegion>> Detect(const cv::Mat& bgr) const override;
  std::string_view name() const override { return "doorplate"; }

  const DoorplateDetectorOptions& options() const { return options_; }

 private:
  explicit DoorplateDetector(const DoorplateDetectorOptions& options) : options_(options) {}
  const DoorplateDetectorOptions options_;
};

}  // namespace signmap::ocr
