#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "libs/ocr/ppocr_recognizer.h"

namespace signmap::ocr {
namespace {

// Classes: 0 blank, 1..N the keys below, N+1 space.
const std::vector<std::string> kKeys = {"R", "o", "m", "5", "1", "2", "0", "D", "r", ".", "a"};

class CtcDecodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto cs = MakePpocrCharset(kKeys);
    ASSERT_TRUE(cs.ok());
    charset_ = *cs;
  }
  int Class(const std::string& s) const {
    if (s == " ") return charset_.space_class;
    if (s.empty()) return 0;
    for (size_t c = 1; c < charset_.symbols.size(); ++c) {
      if (charset_.symbols[c] == s) return static_cast<int>(c);
    }
    ADD_FAILURE() << "no class " << s;
    return 0;
  }
  // One step: `symbol` ("" = blank) gets `p`; `space_p` goes to the space
  // class (unless the symbol is the space), the rest to the blank.
  void Step(const std::string& symbol, float p = 0.9f, float space_p = 0.0f) {
    std::vector<float> row(charset_.symbols.size(), 0.0f);
    const int c = Class(symbol);
    row[c] = p;
    if (c != charset_.space_class) row[charset_.space_class] += space_p;
    if (c != 0) row[0] += 1.0f - p - (c != charset_.space_class ? space_p : 0.0f);
    rows_.push_back(row);
  }
  void Steps(const std::string& ascii) {  // '_' = blank step
    for (char ch : ascii) Step(ch == '_' ? "" : std::string(1, ch));
  }
  RecognizedText Decode(bool digits_only = false, CtcDecodeOptions options = {}) {
    cv::Mat m(static_cast<int>(rows_.size()), static_cast<int>(charset_.symbols.size()), CV_32FC1);
    for (size_t t = 0; t < rows_.size(); ++t) {
      for (size_t c = 0; c < rows_[t].size(); ++c) m.at<float>(t, c) = rows_[t][c];
    }
    auto r = CtcGreedyDecode(m, charset_, options, digits_only);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? *r : RecognizedText{};
  }

  CtcCharset charset_;
  std::vector<std::vector<float>> rows_;
};

TEST_F(CtcDecodeTest, CharsetLayout) {
  EXPECT_EQ(charset_.symbols.size(), kKeys.size() + 2);
  EXPECT_EQ(charset_.symbols[0], "");
  EXPECT_EQ(charset_.symbols.back(), " ");
  EXPECT_EQ(charset_.digit_classes.size(), 4u);  // 5, 1, 2, 0
  EXPECT_FALSE(MakePpocrCharset({}).ok());
}

TEST_F(CtcDecodeTest, CollapsesRunsAndKeepsBlankSeparatedRepeats) {
  Steps("RR_oo_o_mm_");
  const RecognizedText r = Decode();
  EXPECT_EQ(r.text, "Room");
  EXPECT_NEAR(r.confidence, 0.9f, 1e-5);
}

TEST_F(CtcDecodeTest, BlankStepWithSpaceProbabilityIsASpace) {
  Steps("R_o_o_m");
  Step("", 0.75f, 0.2f);  // the word gap sits on a blank step
  Steps("_5_1_2__");
  EXPECT_EQ(Decode().text, "Room 512");
}

TEST_F(CtcDecodeTest, WeakSpaceProbabilityIsNoSpace) {
  Steps("R_o_o_m");
  Step("", 0.9f, 0.05f);
  Steps("5_1_2");
  EXPECT_EQ(Decode().text, "Room512");
}

TEST_F(CtcDecodeTest, ExplicitSpacesCollapseAndAreTrimmed) {
  Step(" ");
  Steps("D_r_.");
  Step(" ");
  Step("", 0.5f, 0.4f);
  Step(" ");
  Steps("a");
  Step(" ");
  EXPECT_EQ(Decode().text, "Dr. a");
}

TEST_F(CtcDecodeTest, FixesZeroBetweenLettersAndOBetweenDigits) {
  Steps("R_0_o_m_");
  Step("", 0.7f, 0.3f);
  Steps("5_o_2");
  EXPECT_EQ(Decode().text, "Room 502");
  CtcDecodeOptions raw;
  raw.fix_zero_o_confusion = false;
  EXPECT_EQ(Decode(false, raw).text, "R0om 5o2");
}

TEST_F(CtcDecodeTest, DigitsOnlyIgnoresLettersAndSpaces) {
  Steps("R_o_o_m");
  Step("", 0.6f, 0.4f);
  Step(" ");
  Steps("5_1_2");
  EXPECT_EQ(Decode(/*digits_only=*/true).text, "512");
}

