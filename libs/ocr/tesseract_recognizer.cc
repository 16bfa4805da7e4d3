#include "libs/ocr/tesseract_recognizer.h"

#include <tesseract/baseapi.h>
#include <tesseract/resultiterator.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "libs/ocr/rectify.h"

namespace signmap::ocr {
namespace {

int OddAtLeast3(double v) {
  int n = std::max(3, static_cast<int>(std::lround(v)));
  return n % 2 == 1 ? n : n + 1;
}

// Median of the outermost pixel ring: the background value of a crop.
uchar BorderMedian(const cv::Mat& grey) {
  std::vector<uchar> ring;
  ring.reserve(2 * (grey.cols + grey.rows));
  for (int x = 0; x < grey.cols; ++x) {
    ring.push_back(grey.at<uchar>(0, x));
    ring.push_back(grey.at<uchar>(grey.rows - 1, x));
  }
  for (int y = 0; y < grey.rows; ++y) {
    ring.push_back(grey.at<uchar>(y, 0));
    ring.push_back(grey.at<uchar>(y, grey.cols - 1));
  }
  std::nth_element(ring.begin(), ring.begin() + ring.size() / 2, ring.end());
  return ring[ring.size() / 2];
}

// Light text on a dark plate: after Otsu, most of the crop's border (the
// background) is dark. Such crops are inverted first so every binarization
// sees dark text on a light background.
bool IsLightOnDark(const cv::Mat& grey) {
  cv::Mat bin;
  cv::threshold(grey, bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  return BorderMedian(bin) < 128;
}

cv::Mat Sauvola(const cv::Mat& grey, int window) {
  cv::Mat f, mean, sq_mean;
  grey.convertTo(f, CV_32F);
  cv::boxFilter(f, mean, CV_32F, cv::Size(window, window), cv::Point(-1, -1), true,
                cv::BORDER_REPLICATE);
  cv::boxFilter(f.mul(f), sq_mean, CV_32F, cv::Size(window, window), cv::Point(-1, -1), true,
                cv::BORDER_REPLICATE);
  cv::Mat var = sq_mean - mean.mul(mean);
  cv::max(var, 0.0, var);
  cv::Mat stddev;
  cv::sqrt(var, stddev);
  constexpr float kK = 0.2f, kR = 128.0f;
  cv::Mat threshold = mean.mul(1.0f + kK * (stddev / kR - 1.0f));
  cv::Mat out;
  cv::compare(f, threshold, out, cv::CMP_GT);  // background (lighter) -> 255
  return out;
}

// Removes leading/trailing whitespace and collapses inner runs to one space.
std::string NormalizeSpaces(const std::string& text) {
  std::vector<std::string> words =
      absl::StrSplit(text, absl::ByAnyChar(" \t\n\r\f\v"), absl::SkipEmpty());
  return absl::StrJoin(words, " ");
}

// Tesseract's words of the last Recognize(), left to right, with their
// boxes in pixels of the image it read (x only) and their own confidences.
std::vector<RecognizedWord> WordBoxes(tesseract::TessBaseAPI& api) {
  std::vector<RecognizedWord> words;
  std::unique_ptr<tesseract::ResultIterator> it(api.GetIterator());
  if (it == nullptr || it->Empty(tesseract::RIL_WORD)) return words;
  do {
    std::unique_ptr<char[]> text(it->GetUTF8Text(tesseract::RIL_WORD));
    int left = 0, top = 0, right = 0, bottom = 0;
    if (text == nullptr ||
        !it->BoundingBox(tesseract::RIL_WORD, &left, &top, &right, &bottom)) {
      continue;
    }
    const std::string word = NormalizeSpaces(text.get());
    if (word.empty() || right <= left) continue;
    words.push_back({word, static_cast<float>(left), static_cast<float>(right),
                     std::clamp(it->Confidence(tesseract::RIL_WORD) / 100.0f, 0.0f, 1.0f)});
  } while (it->Next(tesseract::RIL_WORD));
  return words;
}

}  // namespace

std::string_view BinarizationName(Binarization b) {
  switch (b) {
    case Binarization::kGrey: return "grey";
    case Binarization::kOtsu: return "otsu";
    case Binarization::kOtsuInverted: return "otsu_inv";
    case Binarization::kAdaptiveMeanSmall: return "amean_s";
    case Binarization::kAdaptiveGaussianSmall: return "agauss_s";
    case Binarization::kAdaptiveMeanLarge: return "amean_l";
    case Binarization::kAdaptiveGaussianLarge: return "agauss_l";
    case Binarization::kSauvola: return "sauvola";
    case Binarization::kFixed: return "fixed";
  }
  return "?";
}

std::vector<Binarization> AllBinarizations() {
  return {Binarization::kGrey,
          Binarization::kOtsu,
          Binarization::kAdaptiveGaussianLarge,
          Binarization::kSauvola,
          Binarization::kAdaptiveMeanLarge,
          Binarization::kAdaptiveGaussianSmall,
          Binarization::kAdaptiveMeanSmall,
          Binarization::kFixed,
          Binarization::kOtsuInverted};
}

cv::Mat Binarize(const cv::Mat& grey, Binarization b) {
  const int h = grey.rows;
  cv::Mat out;
  switch (b) {
    case Binarization::kGrey:
      out = grey.clone();
      break;
    case Binarization::kOtsu:
      cv::threshold(grey, out, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
      break;
    case Binarization::kOtsuInverted:
      cv::threshold(grey, out, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
      break;
    case Binarization::kAdaptiveMeanSmall:
      cv::adaptiveThreshold(grey, out, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY,
                            OddAtLeast3(0.5 * h), 10);
      break;
    case Binarization::kAdaptiveGaussianSmall:
      cv::adaptiveThreshold(grey, out, 255, cv::ADAPTIVE_THRESH_GAUSSIAN_C, cv::THRESH_BINARY,
                            OddAtLeast3(0.5 * h), 10);
      break;
    case Binarization::kAdaptiveMeanLarge:
      cv::adaptiveThreshold(grey, out, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY,
                            OddAtLeast3(1.5 * h), 10);
      break;
    case Binarization::kAdaptiveGaussianLarge:
      cv::adaptiveThreshold(grey, out, 255, cv::ADAPTIVE_THRESH_GAUSSIAN_C, cv::THRESH_BINARY,
                            OddAtLeast3(1.5 * h), 10);
      break;
    case Binarization::kSauvola:
      out = Sauvola(grey, OddAtLeast3(h));
      break;
    case Binarization::kFixed:
      cv::threshold(grey, out, 128, 255, cv::THRESH_BINARY);
      break;
  }
  return out;
}

int CleanLineCrop(cv::Mat* grey, float edge_blob_max_height_ratio) {
  if (grey->empty() || grey->type() != CV_8UC1 || grey->rows < 8) return 0;
  cv::Mat ink;
  cv::threshold(*grey, ink, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(ink, labels, stats, centroids, 8, CV_32S);
  // The background grey: the median of the non-ink pixels.
  std::vector<uchar> paper;
  paper.reserve(grey->total());
  for (int y = 0; y < grey->rows; ++y) {
    const uchar* g = grey->ptr<uchar>(y);
    const uchar* k = ink.ptr<uchar>(y);
    for (int x = 0; x < grey->cols; ++x) {
      if (k[x] == 0) paper.push_back(g[x]);
    }
  }
  if (paper.empty()) return 0;
  std::nth_element(paper.begin(), paper.begin() + paper.size() / 2, paper.end());
  const uchar background = paper[paper.size() / 2];
  const int rows = grey->rows, cols = grey->cols;
  cv::Mat remove = cv::Mat::zeros(grey->size(), CV_8UC1);
  int removed = 0;
  for (int i = 1; i < n; ++i) {
    const int top = stats.at<int>(i, cv::CC_STAT_TOP);
    const int h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH);
    const bool at_top = top == 0, at_bottom = top + h == rows;
    // Cut by one horizontal edge and reaching only a little way in: part of
    // a neighbouring line or of the plate's edge.
    const bool edge_blob = at_top != at_bottom && h < edge_blob_max_height_ratio * rows;
    // A rule: long and thin.
    const bool rule = w > 0.6 * cols && h < 0.12 * rows;
    if (!edge_blob && !rule) continue;
    remove.setTo(255, labels == i);
    ++removed;
  }
  if (removed == 0) return 0;
  cv::dilate(remove, remove, cv::Mat(), cv::Point(-1, -1), 1);  // the anti-aliased rim too
  grey->setTo(background, remove);
  return removed;
}

absl::Status TesseractRecognizerOptions::Validate() const {
  if (language.empty()) return absl::InvalidArgumentError("language must not be empty");
  if (binarizations.empty()) return absl::InvalidArgumentError("binarizations must not be empty");
  if (!(early_accept_confidence >= 0.0f && early_accept_confidence <= 1.0f)) {
    return absl::InvalidArgumentError(
        absl::StrCat("early_accept_confidence must be in [0, 1], got ", early_accept_confidence));
  }
  if (min_line_height_px < 8 || max_line_height_px < min_line_height_px) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_line_height_px/max_line_height_px must satisfy 8 <= min <= max, got ",
                     min_line_height_px, "/", max_line_height_px));
  }
  if (!(padding_ratio >= 0.0f && padding_ratio <= 4.0f)) {
    return absl::InvalidArgumentError(
        absl::StrCat("padding_ratio must be in [0, 4], got ", padding_ratio));
  }
  if (!(digits_min_word_confidence >= 0.0f && digits_min_word_confidence <= 1.0f)) {
    return absl::InvalidArgumentError("digits_min_word_confidence must be in [0, 1]");
  }
  if (!(min_confidence >= 0.0f && min_confidence <= 1.0f)) {
    return absl::InvalidArgumentError("min_confidence must be in [0, 1]");
  }
  if (min_contrast < 0 || min_contrast > 255) {
    return absl::InvalidArgumentError("min_contrast must be in [0, 255]");
  }
  if (max_crop_side_px <= 0) return absl::InvalidArgumentError("max_crop_side_px must be > 0");
  if (!(edge_blob_max_height_ratio > 0.0f && edge_blob_max_height_ratio <= 1.0f)) {
    return absl::InvalidArgumentError("edge_blob_max_height_ratio must be in (0, 1]");
  }
  return absl::OkStatus();
}

std::string ResolveTessdataDir(const TesseractRecognizerOptions& options) {
  if (!options.tessdata_dir.empty()) return options.tessdata_dir;
  if (const char* env = std::getenv("TESSDATA_PREFIX"); env != nullptr && *env != '\0') return env;
  return kDefaultTessdataDir;
}

absl::StatusOr<std::unique_ptr<TesseractRecognizer>> TesseractRecognizer::Create(
    const TesseractRecognizerOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  const std::string dir = ResolveTessdataDir(options);
  for (const std::string& lang : std::vector<std::string>(absl::StrSplit(options.language, '+'))) {
    const std::string file = absl::StrCat(dir, "/", lang, ".traineddata");
    if (::access(file.c_str(), R_OK) != 0) {
      return absl::NotFoundError(absl::StrCat(
          "Tesseract data not found: ", file,
          " (folder from the tessdata option, else $TESSDATA_PREFIX, else ", kDefaultTessdataDir,
          "; on Debian install tesseract-ocr-", lang, ")"));
    }
  }
  auto api = std::make_unique<tesseract::TessBaseAPI>();
  if (api->Init(dir.c_str(), options.language.c_str(), tesseract::OEM_LSTM_ONLY) != 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("Tesseract Init failed for language ", options.language, " in ", dir));
  }
  api->SetPageSegMode(tesseract::PSM_SINGLE_LINE);
  // Tesseract prints layout statistics for tiny or blank crops to its debug
  // file (stderr by default); a service must not spam its log.
  api->SetVariable("debug_file", "/dev/null");
  return std::unique_ptr<TesseractRecognizer>(new TesseractRecognizer(std::move(api), options));
}

