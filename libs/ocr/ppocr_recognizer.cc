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
namespace {

bool IsAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool IsAsciiUpper(char c) { return c >= 'A' && c <= 'Z'; }
bool IsAsciiDigit(char c) { return c >= '0' && c <= '9'; }

// "R0om" -> "Room", "5O2" -> "502". Neighbours are bytes; multi-byte UTF-8
// never matches the ASCII tests, so non-Latin text is left alone.
void FixZeroOConfusion(std::string& text) {
  for (size_t i = 1; i + 1 < text.size(); ++i) {
    const char l = text[i - 1];
    const char r = text[i + 1];
    if (text[i] == '0' && IsAsciiLetter(l) && IsAsciiLetter(r)) {
      text[i] = IsAsciiUpper(l) && IsAsciiUpper(r) ? 'O' : 'o';
    } else if ((text[i] == 'o' || text[i] == 'O') && IsAsciiDigit(l) && IsAsciiDigit(r)) {
      text[i] = '0';
    }
  }
}

}  // namespace

absl::StatusOr<CtcCharset> MakePpocrCharset(std::vector<std::string> keys) {
  if (keys.empty()) return absl::InvalidArgumentError("PP-OCR charset: no keys");
  CtcCharset charset;
  charset.symbols.reserve(keys.size() + 2);
  charset.symbols.emplace_back();  // blank
  for (std::string& k : keys) charset.symbols.push_back(std::move(k));
  charset.symbols.emplace_back(" ");
  charset.blank_class = 0;
  charset.space_class = static_cast<int>(charset.symbols.size()) - 1;
  for (char d = '0'; d <= '9'; ++d) {
    for (size_t c = 1; c < charset.symbols.size(); ++c) {
      if (charset.symbols[c].size() == 1 && charset.symbols[c][0] == d) {
        charset.digit_classes.push_back(static_cast<int>(c));
        break;
      }
    }
  }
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

absl::Status CtcDecodeOptions::Validate() const {
  if (!(space_probability_threshold > 0.0f && space_probability_threshold <= 1.0f)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "space_probability_threshold must be in (0, 1], got ", space_probability_threshold));
  }
  if (!(digit_min_probability >= 0.0f && digit_min_probability <= 1.0f)) {
    return absl::InvalidArgumentError(
        absl::StrCat("digit_min_probability must be in [0, 1], got ", digit_min_probability));
  }
  return absl::OkStatus();
}

namespace {

// One symbol of a greedy pass: its text, the maximum probability over its
// run (negative for a space inferred from a blank step) and the steps it
// spans.
struct Emitted {
  std::string text;
  float probability = 0.0f;
  int first_step = 0;
  int last_step = 0;
  bool is_space() const { return text == " "; }
};

// Greedy CTC over steps [begin, end). Restricted to the blank and the digits
// when `digits`; otherwise spaces come from the space class and from blank
// steps with p(space) above the threshold, at most one per gap, never first.
std::vector<Emitted> GreedyPass(const cv::Mat& probabilities, const CtcCharset& charset,
                                const CtcDecodeOptions& options, bool digits, int begin, int end) {
  const int num_classes = probabilities.cols;
  const int blank = charset.blank_class;
  const int space = charset.space_class;
  constexpr int kNone = -1;  // a step that emits nothing but breaks a run
  std::vector<Emitted> out;
  const auto last_is_space = [&out] { return out.empty() || out.back().is_space(); };
  int prev = kNone;
  for (int t = begin; t < end; ++t) {
    const float* row = probabilities.ptr<float>(t);
    int best = blank;
    if (digits) {
      for (int c : charset.digit_classes) {
        if (row[c] > row[best]) best = c;
      }
      if (best != blank && row[best] < options.digit_min_probability) {
        prev = kNone;
        continue;
      }
    } else {
      best = static_cast<int>(std::max_element(row, row + num_classes) - row);
    }
    if (best == blank) {
      if (!digits && space >= 0 && !last_is_space() &&
          row[space] > options.space_probability_threshold) {
        out.push_back({" ", -1.0f, t, t});
      }
      prev = blank;
      continue;
    }
    if (best == prev) {  // same symbol, same run
      out.back().probability = std::max(out.back().probability, row[best]);
      out.back().last_step = t;
      continue;
    }
    prev = best;
    if (best == space) {
      if (last_is_space()) {
        prev = kNone;  // an ignored space must not extend the previous run
        continue;
      }
      out.push_back({" ", row[best], t, t});
      continue;
    }
    out.push_back({charset.symbols[best], row[best], t, t});
  }
  while (!out.empty() && out.back().is_space()) out.pop_back();
  return out;
}

bool HasAsciiDigit(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](char c) { return IsAsciiDigit(c); });
}

}  // namespace

