// Word positions measured by the recognizers (RecognizedText::words, crop
// pixels) against the true ink extent of each rendered word (the pipeline's
// word quads: word_positions_pipeline_test.cc). The line "fill WOMMW 7" is
// where a split of the line in proportion to the characters is clearly
// wrong: narrow letters, wide ones, one digit (and both engines read it
// exactly; PP-OCR misreads "iii WWWWWW").
//
// Needs the converted PP-OCR models (scripts/setup.sh) and Debian's
// tesseract-ocr-eng data; like ocr_dnn_test it FAILS with a hint when they
// are missing (CI runs scripts/setup.sh first). Run with OMP_THREAD_LIMIT=1.
#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/freetype.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_join.h"
#include "gtest/gtest.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_pipeline.h"
#include "libs/ocr/ocr_test_util.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/tesseract_recognizer.h"

namespace signmap::ocr {
namespace {

// A word of a rendered line and the columns its ink covers [x0, x1) [px].
struct WordTruth {
  std::string text;
  float x0 = 0, x1 = 0;
};

struct WordLine {
  cv::Mat bgr;  // dark text on a light background
  std::string text;
  std::vector<WordTruth> words;
  cv::Rect ink;  // tight box of all the ink
};

// Draws the words one by one, `gap_px` of background between one word's ink
// and the next, and measures each word's ink on its own mask (exact).
WordLine RenderWordLine(const std::vector<std::string>& words, int text_height_px, int gap_px,
                        const std::string& font_file = "DejaVuSans.ttf") {
  cv::Ptr<cv::freetype::FreeType2> ft = cv::freetype::createFreeType2();
  ft->loadFontData(std::string(testing::kDejaVuDir) + font_file, 0);
  const int margin = text_height_px / 2;
  int width = 2 * margin;
  for (const std::string& w : words) {
    int baseline = 0;
    width += ft->getTextSize(w, text_height_px, -1, &baseline).width + gap_px;
  }
  WordLine line;
  line.bgr = cv::Mat(text_height_px * 2, width, CV_8UC3, cv::Scalar(226, 229, 231));
  int x = margin;
  const int baseline_y = margin + text_height_px * 4 / 5;
  for (const std::string& w : words) {
    cv::Mat mask = cv::Mat::zeros(line.bgr.size(), CV_8UC3);
    ft->putText(mask, w, {x, baseline_y}, text_height_px, cv::Scalar::all(255), -1, cv::LINE_AA,
                true);
    ft->putText(line.bgr, w, {x, baseline_y}, text_height_px, cv::Scalar(35, 30, 30), -1,
                cv::LINE_AA, true);
    cv::Mat grey;
    cv::cvtColor(mask, grey, cv::COLOR_BGR2GRAY);
    const cv::Rect box = cv::boundingRect(grey > 64);
    line.words.push_back({w, static_cast<float>(box.x), static_cast<float>(box.x + box.width)});
    line.ink = line.ink.area() == 0 ? box : (line.ink | box);
    x = box.x + box.width + gap_px;
  }
  line.text = absl::StrJoin(words, " ");
  return line;
}

Quad RectQuad(const cv::Rect& r) {
  return {cv::Point2f(r.x, r.y), cv::Point2f(r.x + r.width, r.y),
          cv::Point2f(r.x + r.width, r.y + r.height), cv::Point2f(r.x, r.y + r.height)};
}

double Iou1d(float a0, float a1, float b0, float b1) {
  const float inter = std::max(0.0f, std::min(a1, b1) - std::max(a0, b0));
  const float uni = std::max(a1, b1) - std::min(a0, b0);
  return uni > 0 ? inter / uni : 0.0;
}

// The crop-pixel word ranges of a proportional split of `line` over the ink
// box (what SplitWords does with a tight line quad): the baseline the
// measured positions must beat.
std::vector<std::pair<float, float>> ProportionalRanges(const WordLine& line) {
  const Quad q = RectQuad(line.ink);
  std::vector<std::pair<float, float>> out;
  for (const Word& w : SplitWords(line.text, q, 1.0f))
    out.push_back({w.quad_px[0].x, w.quad_px[1].x});
  return out;
}

const std::vector<std::string> kWords = {"fill", "WOMMW", "7"};

// Checks measured ranges against the truth: same words, IoU > 0.8 and both
// edges within `tolerance_px`. Also checks that the proportional split does
// NOT pass the same test (else the line would prove nothing).
void ExpectMatchesTruth(const RecognizedText& read, const WordLine& line, float tolerance_px,
                        const std::string& engine) {
  ASSERT_EQ(read.text, line.text) << engine;
  ASSERT_EQ(read.words.size(), line.words.size()) << engine << ": no word positions";
  for (size_t i = 0; i < line.words.size(); ++i) {
    const RecognizedWord& got = read.words[i];
    const WordTruth& truth = line.words[i];
    EXPECT_EQ(got.text, truth.text);
    const double iou = Iou1d(got.x_begin_px, got.x_end_px, truth.x0, truth.x1);
    EXPECT_GT(iou, 0.8) << engine << " \"" << truth.text << "\": measured [" << got.x_begin_px
                        << ", " << got.x_end_px << ") true [" << truth.x0 << ", " << truth.x1
                        << ")";
    EXPECT_NEAR(got.x_begin_px, truth.x0, tolerance_px) << engine << " \"" << truth.text << "\"";
    EXPECT_NEAR(got.x_end_px, truth.x1, tolerance_px) << engine << " \"" << truth.text << "\"";
    EXPECT_GT(got.confidence, 0.3f) << engine << " \"" << truth.text << "\"";
    EXPECT_LE(got.confidence, 1.0f);
  }
  const auto proportional = ProportionalRanges(line);
  double worst = 1.0;
  for (size_t i = 0; i < line.words.size(); ++i) {
    worst = std::min(worst, Iou1d(proportional[i].first, proportional[i].second, line.words[i].x0,
                                  line.words[i].x1));
  }
  EXPECT_LT(worst, 0.8) << "the proportional split would pass too: the line tests nothing";
}

class OcrWordPositionsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto ppocr = PpocrRecognizer::Create(ResolveModelDir());
    if (ppocr.ok()) {
      ppocr_ = std::move(ppocr).value().release();
    } else {
      *load_error_ += ppocr.status().ToString() + "; ";
    }
    auto tess = TesseractRecognizer::Create();
    if (tess.ok()) {
      tesseract_ = std::move(tess).value().release();
    } else {
      *load_error_ += tess.status().ToString();
    }
  }
  static void TearDownTestSuite() {
    delete ppocr_;
    delete tesseract_;
    ppocr_ = nullptr;
    tesseract_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(ppocr_ != nullptr && tesseract_ != nullptr)
        << "The OCR engines could not be loaded (models from " << ResolveModelDir()
        << "; run scripts/setup.sh, which CI runs before the tests): " << *load_error_;
  }