TesseractRecognizer::TesseractRecognizer(std::unique_ptr<tesseract::TessBaseAPI> api,
                                         const TesseractRecognizerOptions& options)
    : options_(options), api_(std::move(api)) {}

TesseractRecognizer::~TesseractRecognizer() {
  absl::MutexLock lock(&mutex_);
  api_->End();
}

RecognizedText TesseractRecognizer::ReadCandidate(const cv::Mat& padded, bool digits_only) const {
  api_->SetImage(padded.data, padded.cols, padded.rows, 1, static_cast<int>(padded.step));
  api_->SetSourceResolution(300);  // the crop has no DPI; silences "Invalid resolution"
  RecognizedText out;
  if (api_->Recognize(nullptr) != 0) return out;
  if (!digits_only) {
    std::unique_ptr<char[]> text(api_->GetUTF8Text());
    out.text = NormalizeSpaces(text ? text.get() : "");
    out.confidence = out.text.empty() ? 0.0f : std::clamp(api_->MeanTextConf() / 100.0f, 0.f, 1.f);
    out.words = WordBoxes(*api_);
    // Positions only when Tesseract's words make up exactly the text.
    std::vector<std::string> texts;
    for (const RecognizedWord& w : out.words) texts.push_back(w.text);
    if (absl::StrJoin(texts, " ") != out.text) out.words.clear();
    return out;
  }
  // Digits only. With the whitelist set on the whole line, Tesseract forces
  // "Room" into digits and reports confidence 0 for the line, so instead:
  // read the line normally, keep the words that contain a digit, and read
  // each of those again on its own rectangle with the digit whitelist.
  struct DigitWord {
    int left, top, right, bottom;
    float confidence;
  };
  std::vector<DigitWord> candidates;
  {
    std::unique_ptr<tesseract::ResultIterator> it(api_->GetIterator());
    if (it != nullptr) {
      do {
        std::unique_ptr<char[]> word(it->GetUTF8Text(tesseract::RIL_WORD));
        if (word == nullptr) continue;
        bool has_digit = false;
        for (const char* p = word.get(); *p != '\0'; ++p) {
          has_digit |= absl::ascii_isdigit(static_cast<unsigned char>(*p));
        }
        DigitWord w{};
        if (!has_digit || !it->BoundingBox(tesseract::RIL_WORD, &w.left, &w.top, &w.right,
                                           &w.bottom)) {
          continue;
        }
        w.confidence = it->Confidence(tesseract::RIL_WORD) / 100.0f;
        candidates.push_back(w);
      } while (it->Next(tesseract::RIL_WORD));
    }
  }
  float conf_sum = 0.0f;
  int kept = 0;
  api_->SetVariable("tessedit_char_whitelist", "0123456789");
  for (const DigitWord& w : candidates) {
    const int margin = std::max(2, (w.bottom - w.top) / 3);
    const int x0 = std::max(0, w.left - margin), y0 = std::max(0, w.top - margin);
    const int x1 = std::min(padded.cols, w.right + margin);
    const int y1 = std::min(padded.rows, w.bottom + margin);
    if (x1 <= x0 || y1 <= y0) continue;
    api_->SetRectangle(x0, y0, x1 - x0, y1 - y0);
    if (api_->Recognize(nullptr) != 0) continue;
    std::unique_ptr<char[]> text(api_->GetUTF8Text());
    std::string digits;
    for (const char* p = text ? text.get() : ""; *p != '\0'; ++p) {
      if (absl::ascii_isdigit(static_cast<unsigned char>(*p))) digits += *p;
    }
    const float conf = std::max(w.confidence, api_->MeanTextConf() / 100.0f);
    if (digits.empty() || conf < options_.digits_min_word_confidence) continue;
    out.text += digits;
    conf_sum += conf;
    ++kept;
    // The digits of all kept words are one word: from the first kept word's
    // box to the last one's (padded-candidate pixels; mapped by the caller).
    if (out.words.empty()) {
      out.words.push_back({"", static_cast<float>(w.left), 0.0f, 0.0f});
    }
    out.words.back().text += digits;
    out.words.back().x_end_px = static_cast<float>(w.right);
  }
  api_->SetVariable("tessedit_char_whitelist", "");
  out.confidence = kept > 0 ? std::clamp(conf_sum / kept, 0.0f, 1.0f) : 0.0f;
  if (!out.words.empty()) out.words.back().confidence = out.confidence;
  return out;
}

