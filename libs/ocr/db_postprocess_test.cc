#include <cmath>
#include <opencv2/imgproc.hpp>

#include "gtest/gtest.h"
#include "libs/ocr/db_detector.h"

namespace signmap::ocr {
namespace {

float Side(const TextRegion& r, int a, int b) {
  return std::hypot(r.quad_px[a].x - r.quad_px[b].x, r.quad_px[a].y - r.quad_px[b].y);
}

TEST(DbPostProcessTest, FindsAndUnclipsTextKernels) {
  cv::Mat prob(200, 300, CV_32FC1, cv::Scalar(0.02f));
  // Upper kernel 100 x 10 at (50, 40); lower one 60 x 8 at (200, 140).
  cv::rectangle(prob, cv::Rect(50, 40, 100, 10), cv::Scalar(0.9f), cv::FILLED);
  cv::rectangle(prob, cv::Rect(200, 140, 60, 8), cv::Scalar(0.8f), cv::FILLED);
  DbPostProcessOptions options;
  auto regions = DbPostProcess(prob, options);
  ASSERT_TRUE(regions.ok()) << regions.status();
  ASSERT_EQ(regions->size(), 2u);
  const TextRegion& upper = (*regions)[0];
  EXPECT_NEAR(upper.score, 0.9f, 1e-3);
  EXPECT_NEAR((*regions)[1].score, 0.8f, 1e-3);
  // Contour of a filled w x h block spans (w-1) x (h-1) pixel centres.
  const float w = 99, h = 9;
  const float d = w * h * options.unclip_ratio / (2 * (w + h));
  EXPECT_NEAR(Side(upper, 0, 1), w + 2 * d, 0.5);
  EXPECT_NEAR(Side(upper, 1, 2), h + 2 * d, 0.5);
  // Order: top-left, top-right, bottom-right, bottom-left.
  EXPECT_LT(upper.quad_px[0].x, upper.quad_px[1].x);
  EXPECT_LT(upper.quad_px[1].y, upper.quad_px[2].y);
  EXPECT_GT(upper.quad_px[2].x, upper.quad_px[3].x);
  EXPECT_NEAR(upper.quad_px[0].x, 50 - d, 0.5);
  EXPECT_NEAR(upper.quad_px[0].y, 40 - d, 0.5);
}

TEST(DbPostProcessTest, FollowsRotatedText) {
  cv::Mat prob(300, 300, CV_32FC1, cv::Scalar(0.0f));
  const cv::RotatedRect kernel(cv::Point2f(150, 150), cv::Size2f(160, 14), 10.0f);
  cv::Point2f p[4];
  kernel.points(p);
  std::vector<cv::Point> poly(p, p + 4);
  cv::fillConvexPoly(prob, poly, cv::Scalar(0.95f));
  auto regions = DbPostProcess(prob, {});
  ASSERT_TRUE(regions.ok());
  ASSERT_EQ(regions->size(), 1u);
  const TextRegion& r = (*regions)[0];
  const double angle_deg =
      std::atan2(r.quad_px[1].y - r.quad_px[0].y, r.quad_px[1].x - r.quad_px[0].x) * 180 / M_PI;
  EXPECT_NEAR(angle_deg, 10.0, 1.5);
  EXPECT_GT(Side(r, 0, 1), 160.0f);
}

TEST(DbPostProcessTest, DropsWeakAndTinyRegions) {
  cv::Mat prob(100, 100, CV_32FC1, cv::Scalar(0.0f));
  cv::rectangle(prob, cv::Rect(10, 10, 60, 10), cv::Scalar(0.45f), cv::FILLED);  // weak
  cv::rectangle(prob, cv::Rect(10, 60, 2, 2), cv::Scalar(0.99f), cv::FILLED);    // tiny
  auto regions = DbPostProcess(prob, {});
  ASSERT_TRUE(regions.ok());
  EXPECT_TRUE(regions->empty());

  DbPostProcessOptions lenient;
  lenient.box_score_threshold = 0.4f;
  regions = DbPostProcess(prob, lenient);
  ASSERT_TRUE(regions.ok());
  EXPECT_EQ(regions->size(), 1u);
}

TEST(DbPostProcessTest, ClampsToTheMap) {
  cv::Mat prob(50, 80, CV_32FC1, cv::Scalar(0.0f));
  cv::rectangle(prob, cv::Rect(0, 0, 40, 10), cv::Scalar(0.9f), cv::FILLED);
  auto regions = DbPostProcess(prob, {});
  ASSERT_TRUE(regions.ok());
  ASSERT_EQ(regions->size(), 1u);
  for (const cv::Point2f& p : (*regions)[0].quad_px) {
    EXPECT_GE(p.x, 0.0f);
    EXPECT_GE(p.y, 0.0f);
    EXPECT_LE(p.x, 80.0f);
    EXPECT_LE(p.y, 50.0f);
  }
}

TEST(DbPostProcessTest, RejectsBadInput) {
  EXPECT_EQ(DbPostProcess(cv::Mat(), {}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(DbPostProcess(cv::Mat(10, 10, CV_8UC1), {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  DbPostProcessOptions bad;
  bad.unclip_ratio = 0.0f;
  EXPECT_EQ(DbPostProcess(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0)), bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(DbPostProcessTest, OptionsValidate) {
  EXPECT_TRUE(DbDetectorOptions().Validate().ok());
  DbDetectorOptions o;
  o.input_width_px = 0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.post_process.max_candidates = 0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace signmap::ocr
