// TextDetector: the interface of every text detector in signmap::ocr
// (DESIGN.md "Text detection": several detectors behind one interface,
// selectable per request and comparable on the same frames).
//
// Implementations: DbDetector (db_detector.h, PP-OCRv4 DB network). Classical
// detectors (morphological, MSER, ...) implement the same interface.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/ocr/text_types.h"

namespace signmap::ocr {

class TextDetector {
 public:
  virtual ~TextDetector() = default;

  // Finds text regions in a camera frame.
  //   bgr: 8-bit image, 3 channels in BGR order (1-channel grey and 4-channel
  //        BGRA are accepted and converted); any size up to the limits of the
  //        implementation. Not modified, not retained.
  // Returns the regions in image pixels of `bgr`, ordered top to bottom
  // (then left to right); an empty vector when there is no text.
  // Errors: INVALID_ARGUMENT for an empty, zero-size, oversized or
  // wrongly typed image; INTERNAL when the engine fails.
  //
  // Thread safety: unless an implementation states otherwise, use one
  // instance per worker thread; implementations must not crash when shared,
  // but may serialize concurrent calls.
  virtual absl::StatusOr<std::vector<TextRegion>> Detect(const cv::Mat& bgr) const = 0;

  // A short stable identifier for logs, metrics and request selection,
  // e.g. "ppocr_v4_db".
  virtual std::string_view name() const = 0;
};

}  // namespace signmap::ocr
