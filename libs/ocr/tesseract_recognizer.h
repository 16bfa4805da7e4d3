// TesseractRecognizer: Tesseract 5 (LSTM) reading one line crop, with the
// multi-binarization scheme of paper 001 and a digits-only mode.
//
// Each crop is rescaled to a text height Tesseract reads well, converted to
// grey, and turned into several candidate images (grey as is, Otsu, inverted
// Otsu, adaptive mean and Gaussian thresholds at two block sizes, a
// Sauvola-like local threshold, a fixed threshold — nine, as in paper 001).
// Each candidate gets a white quiet zone of half the crop height on every
// side (Tesseract needs it; shared/notes/ocr-models.md) and is read with page
// segmentation mode 7 (a single line). The result with the highest mean word
// confidence (TessBaseAPI::MeanTextConf) wins; reading stops early once a
// candidate reaches `early_accept_confidence`, which is what keeps a clean
// crop at ~15 ms instead of ~9 × 15 ms.
//
// Digits-only mode reads the line normally, keeps the words that contain a
// digit and reads each of them again on its own rectangle with the LSTM's
// output restricted to 0-9 (tessedit_char_whitelist), so "Room 512" reads
// "512" and "S12" reads "512". (Whitelisting the whole line instead forces
// "Room" into digits and Tesseract then reports confidence 0.)
//
// Word positions (RecognizedText::words): Tesseract's own word boxes
// (ResultIterator at RIL_WORD) of the winning candidate, mapped back
// through the quiet zone and the rescale to columns of the given crop, with
// each word's own confidence; digits-only: one word from the first kept
// digit word's box to the last one's. No positions when Tesseract's words
// do not spell the line's text.
//
// Tesseract data: options.tessdata_dir, else $TESSDATA_PREFIX, else Debian's
// /usr/share/tesseract-ocr/5/tessdata; the folder must hold
// <language>.traineddata.
//
// Run the process with OMP_THREAD_LIMIT=1 (set before it starts): Tesseract's
// OpenMP threads otherwise fight OpenCV's and a line takes ~10x longer.
//
// Thread safety: NOT thread-safe. A TesseractRecognizer owns one
// tesseract::TessBaseAPI, which holds per-call state; Recognize() serializes
// concurrent calls on an internal mutex so sharing cannot crash, but for
// parallel reading create one instance per worker thread (EnginePool does).
// Loading (Init) takes ~130 ms: create once, never per request.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "libs/ocr/text_recognizer.h"
#include "libs/ocr/text_types.h"

namespace tesseract {
class TessBaseAPI;
}

