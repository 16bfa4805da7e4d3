// Value types shared by the text detectors and recognizers of signmap::ocr.
//
// Coordinates are image pixels of the frame passed to the detector: x to the
// right, y down, origin at the top-left corner of the top-left pixel.
#pragma once

#include <array>
#include <opencv2/core/types.hpp>
#include <string>

namespace signmap::ocr {

// One detected text region (usually a line of text).
struct TextRegion {
  // Corners in image pixels, in reading order of the text: top-left,
  // top-right, bottom-right, bottom-left (clockwise on screen). The quad is
  // convex; for the DB detector it is a rotated rectangle.
  std::array<cv::Point2f, 4> quad_px;
  // Detector-specific confidence in [0, 1] (DB: mean text probability inside
  // the region before unclipping).
  float score = 0.0f;
};

// The text read from one line crop.
struct RecognizedText {
  std::string text;         // UTF-8; empty when nothing was read
  float confidence = 0.0f;  // [0, 1]; 0 when `text` is empty
};

}  // namespace signmap::ocr