absl::StatusOr<RecognizedText> TesseractRecognizer::Recognize(
    const cv::Mat& line_crop_bgr, const RecognizeOptions& options) const {
  auto detailed = RecognizeDetailed(line_crop_bgr, options);
  if (!detailed.ok()) return detailed.status();
  return std::move(detailed->result);
}

absl::StatusOr<TesseractRecognizer::Detailed> TesseractRecognizer::RecognizeDetailed(
    const cv::Mat& line_crop_bgr, const RecognizeOptions& options) const {
  auto bgr = ToBgr8(line_crop_bgr, options_.max_crop_side_px);
  if (!bgr.ok()) return bgr.status();
  cv::Mat grey;
  try {
    cv::cvtColor(*bgr, grey, cv::COLOR_BGR2GRAY);
    const int h = grey.rows;
    const int target = std::clamp(h, options_.min_line_height_px, options_.max_line_height_px);
    if (target != h) {
      const double s = static_cast<double>(target) / h;
      const int w = std::max(1, static_cast<int>(std::lround(grey.cols * s)));
      if (w > options_.max_crop_side_px) {
        return absl::InvalidArgumentError(
            absl::StrCat("crop aspect ratio too extreme: ", grey.cols, "x", h));
      }
      cv::resize(grey, grey, cv::Size(w, target), 0, 0,
                 s > 1.0 ? cv::INTER_CUBIC : cv::INTER_AREA);
    }
    if (IsLightOnDark(grey)) cv::bitwise_not(grey, grey);
    if (options_.clean_crop_edges) CleanLineCrop(&grey, options_.edge_blob_max_height_ratio);
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("Tesseract pre-processing failed: ", e.what()));
  }
  const int pad = static_cast<int>(std::lround(options_.padding_ratio * grey.rows));
  double min_grey = 0, max_grey = 0;
  cv::minMaxLoc(grey, &min_grey, &max_grey);
  if (max_grey - min_grey < options_.min_contrast) return Detailed{};  // blank: nothing to read

  absl::MutexLock lock(&mutex_);
  Detailed best;
  bool have_best = false;
  for (Binarization b : options_.binarizations) {
    cv::Mat candidate;
    try {
      cv::Mat bin = Binarize(grey, b);
      cv::copyMakeBorder(bin, candidate, pad, pad, pad, pad, cv::BORDER_CONSTANT,
                         cv::Scalar(BorderMedian(bin)));
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("binarization ", std::string(BinarizationName(b)), " failed: ",
                                              e.what()));
    }
    RecognizedText read = ReadCandidate(candidate, options.digits_only);
    ++best.candidates_tried;
    if (!have_best || read.confidence > best.result.confidence) {
      best.result = std::move(read);
      best.binarization = b;
      have_best = true;
    }
    if (best.result.confidence >= options_.early_accept_confidence) break;
  }
  api_->Clear();
  if (best.result.text.empty() || best.result.confidence < options_.min_confidence) {
    best.result = RecognizedText{};
  }
  // Word boxes of the winning candidate: padded, rescaled pixels -> crop
  // pixels (remove the quiet zone, undo the rescale to `grey`'s size).
  const float to_crop = static_cast<float>(bgr->cols) / grey.cols;
  for (RecognizedWord& w : best.result.words) {
    const auto crop_x = [&](float x) {
      return std::clamp((x - pad) * to_crop, 0.0f, static_cast<float>(bgr->cols));
    };
    w.x_begin_px = crop_x(w.x_begin_px);
    w.x_end_px = crop_x(w.x_end_px);
  }
  if (std::any_of(best.result.words.begin(), best.result.words.end(),
                  [](const RecognizedWord& w) { return w.x_end_px <= w.x_begin_px; })) {
    best.result.words.clear();  // a box entirely in the quiet zone: no usable positions
  }
  return best;
}

}  // namespace signmap::ocr
