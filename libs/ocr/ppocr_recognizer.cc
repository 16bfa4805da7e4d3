#include "libs/ocr/ppocr_recognizer.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/rectify.h"
#include "libs/ocr/word_ink.h"

namespace signmap::ocr {

absl::StatusOr<CtcCharset> MakePpocrCharset(std::vector<std::string> keys) {
  if (keys.empty()) return absl::InvalidArgumentError("PP-OCR charset: no keys");
  CtcCharset charset;
  charset.symbols.reserve(keys.size() + 2);
  charset.symbols.emplace_back();  // blank
  for (std::string& k : keys) charset.symbols.push_back(std::move(k));
  charset.symbols.emplace_back(" ");
  charset.blank_class = 0;
  charset.space_class = static_cast<int>(charset.symbols.size()) - 1;
  IndexDigitClasses(&charset);
  return charset;
}

absl::StatusOr<CtcCharset> LoadPpocrCharset(const std::string& keys_path) {
  RETURN_IF_ERROR(CheckModelFile(keys_path));
  std::ifstream in(keys_path);
  std::vector<std::string> keys;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    keys.push_back(std::move(line));
  }
  if (keys.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("PP-OCR keys file is empty: ", keys_path));
  }
  return MakePpocrCharset(std::move(keys));
}

absl::Status PpocrRecognizerOptions::Validate() const {
  if (model_widths_px.empty()) return absl::InvalidArgumentError("model_widths_px is empty");
  std::set<int> seen;
  for (int w : model_widths_px) {
    if (w < 8 || w > 4096 || w % 8 != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("model width ", w, " must be a multiple of 8 in [8, 4096]"));
    }
    if (!seen.insert(w).second) {
      return absl::InvalidArgumentError(absl::StrCat("model width ", w, " listed twice"));
    }
  }
  if (max_crop_side_px <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_crop_side_px must be > 0, got ", max_crop_side_px));
  }
  return decode.Validate();
}

PpocrRecognizer::PpocrRecognizer(CtcCharset charset, std::vector<std::unique_ptr<WidthNet>> nets,
                                 const PpocrRecognizerOptions& options)
    : options_(options), charset_(std::move(charset)), nets_(std::move(nets)) {}

absl::StatusOr<std::unique_ptr<PpocrRecognizer>> PpocrRecognizer::Create(
    const std::string& model_dir, const PpocrRecognizerOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  std::vector<int> widths = options.model_widths_px;
  std::sort(widths.begin(), widths.end());
  RETURN_IF_ERROR(ValidateModelDir(model_dir, PpocrModelFiles(widths)));
  ASSIGN_OR_RETURN(CtcCharset charset, LoadPpocrCharset(JoinModelPath(model_dir, kPpocrKeysFile)));

  std::vector<std::unique_ptr<WidthNet>> nets;
  for (int w : widths) {
    const std::string path = JoinModelPath(model_dir, PpocrRecModelFile(w));
    auto net = std::make_unique<WidthNet>();
    net->width_px = w;
    try {
      cv::dnn::Net loaded = cv::dnn::readNetFromONNX(path);
      loaded.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
      loaded.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
      absl::MutexLock lock(&net->mutex);
      net->net = std::move(loaded);
    } catch (const cv::Exception& e) {
      return absl::FailedPreconditionError(
          absl::StrCat("OpenCV dnn cannot load the text recognizer model ", path, " (", e.what(),
                       "); it must be converted by tools/ocr_models/convert_ppocr.py: re-run "
                       "scripts/setup.sh"));
    }
    nets.push_back(std::move(net));
  }
  std::unique_ptr<PpocrRecognizer> recognizer(
      new PpocrRecognizer(std::move(charset), std::move(nets), options));
  if (options.warm_up) {
    for (const auto& net : recognizer->nets_) {
      const cv::Mat canvas(kInputHeightPx, net->width_px, CV_8UC3, cv::Scalar::all(127));
      if (absl::StatusOr<cv::Mat> p = recognizer->RunNet(*net, canvas); !p.ok()) {
        return absl::FailedPreconditionError(
            absl::StrCat("text recognizer model ", PpocrRecModelFile(net->width_px), " in ",
                         model_dir, " does not run: ", p.status().message()));
      }
    }
  }
  return recognizer;
}