absl::StatusOr<CtcDecoded> CtcGreedyDecodeWords(const cv::Mat& probabilities,
                                                const CtcCharset& charset,
                                                const CtcDecodeOptions& options,
                                                bool digits_only) {
  RETURN_IF_ERROR(options.Validate());
  const int num_classes = static_cast<int>(charset.symbols.size());
  if (probabilities.type() != CV_32FC1 || probabilities.dims != 2 ||
      probabilities.cols != num_classes) {
    return absl::InvalidArgumentError(
        absl::StrCat("CtcGreedyDecode: expected T x ", num_classes, " CV_32FC1 probabilities"));
  }
  const std::vector<Emitted> symbols =
      GreedyPass(probabilities, charset, options, /*digits=*/false, 0, probabilities.rows);

  CtcDecoded decoded;
  std::vector<float> probs;  // every emitted symbol's, for the line confidence
  // Appends the symbols [first, last] of one pass as a word (or, digits-only,
  // to the single word), keeping their steps and probabilities.
  const auto add_word = [&](const std::vector<Emitted>& pass, size_t first, size_t last,
                            std::string text, CtcWord* into) {
    if (into == nullptr) {
      decoded.words.emplace_back();
      into = &decoded.words.back();
      into->first_step = pass[first].first_step;
    }
    into->text += text;
    into->last_step = pass[last].last_step;
    for (size_t k = first; k <= last; ++k) {
      if (pass[k].probability >= 0.0f) probs.push_back(pass[k].probability);
    }
  };
  std::vector<std::vector<float>> word_probs;  // per decoded.words entry
  size_t i = 0;
  while (i < symbols.size()) {
    if (symbols[i].is_space()) {
      // A space read from the space class counts toward the line's
      // confidence (one inferred from a blank step has probability -1).
      if (!digits_only && symbols[i].probability >= 0.0f) probs.push_back(symbols[i].probability);
      ++i;
      continue;
    }
    size_t j = i;
    std::string word;
    while (j < symbols.size() && !symbols[j].is_space()) word += symbols[j++].text;
    // Same result as fixing the whole line: the fix never looks across a
    // space.
    if (options.fix_zero_o_confusion) FixZeroOConfusion(word);
    const size_t before = probs.size();
    if (!digits_only) {
      add_word(symbols, i, j - 1, std::move(word), nullptr);
      word_probs.emplace_back(probs.begin() + before, probs.end());
    } else if (HasAsciiDigit(word)) {
      // Digits only: a word that reads as letters only ("Room", also "R0om"
      // after the 0/o fix) is dropped; a word with a digit ("512", "S12",
      // "5l2") is decoded again over its steps with the argmax restricted
      // to the digits, which turns the letter confusions into digits. The
      // digits of every such word form one word (the text has no spaces).
      const std::vector<Emitted> digits =
          GreedyPass(probabilities, charset, options, /*digits=*/true, symbols[i].first_step,
                     symbols[j - 1].last_step + 1);
      if (!digits.empty()) {
        std::string text;
        for (const Emitted& d : digits) text += d.text;
        CtcWord* into = decoded.words.empty() ? nullptr : &decoded.words.back();
        add_word(digits, 0, digits.size() - 1, std::move(text), into);
        if (word_probs.empty()) word_probs.emplace_back();
        word_probs.back().insert(word_probs.back().end(), probs.begin() + before, probs.end());
      }
    }
    i = j;
  }

  const auto mean = [](const std::vector<float>& v) {
    double sum = 0.0;
    for (float p : v) sum += p;
    return v.empty() ? 0.0f : std::clamp(static_cast<float>(sum / v.size()), 0.0f, 1.0f);
  };
  for (size_t w = 0; w < decoded.words.size(); ++w) {
    decoded.words[w].confidence = mean(word_probs[w]);
    if (!decoded.text.text.empty() && !digits_only) decoded.text.text += ' ';
    decoded.text.text += decoded.words[w].text;
  }
  if (!decoded.text.text.empty()) decoded.text.confidence = mean(probs);
  return decoded;
}

absl::StatusOr<RecognizedText> CtcGreedyDecode(const cv::Mat& probabilities,
                                               const CtcCharset& charset,
                                               const CtcDecodeOptions& options, bool digits_only) {
  ASSIGN_OR_RETURN(CtcDecoded decoded,
                   CtcGreedyDecodeWords(probabilities, charset, options, digits_only));
  return std::move(decoded.text);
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
