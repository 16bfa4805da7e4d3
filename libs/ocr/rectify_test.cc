#include "libs/ocr/rectify.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "gtest/gtest.h"

namespace signmap::ocr {
namespace {

// A 200 x 50 pattern (dark left half, light right half, a dark bar).
cv::Mat Pattern() {
  cv::Mat p(50, 200, CV_8UC1, cv::Scalar(220));
  cv::rectangle(p, cv::Rect(0, 0, 100, 50), cv::Scalar(40), cv::FILLED);
  cv::rectangle(p, cv::Rect(140, 10, 20, 30), cv::Scalar(0), cv::FILLED);
  return p;
}

TEST(RectifyQuadTest, UndoesAPerspectiveWarp) {
  const cv::Mat pattern = Pattern();
  const cv::Point2f src[4] = {{0, 0}, {200, 0}, {200, 50}, {0, 50}};
  const std::array<cv::Point2f, 4> quad = {cv::Point2f(120, 90), cv::Point2f(330, 70),
                                           cv::Point2f(335, 128), cv::Point2f(118, 140)};
  cv::Mat scene(300, 450, CV_8UC1, cv::Scalar(128));
  cv::warpPerspective(pattern, scene, cv::getPerspectiveTransform(src, quad.data()), scene.size(),
                      cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  RectifyOptions options;
  options.margin_ratio = 0.0f;
  options.output_height_px = 50;
  auto crop = RectifyQuad(scene, quad, options);
  ASSERT_TRUE(crop.ok()) << crop.status();
  ASSERT_EQ(crop->rows, 50);
  EXPECT_NEAR(crop->cols, 200, 25);
  cv::Mat resized;
  cv::resize(*crop, resized, pattern.size());
  cv::Mat diff;
  cv::absdiff(resized, pattern, diff);
  EXPECT_LT(cv::mean(diff)[0], 12.0);
  EXPECT_EQ(crop->type(), scene.type());
}

TEST(RectifyQuadTest, MarginComesFromTheSurroundingImage) {
  cv::Mat scene(100, 200, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::rectangle(scene, cv::Rect(50, 40, 100, 20), cv::Scalar(200, 200, 200), cv::FILLED);
  const std::array<cv::Point2f, 4> quad = {cv::Point2f(50, 40), cv::Point2f(150, 40),
                                           cv::Point2f(150, 60), cv::Point2f(50, 60)};
  RectifyOptions options;
  options.margin_ratio = 0.5f;  // 10 px on each side
  auto crop = RectifyQuad(scene, quad, options);
  ASSERT_TRUE(crop.ok());
  EXPECT_EQ(crop->cols, 120);
  EXPECT_EQ(crop->rows, 40);
  EXPECT_EQ(crop->at<cv::Vec3b>(2, 2), cv::Vec3b(10, 20, 30));       // margin: wall
  EXPECT_EQ(crop->at<cv::Vec3b>(20, 60), cv::Vec3b(200, 200, 200));  // inside the quad
}

TEST(RectifyQuadTest, RejectsDegenerateInputs) {
  const cv::Mat scene(100, 100, CV_8UC3, cv::Scalar::all(0));
  const std::array<cv::Point2f, 4> point = {cv::Point2f(5, 5), cv::Point2f(5, 5), cv::Point2f(5, 5),
                                            cv::Point2f(5, 5)};
  EXPECT_EQ(RectifyQuad(scene, point).status().code(), absl::StatusCode::kInvalidArgument);
  const std::array<cv::Point2f, 4> ok = {cv::Point2f(0, 0), cv::Point2f(50, 0), cv::Point2f(50, 10),
                                         cv::Point2f(0, 10)};
  EXPECT_EQ(RectifyQuad(cv::Mat(), ok).status().code(), absl::StatusCode::kInvalidArgument);
  std::array<cv::Point2f, 4> nan = ok;
  nan[2].x = std::nanf("");
  EXPECT_EQ(RectifyQuad(scene, nan).status().code(), absl::StatusCode::kInvalidArgument);
  const std::array<cv::Point2f, 4> huge = {cv::Point2f(0, 0), cv::Point2f(1e7f, 0),
                                           cv::Point2f(1e7f, 10), cv::Point2f(0, 10)};
  EXPECT_EQ(RectifyQuad(scene, huge).status().code(), absl::StatusCode::kInvalidArgument);
  RectifyOptions bad;
  bad.margin_ratio = -1.0f;
  EXPECT_EQ(RectifyQuad(scene, ok, bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ToBgr8Test, ConvertsOrRejects) {
  auto grey = ToBgr8(cv::Mat(4, 5, CV_8UC1, cv::Scalar(7)), 100);
  ASSERT_TRUE(grey.ok());
  EXPECT_EQ(grey->type(), CV_8UC3);
  EXPECT_EQ(grey->at<cv::Vec3b>(0, 0), cv::Vec3b(7, 7, 7));
  auto bgra = ToBgr8(cv::Mat(4, 5, CV_8UC4, cv::Scalar(1, 2, 3, 4)), 100);
  ASSERT_TRUE(bgra.ok());
  EXPECT_EQ(bgra->at<cv::Vec3b>(3, 4), cv::Vec3b(1, 2, 3));
  const cv::Mat bgr(4, 5, CV_8UC3, cv::Scalar::all(0));
  auto same = ToBgr8(bgr, 100);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->data, bgr.data);  // no copy
  for (const cv::Mat& m :
       {cv::Mat(), cv::Mat(3, 3, CV_16UC3), cv::Mat(3, 3, CV_8UC2), cv::Mat(3, 101, CV_8UC3)}) {
    EXPECT_EQ(ToBgr8(m, 100).status().code(), absl::StatusCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace signmap::ocr
