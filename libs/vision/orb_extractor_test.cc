// Tests of the G-ORB / I-ORB extractors: eq 2's threshold on images of known
// variance, the clamp, the output shape, the grid spread and bad input.
#include "libs/vision/orb_extractor.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace signmap::vision {
namespace {

// A checkerboard of 8-px squares at 128 ± d: exactly half the pixels at each
// level, so the population variance is exactly d².
cv::Mat Checkerboard(int d) {
  cv::Mat img(480, 640, CV_8UC1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<uchar>(y, x) = static_cast<uchar>(((x / 8 + y / 8) % 2) ? 128 + d : 128 - d);
  return img;
}

// Random texture: blurred noise plus random filled rectangles (many corners).
cv::Mat Texture(uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat img(480, 640, CV_8UC1);
  rng.fill(img, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 3.0);
  for (int i = 0; i < 300; ++i) {
    const cv::Point p(rng.uniform(0, 640), rng.uniform(0, 480));
    cv::rectangle(img, cv::Rect(p, cv::Size(rng.uniform(6, 40), rng.uniform(6, 40))),
                  cv::Scalar(rng.uniform(0, 255)), cv::FILLED);
  }
  return img;
}

TEST(OrbExtractorTest, VarianceOfCheckerboardIsExact) {
  for (int d : {10, 30, 50}) EXPECT_NEAR(GreyVariance(Checkerboard(d)), d * d, 1e-6) << d;
}

TEST(OrbExtractorTest, AdaptiveThresholdFollowsAlphaTimesVariance) {
  auto extractor = CreateOrbExtractor(IOrbExtractorOptions());
  ASSERT_TRUE(extractor.ok());
  EXPECT_EQ((*extractor)->Name(), "I-ORB");
  // t = 0.01 · d²: d = 30, 40, 50, 60, 70 → 9, 16, 25, 36, 49.
  for (int d : {30, 40, 50, 60, 70}) {
    absl::StatusOr<OrbFeatures> f = (*extractor)->Extract(Checkerboard(d));
    ASSERT_TRUE(f.ok()) << f.status();
    EXPECT_NEAR(f->image_variance, d * d, 1e-6);
    EXPECT_EQ(f->fast_threshold, static_cast<int>(std::lround(0.01 * d * d))) << d;
  }
  // A different α scales t.
  OrbExtractorOptions o = IOrbExtractorOptions();
  o.alpha = 0.02;
  EXPECT_EQ(AdaptiveFastThreshold(1000.0, o), 20);
  // BGR input gives the same threshold as its grey image.
  cv::Mat bgr;
  cv::cvtColor(Checkerboard(40), bgr, cv::COLOR_GRAY2BGR);
  EXPECT_EQ((*extractor)->Extract(bgr)->fast_threshold, 16);
}

TEST(OrbExtractorTest, AdaptiveThresholdIsClamped) {
  const OrbExtractorOptions o = IOrbExtractorOptions();
  EXPECT_EQ(AdaptiveFastThreshold(25.0, o), o.min_threshold);     // 0.25 → 5
  EXPECT_EQ(AdaptiveFastThreshold(10000.0, o), o.max_threshold);  // 100 → 60
  auto extractor = CreateOrbExtractor(o);
  ASSERT_TRUE(extractor.ok());
  EXPECT_EQ((*extractor)->Extract(Checkerboard(3))->fast_threshold, 5);
  EXPECT_EQ((*extractor)->Extract(Checkerboard(100))->fast_threshold, 60);
}

TEST(OrbExtractorTest, FixedThresholdIgnoresVariance) {
  auto extractor = CreateOrbExtractor(GOrbExtractorOptions());
  ASSERT_TRUE(extractor.ok());
  EXPECT_EQ((*extractor)->Name(), "G-ORB");
  for (int d : {10, 60}) EXPECT_EQ((*extractor)->Extract(Checkerboard(d))->fast_threshold, 20);
}

TEST(OrbExtractorTest, FeaturesAreSpreadOverTheImage) {
  for (const OrbExtractorOptions& o : {GOrbExtractorOptions(), IOrbExtractorOptions()}) {
    auto extractor = CreateOrbExtractor(o);
    ASSERT_TRUE(extractor.ok());
    absl::StatusOr<OrbFeatures> f = (*extractor)->Extract(Texture(1));
    ASSERT_TRUE(f.ok()) << f.status();
    EXPECT_GT(f->keypoints.size(), 800u);
    EXPECT_LE(f->keypoints.size(), static_cast<size_t>(o.num_features));
    ASSERT_EQ(f->descriptors.rows, static_cast<int>(f->keypoints.size()));
    EXPECT_EQ(f->descriptors.cols, 32);
    EXPECT_EQ(f->descriptors.type(), CV_8UC1);
    // Every cell of an 8 × 6 grid over the image gets keypoints, and no cell
    // more than 3 times its fair share.
    std::vector<int> cells(48, 0);
    for (const cv::KeyPoint& kp : f->keypoints) {
      ASSERT_GE(kp.pt.x, 0);
      ASSERT_LT(kp.pt.x, 640);
      ASSERT_GE(kp.octave, 0);
      ASSERT_LT(kp.octave, o.num_levels);
      ++cells[static_cast<int>(kp.pt.x / 80) + 8 * static_cast<int>(kp.pt.y / 80)];
    }
    for (int c : cells) {
      EXPECT_GT(c, 0);
      EXPECT_LT(c, 3 * static_cast<int>(f->keypoints.size()) / 48);
    }
  }
}

TEST(OrbExtractorTest, TextureLessImageGivesNoFeatures) {
  auto extractor = CreateOrbExtractor(IOrbExtractorOptions());
  ASSERT_TRUE(extractor.ok());
  absl::StatusOr<OrbFeatures> f = (*extractor)->Extract(cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)));
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->keypoints.empty());
  EXPECT_EQ(f->descriptors.rows, 0);
}

TEST(OrbExtractorTest, BadInputAndOptionsAreInvalidArgument) {
  auto extractor = CreateOrbExtractor(GOrbExtractorOptions());
  ASSERT_TRUE(extractor.ok());
  EXPECT_EQ((*extractor)->Extract(cv::Mat()).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ((*extractor)->Extract(cv::Mat(480, 640, CV_32FC1)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ((*extractor)->Extract(cv::Mat(32, 32, CV_8UC1)).status().code(),
            absl::StatusCode::kInvalidArgument);
  OrbExtractorOptions o;
  o.alpha = -1;
  EXPECT_EQ(CreateOrbExtractor(o).status().code(), absl::StatusCode::kInvalidArgument);
  o = OrbExtractorOptions();
  o.min_threshold = 70;  // > max_threshold
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = OrbExtractorOptions();
  o.scale_factor = 1.0f;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace signmap::vision