absl::StatusOr<cv::Mat> PpocrRecognizer::RunNet(const WidthNet& net,
                                                const cv::Mat& canvas_bgr) const {
  // PP-OCR recognizer normalisation: (pixel/255 - 0.5) / 0.5, BGR order.
  const cv::Mat blob = cv::dnn::blobFromImage(canvas_bgr, 1.0 / 127.5, cv::Size(),
                                              cv::Scalar::all(127.5), /*swapRB=*/false,
                                              /*crop=*/false, CV_32F);
  cv::Mat out;
  {
    absl::MutexLock lock(&net.mutex);
    try {
      net.net.setInput(blob);
      out = net.net.forward().clone();  // a view of the net's buffer otherwise
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("text recognizer inference failed: ", e.what()));
    }
  }
  const int num_classes = static_cast<int>(charset_.symbols.size());
  if (out.dims != 3 || out.size[0] != 1 || out.size[2] != num_classes || out.type() != CV_32F) {
    return absl::InternalError(
        absl::StrCat("text recognizer: unexpected output shape (expected [1, T, ", num_classes,
                     "]; do the keys match the model?)"));
  }
  return out.reshape(1, std::vector<int>{out.size[1], out.size[2]});
}

absl::StatusOr<cv::Mat> PpocrRecognizer::ClassProbabilities(const cv::Mat& line_crop_bgr) const {
  return ClassProbabilities(line_crop_bgr, nullptr);
}

absl::StatusOr<cv::Mat> PpocrRecognizer::ClassProbabilities(const cv::Mat& line_crop_bgr,
                                                            CanvasLayout* layout) const {
  ASSIGN_OR_RETURN(const cv::Mat crop, ToBgr8(line_crop_bgr, options_.max_crop_side_px));
  const double aspect = static_cast<double>(crop.cols) / crop.rows;
  int resized_w = std::max(1, static_cast<int>(std::ceil(kInputHeightPx * aspect)));
  // The narrowest network that holds the crop; the widest one squeezes it.
  const WidthNet* net = nets_.back().get();
  for (const auto& candidate : nets_) {
    if (candidate->width_px >= resized_w) {
      net = candidate.get();
      break;
    }
  }
  resized_w = std::min(resized_w, net->width_px);
  cv::Mat canvas(kInputHeightPx, net->width_px, CV_8UC3, cv::Scalar::all(127));
  const bool shrinking = crop.rows > kInputHeightPx;
  cv::resize(crop, canvas(cv::Rect(0, 0, resized_w, kInputHeightPx)),
             cv::Size(resized_w, kInputHeightPx), 0, 0,
             shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  if (layout != nullptr) *layout = {crop.cols, resized_w, net->width_px};
  return RunNet(*net, canvas);
}

absl::StatusOr<RecognizedText> PpocrRecognizer::Recognize(const cv::Mat& line_crop_bgr,
                                                          const RecognizeOptions& options) const {
  CanvasLayout layout;
  ASSIGN_OR_RETURN(const cv::Mat probabilities, ClassProbabilities(line_crop_bgr, &layout));
  ASSIGN_OR_RETURN(CtcDecoded decoded, CtcGreedyDecodeWords(probabilities, charset_,
                                                            options_.decode, options.digits_only));
  RecognizedText result = std::move(decoded.text);
  for (CtcWord& w : decoded.words) {
    RecognizedWord word;
    word.text = std::move(w.text);
    word.confidence = w.confidence;
    StepSpanToCropPx(w.first_step, w.last_step, probabilities.rows, layout, &word.x_begin_px,
                     &word.x_end_px);
    result.words.push_back(std::move(word));
  }
  if (options_.snap_words_to_ink && !result.words.empty()) {
    // One step in crop pixels.
    const float step_crop_px = static_cast<float>(layout.canvas_width_px) /
                               std::max(1, probabilities.rows) * layout.crop_width_px /
                               std::max(1, layout.resized_width_px);
    SnapWordsToInk(line_crop_bgr, 1.5f * step_crop_px, &result.words);
  }
  return result;
}

void StepSpanToCropPx(int first_step, int last_step, int num_steps,
                      const PpocrRecognizer::CanvasLayout& layout, float* x_begin_px,
                      float* x_end_px) {
  const float step_px = static_cast<float>(layout.canvas_width_px) / std::max(1, num_steps);
  const float to_crop =
      static_cast<float>(layout.crop_width_px) / std::max(1, layout.resized_width_px);
  const auto crop_x = [&](float canvas_x) {
    return std::clamp(canvas_x, 0.0f, static_cast<float>(layout.resized_width_px)) * to_crop;
  };
  *x_begin_px = crop_x(first_step * step_px);
  *x_end_px = crop_x((last_step + 1) * step_px);
}

}  // namespace signmap::ocr
