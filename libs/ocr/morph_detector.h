// MorphDetector: the classical morphological text detector (paper 000 §3.3,
// Table 1 "morphological": 7.4 boxes per image, Fig. 6(a)).
//
// Text is a dense cluster of short strokes. The detector computes a gradient
// image (morphological gradient, or Sobel magnitude), binarizes it with Otsu's
// threshold, closes it with a wide, flat kernel so that the strokes of a line
// merge into one blob, and turns every outer contour into a rotated box. Boxes
// that are too small, too tall for a text line, too sparse (few gradient
// pixels inside) or too large are dropped. Cheap (~3 ms at 640x480) and
// indiscriminate: door handles, frames and other textured structure pass too.
//
// Thread safety: Detect() is const and keeps no state; one instance may be
// shared by any number of threads.
#pragma once

#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/text_detector.h"

namespace signmap::ocr {

struct MorphDetectorOptions {
  enum class Gradient {
    kMorphological,  // dilate - erode with a 3x3 ellipse (orientation-free)
    kSobelX,         // |dI/dx| (3x3 Sobel): favours the vertical strokes of text
  };
  Gradient gradient = Gradient::kMorphological;
  // Closing kernel: wide and flat joins the characters of a line but not the
  // lines of a plate. 17x3 suits glyphs 10-60 px tall at 640x480.
  int close_width_px = 17;  // >= 1
  int close_height_px = 3;  // >= 1
  // A box is kept when its shorter side is at least min_height_px, its area is
  // at least min_area_px, its width/height is at least min_aspect (text lines
  // are wider than tall; 1.0 also keeps single wide glyph clusters), at least
  // min_fill of its pixels are gradient pixels after Otsu (before closing;
  // text ~0.3-0.6, smooth blobs less), and it covers at most max_area_fraction
  // of the frame.
  int min_height_px = 8;            // >= 1
  int min_area_px = 150;            // >= 1
  float min_aspect = 1.0f;          // > 0
  float min_fill = 0.25f;           // [0, 1]
  float max_area_fraction = 0.25f;  // (0, 1]
  // Frames with a side longer than this are rejected (INVALID_ARGUMENT).
  int max_frame_side_px = 8192;  // >= 16

  // OK, or INVALID_ARGUMENT naming the first field out of range.
  absl::Status Validate() const;
};

class MorphDetector final : public TextDetector {
 public:
  // Errors: INVALID_ARGUMENT for bad options.
  static absl::StatusOr<std::unique_ptr<MorphDetector>> Create(
      const MorphDetectorOptions& options = {});

  // TextDetector::Detect. Quads are minimum-area rectangles of the closed
  // blobs; score = the fill ratio of gradient pixels in the box, in [0, 1].
  // Frames need sides of at least 16 px.
  absl::StatusOr<std::vector<TextRegion>> Detect(const cv::Mat& bgr) const override;
  std::string_view name() const override { return "morph"; }

  const MorphDetectorOptions& options() const { return options_; }

 private:
  explicit MorphDetector(const MorphDetectorOptions& options) : options_(options) {}
  const MorphDetectorOptions options_;
};

}  // namespace signmap::ocr
