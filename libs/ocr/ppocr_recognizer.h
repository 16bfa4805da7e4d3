// PpocrRecognizer: the PP-OCRv4 CTC line recognizer run through OpenCV dnn,
// with signmap's own greedy CTC decode.
//
// A line crop is resized to height 48 (aspect ratio kept) and padded with
// grey 127 on the right to the width of one of the fixed-width networks
// (ppocr_rec_v4_w<W>.onnx, OpenCV 4.6 cannot run the recognizer with a
// dynamic width); the smallest network at least as wide as the resized crop
// is used, and crops wider than the widest network are squeezed into it. The
// network outputs, per 8-pixel column, a probability for each of 6625
// classes: 0 = CTC blank, 1..6623 = lines of ppocr_keys_v1.txt, 6624 = space.
//
// The stock greedy decode drops word gaps ("Room512") and confuses 0/o
// (shared/notes/ocr-models.md); CtcGreedyDecode (ctc_decode.h) fixes both.
//
// Cost on one core (ocr_dnn_bench, 2.1 GHz): ~28 / ~55 / ~100 ms per crop
// for the 160 / 320 / 640 networks; loading all three with warm-up ~0.45 s.
// Create once per worker. OpenCV dnn uses cv::getNumThreads() threads (set
// in main.cc).
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <opencv2/dnn.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "libs/ocr/ctc_decode.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/text_recognizer.h"
#include "libs/ocr/text_types.h"

namespace signmap::ocr {

// Builds the PP-OCR charset: blank, then `keys` (one symbol per line of
// ppocr_keys_v1.txt), then a space. Errors: INVALID_ARGUMENT for empty keys.
absl::StatusOr<CtcCharset> MakePpocrCharset(std::vector<std::string> keys);

// Reads ppocr_keys_v1.txt (one UTF-8 symbol per line) into a charset.
// Errors: NOT_FOUND (with the set-up hint) or INVALID_ARGUMENT for a file
// that is empty.
absl::StatusOr<CtcCharset> LoadPpocrCharset(const std::string& keys_path);

struct PpocrRecognizerOptions {
  // Widths of the networks to load (files ppocr_rec_v4_w<W>.onnx, converted
  // by fetch_models.sh); each a multiple of 8. More widths cost memory and
  // load time (~12 MB, ~0.15 s each) and save inference time on short lines;
  // a crop resized to 48 px height is rarely wider than 640 (13:1).
  // Default: kPpocrDefaultRecWidths (160 ... 640, 6 networks; why none is
  // narrower: model_paths.h).
  std::vector<int> model_widths_px = PpocrDefaultRecWidths();
  CtcDecodeOptions decode;
  // Crops with a side longer than this are rejected (INVALID_ARGUMENT).
  int max_crop_side_px = 4096;  // > 0
  // Move each word's edges from the CTC steps (about one step, ~0.2 x the
  // text height, off) to the crop's ink within 1.5 steps (SnapWordsToInk,
  // word_ink.h). Only RecognizedText::words change, never the text.
  bool snap_words_to_ink = true;
  // Run each network once in Create() so that the first request does not pay
  // OpenCV's lazy initialisation.
  bool warm_up = true;

  absl::Status Validate() const;
};

// Thread safety: Recognize() may be called from several threads; calls that
// use the same network width are serialized on that network's mutex. For
// parallel recognition, create one PpocrRecognizer per worker thread.
class PpocrRecognizer final : public TextRecognizer {
 public:
  // Network input height in pixels.
  static constexpr int kInputHeightPx = 48;

  // Loads the keys and one network per configured width from `model_dir`
  // (usually ResolveModelDir()).
  // Errors: NOT_FOUND naming every missing file (with a hint to run
  // scripts/setup.sh); FAILED_PRECONDITION when OpenCV cannot load or run a
  // network or its class count does not match the keys; INVALID_ARGUMENT
  // for bad options.
  static absl::StatusOr<std::unique_ptr<PpocrRecognizer>> Create(
      const std::string& model_dir, const PpocrRecognizerOptions& options = {});

  std::string_view name() const override { return "ppocr_v4_ctc"; }

  // Reads the text with RecognizedText::words located in the crop: a word
  // spans the steps from its first symbol's first emission to its last
  // symbol's last emission, mapped back through the right padding and the
  // resize to crop columns (see StepSpanToCropPx), then (when
  // options.snap_words_to_ink) fitted to the ink near those edges.
  absl::StatusOr<RecognizedText> Recognize(const cv::Mat& line_crop_bgr,
                                           const RecognizeOptions& options) const override;

  // The class probabilities of one crop (T x C, CV_32FC1) — for tools that
  // decode differently or analyse confidences.
  absl::StatusOr<cv::Mat> ClassProbabilities(const cv::Mat& line_crop_bgr) const;

  // How a crop was placed on a network's input canvas.
  struct CanvasLayout {
    int crop_width_px = 0;     // the crop as given
    int resized_width_px = 0;  // its width on the canvas (height kInputHeightPx)
    int canvas_width_px = 0;   // the network's input width (grey padding after the crop)
  };
  // Probabilities and the layout they were computed on.
  absl::StatusOr<cv::Mat> ClassProbabilities(const cv::Mat& line_crop_bgr,
                                             CanvasLayout* layout) const;

  const CtcCharset& charset() const { return charset_; }
  const PpocrRecognizerOptions& options() const { return options_; }

 private:
  struct WidthNet {
    int width_px = 0;
    mutable absl::Mutex mutex;
    mutable cv::dnn::Net net ABSL_GUARDED_BY(mutex);
  };

  PpocrRecognizer(CtcCharset charset, std::vector<std::unique_ptr<WidthNet>> nets,
                  const PpocrRecognizerOptions& options);

  // Runs `net` on a 48 x net.width_px BGR canvas; returns T x C probabilities.
  absl::StatusOr<cv::Mat> RunNet(const WidthNet& net, const cv::Mat& canvas_bgr) const;

  const PpocrRecognizerOptions options_;
  const CtcCharset charset_;
  const std::vector<std::unique_ptr<WidthNet>> nets_;  // ascending width
};

// Maps the CTC steps [first_step, last_step] (inclusive) of a T-step output
// back to crop columns [*x_begin_px, *x_end_px): step t covers canvas
// columns [t, t + 1) * canvas_width / T; canvas columns beyond the resized
// crop are padding and clamp to the crop's right edge; the rest scale by
// crop_width / resized_width.
void StepSpanToCropPx(int first_step, int last_step, int num_steps,
                      const PpocrRecognizer::CanvasLayout& layout, float* x_begin_px,
                      float* x_end_px);

}  // namespace signmap::ocr