TEST_F(CtcDecodeTest, DigitsOnlyDropsWordsThatReadAsLetters) {
  // The second "o" of "Room" is nearly a "0": still a letter word.
  Steps("R_o_");
  std::vector<float> row(charset_.symbols.size(), 0.0f);
  row[Class("o")] = 0.6f;
  row[Class("0")] = 0.39f;
  row[0] = 0.01f;
  rows_.push_back(row);
  Steps("_m");
  Step("", 0.7f, 0.3f);
  Steps("5_1_2");
  EXPECT_EQ(Decode(/*digits_only=*/true).text, "512");
  rows_.clear();
  Steps("R_0_o_m_");  // top-1 "R0om", fixed to "Room" before the digit test
  Step("", 0.7f, 0.3f);
  Steps("5_0_2");
  EXPECT_EQ(Decode(/*digits_only=*/true).text, "502");
}

TEST_F(CtcDecodeTest, DigitsOnlyTakesAWeakDigitOverALetter) {
  // "S"-like step: a letter would win the plain argmax, the digit is second.
  std::vector<float> row(charset_.symbols.size(), 0.0f);
  row[Class("a")] = 0.6f;
  row[Class("5")] = 0.3f;
  row[0] = 0.1f;
  rows_.push_back(row);
  Steps("_1_2");
  const RecognizedText r = Decode(/*digits_only=*/true);
  EXPECT_EQ(r.text, "512");
  EXPECT_NEAR(r.confidence, (0.3f + 0.9f + 0.9f) / 3, 1e-5);
}

TEST_F(CtcDecodeTest, WordsKeepTheStepsTheyWereEmittedOnAndTheirOwnConfidence) {
  Steps("R_o_o_m");       // steps 0..6
  Step("", 0.75f, 0.2f);  // 7: the gap
  Step("");               // 8
  for (const char* d : {"5", "", "1", "", "2"}) Step(d, 0.6f);  // 9..13
  Steps("__");
  cv::Mat m(static_cast<int>(rows_.size()), static_cast<int>(charset_.symbols.size()), CV_32FC1);
  for (size_t t = 0; t < rows_.size(); ++t) {
    for (size_t c = 0; c < rows_[t].size(); ++c) m.at<float>(t, c) = rows_[t][c];
  }
  auto r = CtcGreedyDecodeWords(m, charset_, {}, /*digits_only=*/false);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->text.text, "Room 512");
  ASSERT_EQ(r->words.size(), 2u);
  EXPECT_EQ(r->words[0].text, "Room");
  EXPECT_EQ(r->words[0].first_step, 0);
  EXPECT_EQ(r->words[0].last_step, 6);
  EXPECT_NEAR(r->words[0].confidence, 0.9f, 1e-5);
  EXPECT_EQ(r->words[1].text, "512");
  EXPECT_EQ(r->words[1].first_step, 9);
  EXPECT_EQ(r->words[1].last_step, 13);
  EXPECT_NEAR(r->words[1].confidence, 0.6f, 1e-5);
  EXPECT_NEAR(r->text.confidence, (4 * 0.9f + 3 * 0.6f) / 7, 1e-5);
  // The plain decode reads the same text.
  EXPECT_EQ(Decode().text, "Room 512");

  // Digits only: one word over the digits' steps.
  auto digits = CtcGreedyDecodeWords(m, charset_, {}, /*digits_only=*/true);
  ASSERT_TRUE(digits.ok());
  EXPECT_EQ(digits->text.text, "512");
  ASSERT_EQ(digits->words.size(), 1u);
  EXPECT_EQ(digits->words[0].text, "512");
  EXPECT_EQ(digits->words[0].first_step, 9);
  EXPECT_EQ(digits->words[0].last_step, 13);
}

TEST_F(CtcDecodeTest, RunsExtendAWordToTheirLastStep) {
  Steps("__RRR_oo_m__");
  cv::Mat m(static_cast<int>(rows_.size()), static_cast<int>(charset_.symbols.size()), CV_32FC1);
  for (size_t t = 0; t < rows_.size(); ++t) {
    for (size_t c = 0; c < rows_[t].size(); ++c) m.at<float>(t, c) = rows_[t][c];
  }
  auto r = CtcGreedyDecodeWords(m, charset_, {}, false);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->words.size(), 1u);
  EXPECT_EQ(r->words[0].text, "Rom");
  EXPECT_EQ(r->words[0].first_step, 2);
  EXPECT_EQ(r->words[0].last_step, 9);
}

TEST(StepSpanToCropPxTest, UndoesTheResizeAndClampsThePadding) {
  // A 100 px wide crop resized to 200 px on a 320 px canvas with 40 steps
  // (8 canvas px each).
  const PpocrRecognizer::CanvasLayout layout{100, 200, 320};
  float x0 = -1, x1 = -1;
  StepSpanToCropPx(2, 4, 40, layout, &x0, &x1);  // canvas [16, 40)
  EXPECT_FLOAT_EQ(x0, 8.0f);
  EXPECT_FLOAT_EQ(x1, 20.0f);
  StepSpanToCropPx(20, 39, 40, layout, &x0, &x1);  // canvas [160, 320): the padding clamps
  EXPECT_FLOAT_EQ(x0, 80.0f);
  EXPECT_FLOAT_EQ(x1, 100.0f);
  // A crop squeezed into the widest network: 1000 px -> 640 px canvas.
  StepSpanToCropPx(0, 79, 80, {1000, 640, 640}, &x0, &x1);
  EXPECT_FLOAT_EQ(x0, 0.0f);
  EXPECT_FLOAT_EQ(x1, 1000.0f);
}

