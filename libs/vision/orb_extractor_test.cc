// Tests of the G-ORB / I-ORB extractors: eq 2's threshold on images of known
// variance, the clamp, the output shape, the grid spread and bad input.
#include "libs/vision/orb_extractor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "libs/datasets/tum_rgbd.h"
#include "libs/vision/test_images.h"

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

cv::Mat Texture(uint64_t seed) { return testing::RandomTexture(seed); }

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

// Cells of an 8 × 6 grid of 80-px cells over a 640 × 480 image holding at
// least one keypoint.
int OccupiedCells(const std::vector<cv::KeyPoint>& kps) {
  std::vector<int> cells(48, 0);
  for (const cv::KeyPoint& kp : kps)
    ++cells[std::min(7, static_cast<int>(kp.pt.x / 80)) +
            8 * std::min(5, static_cast<int>(kp.pt.y / 80))];
  return static_cast<int>(std::count_if(cells.begin(), cells.end(), [](int c) { return c > 0; }));
}

// On real TUM fr1_rpy frames (image variance 5,500–9,800 grey², eq 2 gives
// t = 55–98, clamped to 60) I-ORB keeps nearly the full budget of features
// spread over the image, as G-ORB's fixed t = 20 does: the per-cell fallback
// (orb_extractor.h). Without it eq 2 leaves whole low-contrast regions empty.
TEST(OrbExtractorTest, IOrbKeepsFeaturesOnRealTumFrames) {
  const std::filesystem::path folder =
      std::filesystem::path(SIGNMAP_SHARED_DATA_DIR) / "tum_fr1_rpy";
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << folder << " absent";
  absl::StatusOr<datasets::TumRgbdSequence> seq = datasets::ReadTumRgbdSequence(folder.string());
  ASSERT_TRUE(seq.ok()) << seq.status();
  std::vector<std::filesystem::path> files;
  for (const datasets::TumImageEntry& e : seq->rgb) files.push_back(e.path);
  ASSERT_GT(files.size(), 700u);
  auto g = CreateOrbExtractor(GOrbExtractorOptions());
  auto i = CreateOrbExtractor(IOrbExtractorOptions());
  OrbExtractorOptions eq2_only = IOrbExtractorOptions();
  eq2_only.fallback_ratio = 0.0;
  auto i0 = CreateOrbExtractor(eq2_only);
  ASSERT_TRUE(g.ok() && i.ok() && i0.ok());
  // Frame 0 and every 60th frame (2 s apart) over the sequence.
  for (size_t k = 0; k < files.size(); k += 60) {
    SCOPED_TRACE(files[k].filename().string());
    const cv::Mat grey = cv::imread(files[k].string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    absl::StatusOr<OrbFeatures> fg = (*g)->Extract(grey), fi = (*i)->Extract(grey),
                                fi0 = (*i0)->Extract(grey);
    ASSERT_TRUE(fg.ok() && fi.ok() && fi0.ok());
    std::printf("%s: variance %.0f, t %d; keypoints G-ORB %zu (%d cells), I-ORB %zu (%d cells, "
                "%d by fallback), eq 2 alone %zu (%d cells)\n",
                files[k].filename().string().c_str(), fi->image_variance, fi->fast_threshold,
                fg->keypoints.size(), OccupiedCells(fg->keypoints), fi->keypoints.size(),
                OccupiedCells(fi->keypoints), fi->fallback_keypoints, fi0->keypoints.size(),
                OccupiedCells(fi0->keypoints));
    EXPECT_GE(fi->fast_threshold, 50);  // eq 2's threshold itself is unchanged
    EXPECT_EQ(fi->fast_threshold, fi0->fast_threshold);
    EXPECT_EQ(fi->fallback_threshold, std::lround(0.35 * fi->fast_threshold));
    EXPECT_EQ(fi0->fallback_keypoints, 0);
    // Measured: frame 0 658 keypoints in 25 cells (G-ORB 826 in 30; eq 2 alone
    // 39 in 10), the other frames >= 936 in >= 32 cells.
    EXPECT_GE(fi->keypoints.size(), 600u);
    EXPECT_GE(fi->keypoints.size(), fg->keypoints.size() * 3 / 4);
    EXPECT_GE(OccupiedCells(fi->keypoints), OccupiedCells(fg->keypoints) * 4 / 5);
  }
}

TEST(OrbExtractorTest, FallbackThresholdIsARatioOfEq2WithAFloor) {
  auto extractor = CreateOrbExtractor(IOrbExtractorOptions());
  ASSERT_TRUE(extractor.ok());
  // t = 0.01 · d²: 49 → fallback round(0.35 · 49) = 17; 25 → 9; 20 → 7;
  // 16 → none (round(5.6) = 6 is below the floor 7); 9 → none.
  for (const auto& [d, t, fallback] : std::vector<std::tuple<int, int, int>>{
           {70, 49, 17}, {50, 25, 9}, {45, 20, 7}, {40, 16, 0}, {30, 9, 0}}) {
    absl::StatusOr<OrbFeatures> f = (*extractor)->Extract(Checkerboard(d));
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(f->fast_threshold, t) << d;
    EXPECT_EQ(f->fallback_threshold, fallback) << d;
  }
  auto g = CreateOrbExtractor(GOrbExtractorOptions());
  ASSERT_TRUE(g.ok());
  EXPECT_EQ((*g)->Extract(Checkerboard(40))->fallback_threshold, 0);  // G-ORB: off
}

TEST(OrbExtractorTest, FallbackFillsOnlyEmptyCells) {
  // Left half: strong texture; right half: low-contrast rectangles (40 grey
  // levels on 100) whose corners fail FAST at t = 60 but pass at the
  // fallback round(0.35 · 60) = 21.
  cv::Mat img = Texture(3);
  cv::Mat faint(480, 320, CV_8UC1, cv::Scalar(100));
  cv::RNG rng(5);
  for (int n = 0; n < 150; ++n) {
    const cv::Point p(rng.uniform(0, 300), rng.uniform(0, 460));
    cv::rectangle(faint, cv::Rect(p, cv::Size(rng.uniform(8, 30), rng.uniform(8, 30))),
                  cv::Scalar(140), cv::FILLED);
  }
  faint.copyTo(img(cv::Rect(320, 0, 320, 480)));
  OrbExtractorOptions o = IOrbExtractorOptions();
  o.min_threshold = o.max_threshold = 60;  // t = 60 whatever the variance
  auto with = CreateOrbExtractor(o);
  o.fallback_ratio = 0.0;
  auto without = CreateOrbExtractor(o);
  ASSERT_TRUE(with.ok() && without.ok());
  absl::StatusOr<OrbFeatures> a = (*with)->Extract(img), b = (*without)->Extract(img);
  ASSERT_TRUE(a.ok() && b.ok());
  auto right = [](const OrbFeatures& f) {
    return std::count_if(f.keypoints.begin(), f.keypoints.end(),
                         [](const cv::KeyPoint& kp) { return kp.pt.x > 340; });
  };
  EXPECT_LT(right(*b), 10);    // eq 2 alone: the faint half is empty
  EXPECT_GT(right(*a), 100);   // the fallback finds corners there
  EXPECT_GT(a->fallback_keypoints, 100);
  EXPECT_EQ(b->fallback_keypoints, 0);
  EXPECT_EQ(a->descriptors.rows, static_cast<int>(a->keypoints.size()));
  // Cells with corners at t = 60 are not searched again: the strong half's
  // keypoints are the same with and without the fallback (up to the quota).
  EXPECT_GE(a->keypoints.size(), b->keypoints.size());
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
  o.fallback_ratio = 1.0;
  EXPECT_NE(o.Validate().message().find("fallback_ratio"), std::string::npos);
  o = OrbExtractorOptions();
  o.scale_factor = 1.0f;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace signmap::vision
