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

#include <array>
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

// --- Blur-tolerant plate cues and the text line of a plate (issue 3) ---
//
// A far doorplate under horizontal motion blur loses the dark side borders
// the filter above needs, and DB may find no text on it even in an upscaled
// window. Two plain image cues cover that case:
//   FindLightPlates: the plate as a light rectangle on the wall — pixels
//     brighter than their local background mean, grown into a filled,
//     rectangular blob of plate size (robust to horizontal blur: the bright
//     area and the top/bottom borders survive it);
//   PlateInkLines: the text lines inside a known plate quad — the plate is
//     warped to a canonical rectangle, its ink (pixels well below the plate
//     background) is projected onto rows, and each dense band of rows
//     becomes a line quad mapped back through the plate homography.

// The text lines inside a plate (frame px).
struct PlateInkOptions {
  // Canonical plate width the quad is warped to [px] (height by aspect).
  int canonical_width_px = 128;  // >= 32
  // Border margin left out on every side, fraction of the plate side.
  float border_margin = 0.12f;  // [0, 0.3]
  // Ink contrast: plate background (80th percentile of the interior) minus
  // the 3rd percentile must reach this [grey levels]; a pixel is ink when it
  // is darker than the background by max(min_ink_delta, ink_delta_ratio *
  // that contrast).
  double min_contrast = 30.0;  // > 0
  double min_ink_delta = 12.0;
  double ink_delta_ratio = 0.4;  // (0, 1)
  // A row belongs to a band when at least row_ink_fraction of its interior
  // pixels is ink
  // and at least row_peak_fraction of the densest row's (the gap between
  // two lines keeps a little ink: ascenders, descenders, blur).
  float row_ink_fraction = 0.12f;  // (0, 1)
  float row_peak_fraction = 0.3f;  // [0, 1)
  // Band limits, fractions of the interior: height, width, and the part of
  // the band's columns [first ink, last ink] that hold ink.
  float min_band_height = 0.1f, max_band_height = 0.8f;
  float min_band_width = 0.3f;
  float min_column_coverage = 0.5f;
  // Padding of a line quad, fraction of the band height (like the quiet
  // zone DB's unclipping leaves).
  float pad_ratio = 0.15f;  // [0, 1]
  int max_lines = 3;        // > 0

  absl::Status Validate() const;
};

// Lines of ink inside `plate` (TL, TR, BR, BL frame px) of the 8-bit grey
// frame `grey`, top to bottom; score = the band's mean ink fraction.
// Empty when the plate shows no line (too small, low contrast, no band).
// Errors: INVALID_ARGUMENT for a wrong grey type or bad options.
absl::StatusOr<std::vector<TextRegion>> PlateInkLines(const cv::Mat& grey,
                                                      const std::array<cv::Point2f, 4>& plate,
                                                      const PlateInkOptions& options = {});

// Mean chroma sqrt((Cr - 128)² + (Cb - 128)²) (OpenCV 8-bit YCrCb) of the
// pixels inside `quad` (frame px) of the 8-bit BGR frame `bgr`; 0 for a
// grey frame or a quad outside it. A white or grey plate is near 0.
double QuadChroma(const cv::Mat& bgr, const std::array<cv::Point2f, 4>& quad);

// Light rectangles that may be plates (frame px).
struct LightPlateOptions {
  // Local background: mean over a background_block_px square [px].
  int background_block_px = 41;  // odd, >= 3
  // A pixel is light when it exceeds its background by this [grey levels].
  double min_contrast = 8.0;  // > 0
  // Vertical closing [px] that rejoins the light strips above and below a
  // text line blur has spread over the whole plate width (1 disables).
  int bridge_px = 17;  // [1, 64]
  // Horizontal opening [px] after the bridge: removes the thin vertical
  // spurs the bridge grows from wall specks above and below a plate (they
  // made a blurred plate's blob 60 % taller than the plate and not
  // rectangular); light areas at least this wide survive (1 disables).
  int spur_px = 7;  // [1, 64]
  // A blob that is not rectangular enough is judged again without its
  // protrusions above and below: rows at its top and bottom end holding
  // less than trim_fraction of its widest row are cut off. Light wall
  // reaching through gaps in a blurred plate's bottom border grew two 8 px
  // wide legs under a 51 px plate (seed 5 f332: rectangularity 0.65 with
  // them, 0.85 without). 0 disables.
  float trim_fraction = 0.5f;  // [0, 1)
  // Blob limits: area of the filled outer contour [px²], width / height of
  // its minimum-area rectangle, and contour area / rectangle area.
  double min_area_px = 300.0, max_area_px = 12000.0;
  double min_aspect = 0.9, max_aspect = 2.6;
  double min_rectangularity = 0.75;  // (0, 1]
  // Plates are white or light grey: the mean chroma of the blob's light
  // pixels, sqrt((Cr - 128)² + (Cb - 128)²) in OpenCV's 8-bit YCrCb, must
  // not exceed this (simulator plates under the corridors' lights: <= 4; a
  // blue lamp highlight on an ICDAR 2015 photo: 64). 255 disables; grey
  // frames have chroma 0.
  double max_chroma = 10.0;  // [0, 255]
  // Blobs must contain a text line (PlateInkLines with these options).
  PlateInkOptions ink;

  absl::Status Validate() const;
};

// Light, rectangular, plate-sized blobs of the BGR/grey frame that contain
// an ink line; quads TL, TR, BR, BL of the blob's minimum-area rectangle,
// score = rectangularity. Errors: INVALID_ARGUMENT for a bad frame (sides
// under 16 px, see PrepareGrey) or options.
absl::StatusOr<std::vector<TextRegion>> FindLightPlates(const cv::Mat& image,
                                                        const LightPlateOptions& options = {});

}  // namespace signmap::ocr
