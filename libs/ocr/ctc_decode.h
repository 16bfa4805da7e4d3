// Greedy CTC decoding for line recognizers whose network outputs one row of
// class probabilities per time step (PpocrRecognizer, ppocr_recognizer.h):
// the charset description, the decode that keeps word gaps and fixes 0/o,
// and the digits-only decode for room numbers.
//
// Thread safety: free functions and value types without shared state.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/text_types.h"

namespace signmap::ocr {

// The output classes of a CTC recognizer.
struct CtcCharset {
  // symbols[c] is the UTF-8 text of class c; symbols[0] (the blank) is "".
  std::vector<std::string> symbols;
  int blank_class = 0;
  int space_class = -1;            // -1 when the charset has no space
  std::vector<int> digit_classes;  // the classes of "0".."9" that exist
  // digit_lookalike_classes[k]: the classes of symbols that a blurred or
  // small digit digit_classes[k] is commonly read as (kDigitLookAlikes:
  // "S" for 5, "O" for 0, ...), fullwidth forms included. Same size as
  // digit_classes (IndexDigitClasses fills both).
  std::vector<std::vector<int>> digit_lookalike_classes;
};

// For each digit 0-9, the ASCII symbols that look like it (space-separated):
// kDigitLookAlikes[d]. Letters a recognizer trained on general text reads
// where a degraded digit is ("S20" for 520, "5O7" for 507).
extern const char* const kDigitLookAlikes[10];

// Fills charset->digit_classes (the single-symbol classes "0".."9") and
// digit_lookalike_classes (each digit's fullwidth form and the ASCII and
// fullwidth forms of its kDigitLookAlikes) from charset->symbols and
// charset->space_class.
void IndexDigitClasses(CtcCharset* charset);

struct CtcDecodeOptions {
  // A blank step whose space probability exceeds this emits a space (once
  // per gap): PP-OCR often puts the word gap on blank steps, where a plain
  // argmax loses it.
  float space_probability_threshold = 0.1f;  // (0, 1]
  // Replace a "0" between two letters by "o" ("O" between capitals) and an
  // "o"/"O" between two digits by "0" (ASCII only).
  bool fix_zero_o_confusion = true;
  // Digits-only mode: inside a word that holds a digit, a step whose best
  // digit is below this probability emits nothing (it is punctuation, not a
  // weak digit).
  float digit_min_probability = 0.05f;  // [0, 1]
  // Digits-only mode: a digit's probability at a step is its own plus that
  // of its look-alike symbols (CtcCharset::digit_lookalike_classes) and
  // fullwidth form. Without it a blurred 5 whose mass is split between "S"
  // (0.30), "5" (0.22) and "$" loses to a "3" (0.37): the restricted argmax
  // sees only 0.22 for the 5.
  bool fold_digit_lookalikes = true;

  absl::Status Validate() const;
};

// Greedy CTC decode with the rules above.
//   probabilities: T x C, CV_32FC1, one row of class probabilities per step;
//                  C == charset.symbols.size().
//   digits_only:   the line is first decoded normally and split into words;
//                  words without a digit (after the 0/o fix) are dropped, the
//                  others are decoded again over their steps with the argmax
//                  restricted to the blank and the digits ("Room 512" ->
//                  "512", "S12" -> "512"), each digit scored with its
//                  look-alikes when options.fold_digit_lookalikes; the
//                  digits are concatenated without spaces.
// Runs of the same class collapse to one symbol unless a blank separates
// them. Leading/trailing spaces are trimmed, inner runs collapse to one.
// confidence = mean over emitted symbols of the maximum probability of their
// run, spaces inferred from blank steps excluded (0 for an empty text).
// Errors: INVALID_ARGUMENT on a shape mismatch or bad options.
absl::StatusOr<RecognizedText> CtcGreedyDecode(const cv::Mat& probabilities,
                                               const CtcCharset& charset,
                                               const CtcDecodeOptions& options, bool digits_only);

// One word of a CTC decode with the time steps (rows of `probabilities`)
// its symbols were emitted on: where the network saw it.
struct CtcWord {
  std::string text;         // UTF-8, no spaces (after the 0/o fix)
  int first_step = 0;       // first step of the run of its first symbol
  int last_step = 0;        // last step of the run of its last symbol (inclusive)
  float confidence = 0.0f;  // [0, 1] mean of its symbols' run maxima
};

struct CtcDecoded {
  RecognizedText text;         // as CtcGreedyDecode returns it (text.words empty)
  std::vector<CtcWord> words;  // left to right; joined by spaces = text.text
};

// CtcGreedyDecode, also returning the words with their steps. Digits-only:
// the digits of all kept words form ONE word (the text has no spaces), from
// the first digit's first step to the last digit's last step.
absl::StatusOr<CtcDecoded> CtcGreedyDecodeWords(const cv::Mat& probabilities,
                                                const CtcCharset& charset,
                                                const CtcDecodeOptions& options,
                                                bool digits_only);

}  // namespace signmap::ocr
