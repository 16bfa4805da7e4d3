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

TEST(DbPostProcessTest, SecondLookOptionsValidate) {
  DbDetectorOptions o;
  o.second_look.window_scale = 0.5f;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(o.Validate().message().find("second_look.window_scale"), std::string::npos);
  o = {};
  o.second_look.weak_binary_threshold = 1.0f;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.second_look.doorplate.adaptive_block_px = 4;
  EXPECT_NE(o.Validate().message().find("second_look.doorplate"), std::string::npos);
  o.second_look.enabled = false;  // then its options do not matter
  EXPECT_TRUE(o.Validate().ok());
}

TextRegion Box(float x, float y, float w, float h) {
  return {{cv::Point2f(x, y), cv::Point2f(x + w, y), cv::Point2f(x + w, y + h),
           cv::Point2f(x, y + h)},
          0.9f};
}

TEST(DbPostProcessTest, SecondLookWindowsSkipFoundTextAndGrowSmallCues) {
  DbSecondLookOptions o;  // window_scale 2, at least 96 x 64, 2 windows
  const cv::Size frame(640, 480);
  // A plate cue 40 x 30 at (300, 200) with nothing found in it: one window
  // of 96 x 64 (the minimum) centred on it.
  std::vector<cv::Rect> w = SecondLookWindows({{cv::Rect2f(300, 200, 40, 30)}}, {}, frame, o);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], cv::Rect(272, 183, 96, 64));
  // A first-pass line inside the cue: the plate was read, no second look...
  const std::vector<TextRegion> found = {Box(305, 205, 30, 12)};
  EXPECT_TRUE(SecondLookWindows({{cv::Rect2f(300, 200, 40, 30)}}, found, frame, o).empty());
  // ...unless the cue is that small line itself.
  EXPECT_EQ(SecondLookWindows({{cv::Rect2f(305, 205, 30, 12), true}}, found, frame, o).size(), 1u);
  // A large cue is scaled by window_scale and clipped to the frame.
  w = SecondLookWindows({{cv::Rect2f(560, 400, 80, 60)}}, {}, frame, o);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], cv::Rect(520, 370, 120, 110));
  // Overlapping cues share one window; at most max_windows windows.
  w = SecondLookWindows({{cv::Rect2f(100, 100, 40, 30)},
                         {cv::Rect2f(120, 110, 40, 30)},
                         {cv::Rect2f(400, 100, 40, 30)},
                         {cv::Rect2f(400, 300, 40, 30)}},
                        {}, frame, o);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], cv::Rect(72, 83, 116, 74));
  EXPECT_EQ(w[1], cv::Rect(372, 83, 96, 64));
  o.max_windows = 0;
  EXPECT_TRUE(SecondLookWindows({{cv::Rect2f(300, 200, 40, 30)}}, {}, frame, o).empty());
}

TEST(DbPostProcessTest, SecondLookWindowsLookAgainAtTextCutShortInAPlate) {
  DbSecondLookOptions o;
  const cv::Size frame(640, 480);
  // A 70 px wide plate cue at (232, 190) that needs its text to span 65 %.
  const SecondLookCue plate{cv::Rect2f(232, 190, 70, 56), false, 0.65f};
  // A first-pass box 37 px wide inside it (DB read "51" of "515"): the text
  // spans 53 % of the plate, so the plate is looked at again.
  const std::vector<TextRegion> short_text = {Box(243, 207, 37, 19)};
  EXPECT_EQ(SecondLookWindows({plate}, short_text, frame, o).size(), 1u);
  // A 52 px box (74 %) covers it; so do two boxes spanning 50 px together.
  EXPECT_TRUE(SecondLookWindows({plate}, {Box(240, 207, 52, 19)}, frame, o).empty());
  EXPECT_TRUE(
      SecondLookWindows({plate}, {Box(240, 200, 20, 14), Box(262, 220, 28, 14)}, frame, o).empty());
  // Without the width condition any text inside covers the plate.
  const SecondLookCue any_text{plate.box_px, false, 0.0f};
  EXPECT_TRUE(SecondLookWindows({any_text}, short_text, frame, o).empty());
}

TEST(DbPostProcessTest, SecondLookPlateOptionsValidate) {
  DbDetectorOptions o;
  o.second_look.plate_min_text_width_fraction = 1.5f;
  EXPECT_NE(o.Validate().message().find("second_look.plate_min_text_width_fraction"),
            std::string::npos);
  o = {};
  o.second_look.plate_adaptive_c = {2.0, std::nan("")};
  EXPECT_NE(o.Validate().message().find("second_look.plate_adaptive_c"), std::string::npos);
}

}  // namespace
}  // namespace signmap::ocr