namespace signmap::ocr {

// Debian's tessdata folder (package tesseract-ocr-eng).
inline constexpr char kDefaultTessdataDir[] = "/usr/share/tesseract-ocr/5/tessdata";

// The binarizations a TesseractRecognizer may try, in its default order
// (cheap and usually best first).
enum class Binarization {
  kGrey,              // the grey crop; Tesseract binarizes internally (Otsu)
  kOtsu,              // global Otsu threshold
  kOtsuInverted,      // Otsu, then inverted (light text on a dark plate)
  kAdaptiveMeanSmall,      // local mean, block ~0.5 x text height
  kAdaptiveGaussianSmall,  // local Gaussian mean, block ~0.5 x text height
  kAdaptiveMeanLarge,      // local mean, block ~1.5 x text height
  kAdaptiveGaussianLarge,  // local Gaussian mean, block ~1.5 x text height
  kSauvola,           // T = m (1 + k (s / 128 - 1)), k = 0.2, window ~ text height
  kFixed,             // fixed threshold 128 (clean, high-contrast plates)
};

// A short name for logs: "grey", "otsu", "otsu_inv", "amean_s", ...
std::string_view BinarizationName(Binarization b);

// All nine, in the default order.
std::vector<Binarization> AllBinarizations();

// Turns a grey 8-bit line crop into one candidate image (CV_8UC1, dark text
// on a light background for every mode except kOtsuInverted's purpose of
// flipping polarity). Exposed for tests and tools.
cv::Mat Binarize(const cv::Mat& grey, Binarization b);

// Paints, in a grey crop with dark text on a light background, the ink
// blobs that are not part of the line with the background grey (see
// TesseractRecognizerOptions::clean_crop_edges). Returns how many blobs were
// removed. Exposed for tests.
int CleanLineCrop(cv::Mat* grey, float edge_blob_max_height_ratio);

struct TesseractRecognizerOptions {
  // Folder holding <language>.traineddata; empty = $TESSDATA_PREFIX, else
  // kDefaultTessdataDir.
  std::string tessdata_dir;
  // Tesseract language(s), e.g. "eng" or "eng+deu".
  std::string language = "eng";
  // Candidates in the order tried. Empty is invalid.
  std::vector<Binarization> binarizations = AllBinarizations();
  // Stop trying candidates once one reaches this confidence [0, 1]. 1.0
  // tries all of them (paper 001's exhaustive scheme, ~9x slower); 0.85 was
  // where clean synthetic plates stopped after the first candidate.
  float early_accept_confidence = 0.85f;
  // Crops are scaled so that their height (before padding) lies in this
  // range [px]; Tesseract's LSTM reads ~30-60 px lines best and is slow on
  // huge ones.
  int min_line_height_px = 32;
  int max_line_height_px = 96;
  // Quiet zone added on every side, as a fraction of the (rescaled) crop
  // height. The notes measured 0.5 as fast and good.
  float padding_ratio = 0.5f;  // >= 0
  // Digits-only mode: digit words read below this confidence [0, 1] are
  // dropped.
  float digits_min_word_confidence = 0.5f;
  // The best candidate is reported as "nothing read" (empty text,
  // confidence 0) below this confidence [0, 1]: on blank or textured crops
  // Tesseract invents short strings with ~0.2-0.3.
  float min_confidence = 0.4f;
  // Crops whose grey values span less than this (max - min, 8-bit) hold no
  // text and are not read at all.
  int min_contrast = 24;  // [0, 255]
  // Crops with a side longer than this are rejected (INVALID_ARGUMENT).
  int max_crop_side_px = 4096;  // > 0
  // Before binarizing, paint over ink that does not belong to the line
  // (CleanLineCrop): blobs cut by the top or bottom edge of the crop that
  // reach less than `edge_blob_max_height_ratio` of its height into it (the
  // neighbouring line of a two-line plate, a plate's edge) and long thin
  // horizontal strokes (plate borders, underlines). A detector's loose quad
  // (DB unclips its boxes) brings such clutter in; Tesseract's line
  // segmentation then reads it as a second text line or as garbage glyphs.
  bool clean_crop_edges = true;
  float edge_blob_max_height_ratio = 0.4f;  // (0, 1]

  // OK, or INVALID_ARGUMENT naming the first bad field.
  absl::Status Validate() const;
};

// The data folder Create() uses for `options` (see the file comment).
std::string ResolveTessdataDir(const TesseractRecognizerOptions& options);

class TesseractRecognizer final : public TextRecognizer {
 public:
  // Initialises Tesseract (LSTM engine) for options.language.
  // Errors: INVALID_ARGUMENT for bad options; NOT_FOUND naming the missing
  // <language>.traineddata and the folder searched; FAILED_PRECONDITION
  // when Tesseract's Init fails on an existing file.
  static absl::StatusOr<std::unique_ptr<TesseractRecognizer>> Create(
      const TesseractRecognizerOptions& options = {});

  ~TesseractRecognizer() override;

  absl::StatusOr<RecognizedText> Recognize(const cv::Mat& line_crop_bgr,
                                           const RecognizeOptions& options) const override;
  std::string_view name() const override { return "tesseract"; }

  // Like Recognize(), also reporting which binarization won and how many
  // candidates were read (for tools and tests).
  struct Detailed {
    RecognizedText result;
    Binarization binarization = Binarization::kGrey;
    int candidates_tried = 0;
  };
  absl::StatusOr<Detailed> RecognizeDetailed(const cv::Mat& line_crop_bgr,
                                             const RecognizeOptions& options) const;

  const TesseractRecognizerOptions& options() const { return options_; }

 private:
  TesseractRecognizer(std::unique_ptr<tesseract::TessBaseAPI> api,
                      const TesseractRecognizerOptions& options);

  // Reads one padded candidate (general text, or digits as described above).
  RecognizedText ReadCandidate(const cv::Mat& padded, bool digits_only) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const TesseractRecognizerOptions options_;
  mutable absl::Mutex mutex_;
  const std::unique_ptr<tesseract::TessBaseAPI> api_ ABSL_PT_GUARDED_BY(mutex_);
};

}  // namespace signmap::ocr