TEST_F(CtcDecodeTest, EmptyAndBadShapes) {
  Steps("____");
  const RecognizedText r = Decode();
  EXPECT_EQ(r.text, "");
  EXPECT_EQ(r.confidence, 0.0f);
  EXPECT_FALSE(CtcGreedyDecode(cv::Mat(3, 4, CV_32FC1), charset_, {}, false).ok());
  EXPECT_FALSE(CtcGreedyDecode(cv::Mat(3, 13, CV_8UC1), charset_, {}, false).ok());
  CtcDecodeOptions bad;
  bad.space_probability_threshold = 0.0f;
  EXPECT_FALSE(bad.Validate().ok());
}

// Digit look-alikes: the classes of "S", "s", "$" and the fullwidth "５" and
// "Ｓ" belong to the 5; "3" has none.
TEST(CtcDigitLookAlikesTest, IndexesLookAlikesAndFullwidthForms) {
  auto cs = MakePpocrCharset({"3", "5", "S", "s", "$", "\xEF\xBC\x95", "\xEF\xBC\xB3", "x"});
  ASSERT_TRUE(cs.ok());
  ASSERT_EQ(cs->digit_classes.size(), 2u);  // 3, 5
  ASSERT_EQ(cs->digit_lookalike_classes.size(), 2u);
  EXPECT_TRUE(cs->digit_lookalike_classes[0].empty());
  EXPECT_EQ(cs->digit_lookalike_classes[1], (std::vector<int>{3, 4, 5, 6, 7}));
}

// A blurred "520" as PP-OCR saw it (seed 1 frame 96 of the evaluation, the
// true crop): at the first digit "3" has 0.37 while the 5 is split between
// "S" 0.30, "5" 0.22 and "$" 0.02. The digit-restricted argmax read "320";
// scored with its look-alikes the 5 has 0.54.
TEST(CtcDigitLookAlikesTest, DigitsOnlyScoresADigitWithItsLookAlikes) {
  auto cs = MakePpocrCharset({"3", "5", "S", "$", "2", "0", "O"});
  ASSERT_TRUE(cs.ok());
  const int n = static_cast<int>(cs->symbols.size());
  cv::Mat p = cv::Mat::zeros(5, n, CV_32FC1);
  const auto set = [&](int t, std::vector<std::pair<int, float>> v) {
    float rest = 1.0f;
    for (auto [c, q] : v) {
      p.at<float>(t, c) = q;
      rest -= q;
    }
    p.at<float>(t, 0) += rest;  // the blank
  };
  set(0, {{1, 0.37f}, {3, 0.30f}, {2, 0.22f}, {4, 0.02f}});  // 3 / S / 5 / $
  set(1, {});
  set(2, {{5, 0.97f}});  // 2
  set(3, {});
  set(4, {{6, 0.81f}, {7, 0.15f}});  // 0 / O
  CtcDecodeOptions folded;
  auto r = CtcGreedyDecode(p, *cs, folded, /*digits_only=*/true);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->text, "520");
  EXPECT_NEAR(r->confidence, (0.54f + 0.97f + 0.96f) / 3, 1e-5);
  CtcDecodeOptions plain;
  plain.fold_digit_lookalikes = false;
  auto before = CtcGreedyDecode(p, *cs, plain, /*digits_only=*/true);
  ASSERT_TRUE(before.ok());
  EXPECT_EQ(before->text, "320");
  // A word of look-alike letters only ("SOS") is still no number.
  cv::Mat letters = cv::Mat::zeros(3, n, CV_32FC1);
  letters.at<float>(0, 3) = 0.9f;  // S
  letters.at<float>(1, 7) = 0.9f;  // O
  letters.at<float>(2, 3) = 0.9f;  // S
  for (int t = 0; t < 3; ++t) letters.at<float>(t, 0) = 0.1f;
  auto sos = CtcGreedyDecode(letters, *cs, folded, /*digits_only=*/true);
  ASSERT_TRUE(sos.ok());
  EXPECT_EQ(sos->text, "");
  // General text is not affected.
  auto general = CtcGreedyDecode(p, *cs, folded, /*digits_only=*/false);
  ASSERT_TRUE(general.ok());
  EXPECT_EQ(general->text, "320");
}

}  // namespace
}  // namespace signmap::ocr