  static inline PpocrRecognizer* ppocr_ = nullptr;
  static inline TesseractRecognizer* tesseract_ = nullptr;
  static inline std::string* load_error_ = new std::string;
};

TEST_F(OcrWordPositionsTest, PpocrWordRangesMatchTheInk) {
  for (int height : {32, 48}) {
    const WordLine line = RenderWordLine(kWords, height, height / 2);
    auto read = ppocr_->Recognize(line.bgr, {});
    ASSERT_TRUE(read.ok()) << read.status();
    ExpectMatchesTruth(*read, line, 0.1f * height, "ppocr h" + std::to_string(height));

    // The CTC steps alone (before SnapWordsToInk) locate each edge only to
    // within ~1 step (8 network px; measured up to 1.1 steps here, 17 px at
    // h32): about 2 steps is all they promise.
    PpocrRecognizer::CanvasLayout layout;
    auto probabilities = ppocr_->ClassProbabilities(line.bgr, &layout);
    ASSERT_TRUE(probabilities.ok());
    auto decoded =
        CtcGreedyDecodeWords(*probabilities, ppocr_->charset(), ppocr_->options().decode, false);
    ASSERT_TRUE(decoded.ok());
    ASSERT_EQ(decoded->words.size(), line.words.size());
    const float step_px = static_cast<float>(layout.canvas_width_px) / probabilities->rows *
                          layout.crop_width_px / layout.resized_width_px;
    for (size_t i = 0; i < line.words.size(); ++i) {
      float x0 = 0, x1 = 0;
      StepSpanToCropPx(decoded->words[i].first_step, decoded->words[i].last_step,
                       probabilities->rows, layout, &x0, &x1);
      EXPECT_NEAR(x0, line.words[i].x0, 2.0f * step_px) << line.words[i].text << " h" << height;
      EXPECT_NEAR(x1, line.words[i].x1, 2.0f * step_px) << line.words[i].text << " h" << height;
    }
  }
}

TEST_F(OcrWordPositionsTest, TesseractWordRangesMatchTheInk) {
  for (int height : {32, 48}) {
    const WordLine line = RenderWordLine(kWords, height, height / 2);
    auto read = tesseract_->Recognize(line.bgr, {});
    ASSERT_TRUE(read.ok()) << read.status();
    ExpectMatchesTruth(*read, line, 0.15f * height, "tesseract h" + std::to_string(height));
  }
}

TEST_F(OcrWordPositionsTest, DigitsOnlyWordSpansTheDigits) {
  const WordLine line = RenderWordLine({"Room", "512"}, 40, 20, "DejaVuSans-Bold.ttf");
  RecognizeOptions digits;
  digits.digits_only = true;
  for (const TextRecognizer* engine : {static_cast<const TextRecognizer*>(ppocr_),
                                       static_cast<const TextRecognizer*>(tesseract_)}) {
    auto read = engine->Recognize(line.bgr, digits);
    ASSERT_TRUE(read.ok()) << read.status();
    ASSERT_EQ(read->text, "512") << engine->name();
    ASSERT_EQ(read->words.size(), 1u) << engine->name();
    EXPECT_GT(Iou1d(read->words[0].x_begin_px, read->words[0].x_end_px, line.words[1].x0,
                    line.words[1].x1),
              0.8)
        << engine->name() << ": [" << read->words[0].x_begin_px << ", " << read->words[0].x_end_px
        << ") true [" << line.words[1].x0 << ", " << line.words[1].x1 << ")";
  }
}

}  // namespace
}  // namespace signmap::ocr
