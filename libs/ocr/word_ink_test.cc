// SnapWordsToInk on synthetic crops with known ink columns.
#include "libs/ocr/word_ink.h"

#include <opencv2/imgproc.hpp>

#include "gtest/gtest.h"

namespace signmap::ocr {
namespace {

// A 40 px high light crop: word A = glyphs at x [20, 30) and [34, 45), word
// B = x [70, 121), rows 10..29 (word gap [45, 70)); a plate edge (a vertical bar through the
// whole height) at x [2, 5) and a rule under the text.
cv::Mat Crop() {
  cv::Mat crop(40, 140, CV_8UC3, cv::Scalar(220, 222, 225));
  const cv::Scalar ink(30, 30, 30);
  cv::rectangle(crop, cv::Rect(20, 10, 10, 20), ink, cv::FILLED);
  cv::rectangle(crop, cv::Rect(34, 12, 11, 18), ink, cv::FILLED);
  cv::rectangle(crop, cv::Rect(70, 10, 51, 20), ink, cv::FILLED);
  cv::rectangle(crop, cv::Rect(2, 0, 3, 40), ink, cv::FILLED);
  cv::rectangle(crop, cv::Rect(6, 33, 130, 2), ink, cv::FILLED);
  return crop;
}

std::vector<RecognizedWord> Located() {
  // About one CTC step off on each edge, as PP-OCR locates words.
  return {{"ab", 12, 50, 0.9f}, {"cd", 78, 110, 0.8f}};
}

TEST(SnapWordsToInkTest, MovesEdgesToTheInkAndIgnoresPlateEdgesAndRules) {
  std::vector<RecognizedWord> words = Located();
  EXPECT_EQ(SnapWordsToInk(Crop(), 12.0f, &words), 2);
  EXPECT_FLOAT_EQ(words[0].x_begin_px, 20.0f);  // shrunk
  EXPECT_FLOAT_EQ(words[0].x_end_px, 45.0f);
  EXPECT_FLOAT_EQ(words[1].x_begin_px, 70.0f);  // grown
  EXPECT_FLOAT_EQ(words[1].x_end_px, 121.0f);
  EXPECT_EQ(words[0].text, "ab");
  EXPECT_FLOAT_EQ(words[1].confidence, 0.8f);
}

TEST(SnapWordsToInkTest, LightTextOnADarkPlateToo) {
  cv::Mat crop;
  cv::bitwise_not(Crop(), crop);
  std::vector<RecognizedWord> words = Located();
  SnapWordsToInk(crop, 12.0f, &words);
  EXPECT_FLOAT_EQ(words[0].x_begin_px, 20.0f);
  EXPECT_FLOAT_EQ(words[1].x_end_px, 121.0f);
}

TEST(SnapWordsToInkTest, TheBoundaryIsTheWidestGapNotALetterGap) {
  // A located far too wide, over its own letter gap [30, 34) and the word
  // gap [45, 70): the word gap wins.
  std::vector<RecognizedWord> words = {{"ab", 20, 60, 0.9f}, {"cd", 72, 121, 0.9f}};
  SnapWordsToInk(Crop(), 40.0f, &words);
  EXPECT_FLOAT_EQ(words[0].x_end_px, 45.0f);
  EXPECT_FLOAT_EQ(words[1].x_begin_px, 70.0f);
}

TEST(SnapWordsToInkTest, NoInkOrNoCropKeepsTheRanges) {
  const cv::Mat blank(40, 140, CV_8UC1, cv::Scalar(200));
  std::vector<RecognizedWord> words = Located();
  EXPECT_EQ(SnapWordsToInk(blank, 12.0f, &words), 0);
  EXPECT_FLOAT_EQ(words[0].x_begin_px, 12.0f);
  EXPECT_EQ(SnapWordsToInk(cv::Mat(), 12.0f, &words), 0);
  EXPECT_EQ(SnapWordsToInk(cv::Mat(40, 140, CV_8UC2, cv::Scalar(9, 9)), 12.0f, &words), 0);
  EXPECT_EQ(SnapWordsToInk(cv::Mat(40, 140, CV_32FC3, cv::Scalar::all(0.5)), 12.0f, &words), 0);
  EXPECT_FLOAT_EQ(words[1].x_end_px, 110.0f);
}

}  // namespace
}  // namespace signmap::ocr
