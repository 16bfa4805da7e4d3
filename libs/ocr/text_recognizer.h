// TextRecognizer: the interface of every line recognizer in signmap::ocr
// (DESIGN.md "Text recognition": Tesseract on padded crops, with a
// digits-only mode for room numbers, and the deep-learning recognizer).
//
// Input is one rectified, upright line of text (see rectify.h), not a
// whole frame. Implementations: PpocrRecognizer (ppocr_recognizer.h).
#pragma once

#include <opencv2/core/mat.hpp>
#include <string_view>

#include "absl/status/statusor.h"
#include "libs/ocr/text_types.h"

namespace signmap::ocr {

// Per-call recognition options.
struct RecognizeOptions {
  // Read only the digits 0-9 (room numbers): letters, punctuation and spaces
  // are never emitted, so a crop of "Room 512" reads "512".
  bool digits_only = false;
};

class TextRecognizer {
 public:
  virtual ~TextRecognizer() = default;

  // Reads the text of one line crop.
  //   line_crop_bgr: 8-bit image of one upright text line, BGR (1- and
  //                  4-channel images are converted), ideally with a small
  //                  quiet zone around the text. Not modified, not retained.
  // Returns the text (possibly empty) with a confidence in [0, 1].
  // Errors: INVALID_ARGUMENT for an empty, zero-size, oversized or wrongly
  // typed image; INTERNAL when the engine fails.
  //
  // Thread safety: as for TextDetector — one instance per worker thread
  // unless an implementation states otherwise.
  virtual absl::StatusOr<RecognizedText> Recognize(const cv::Mat& line_crop_bgr,
                                                   const RecognizeOptions& options) const = 0;

  // A short stable identifier, e.g. "ppocr_v4_ctc".
  virtual std::string_view name() const = 0;
};

}  // namespace signmap::ocr
