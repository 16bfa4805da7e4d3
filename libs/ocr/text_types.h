// Value types shared by the text detectors and recognizers of signmap::ocr.
//
// Coordinates are image pixels of the frame passed to the detector: x to the
// right, y down, origin at the top-left corner of the top-left pixel.
#pragma once

#include <array>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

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

// One word of a recognized line, located where the recognizer measured it
// in the crop it was given.
struct RecognizedWord {
  std::string text;  // UTF-8, no spaces
  // Horizontal extent in pixels of the crop passed to Recognize() (x to the
  // right, 0 = the crop's left edge): the word's ink spans columns
  // [x_begin_px, x_end_px). 0 <= x_begin_px < x_end_px <= crop width.
  float x_begin_px = 0.0f;
  float x_end_px = 0.0f;
  float confidence = 0.0f;  // [0, 1], of this word alone
};

// The text read from one line crop.
struct RecognizedText {
  std::string text;         // UTF-8; empty when nothing was read
  float confidence = 0.0f;  // [0, 1]; 0 when `text` is empty
  // The words of `text`, left to right, with their positions; joined by
  // single spaces they equal `text`. Empty when the engine measured no
  // positions (callers then fall back to an estimate, see SplitWords in
  // ocr_pipeline.h).
  std::vector<RecognizedWord> words = {};
};

}  // namespace signmap::ocr
