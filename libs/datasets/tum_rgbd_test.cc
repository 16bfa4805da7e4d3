#include "libs/datasets/tum_rgbd.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "libs/datasets/test_util.h"

namespace signmap::datasets {
namespace {

using ::signmap::datasets::testing::IsOkAndHolds;
using ::signmap::datasets::testing::StatusIs;
using ::signmap::datasets::testing::TempDir;
using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::Pair;
using ::testing::SizeIs;

TEST(AssociateStampsTest, GreedyUniqueNearestWithinMaxDt) {
  // b[0] is nearest to both a[0] and a[1]; a[1] wins (smaller Δt), a[0] then
  // takes nothing because b[1] is too far. a[2] has no partner.
  const std::vector<double> a = {1.000, 1.012, 2.000, 3.000};
  const std::vector<double> b = {1.010, 1.040, 3.019};
  EXPECT_THAT(AssociateStamps(a, b, 0.02), ElementsAre(Pair(1, 0), Pair(3, 2)));
  EXPECT_THAT(AssociateStamps(a, b, 0.001), SizeIs(0));
  EXPECT_THAT(AssociateStamps({}, b, 0.02), SizeIs(0));
}

TEST(NearestStampTest, FindsNearestOrNothing) {
  const std::vector<double> s = {1.0, 2.0, 3.0};
  EXPECT_EQ(NearestStamp(s, 2.4, 0.5), 1u);
  EXPECT_EQ(NearestStamp(s, 2.6, 0.5), 2u);
  EXPECT_EQ(NearestStamp(s, 0.9, 0.2), 0u);
  EXPECT_EQ(NearestStamp(s, 3.3, 0.2), std::nullopt);
  EXPECT_EQ(NearestStamp({}, 1.0, 1.0), std::nullopt);
}

class TumRgbdFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tmp_.Write("rgb.txt",
               "# color images\n# timestamp filename\n"
               "10.000 rgb/10.000.png\n10.033 rgb/10.033.png\n10.066 rgb/10.066.png\n");
    tmp_.Write("depth.txt", "# depth maps\n10.001 depth/10.001.png\n10.070 depth/10.070.png\n");
    tmp_.Write("groundtruth.txt",
               "# timestamp tx ty tz qx qy qz qw\n"
               "9.995 1 2 3 0 0 0 1\n10.090 4 5 6 0 0 0 1\n");
    std::filesystem::create_directories(tmp_.Path("rgb"));
    std::filesystem::create_directories(tmp_.Path("depth"));
    cv::imwrite(tmp_.Path("rgb/10.000.png"), cv::Mat(4, 6, CV_8UC3, cv::Scalar(10, 20, 30)));
    cv::Mat depth(4, 6, CV_16UC1, cv::Scalar(5000));
    depth.at<uint16_t>(0, 0) = 0;
    cv::imwrite(tmp_.Path("depth/10.001.png"), depth);
  }
  TempDir tmp_;
};

TEST_F(TumRgbdFolderTest, AssociatesFramesAndGroundTruth) {
  const auto seq = ReadTumRgbdSequence(tmp_.dir());
  ASSERT_TRUE(seq.ok()) << seq.status();
  EXPECT_THAT(seq->rgb, SizeIs(3));
  EXPECT_THAT(seq->depth, SizeIs(2));
  ASSERT_THAT(seq->frames, SizeIs(2));
  EXPECT_DOUBLE_EQ(seq->frames[0].rgb_stamp_s, 10.000);
  EXPECT_DOUBLE_EQ(seq->frames[0].depth_stamp_s, 10.001);
  EXPECT_EQ(seq->frames[0].rgb_path, tmp_.Path("rgb/10.000.png"));
  ASSERT_TRUE(seq->frames[0].groundtruth.has_value());
  EXPECT_DOUBLE_EQ(seq->frames[0].groundtruth->position_m.x(), 1.0);
  EXPECT_DOUBLE_EQ(seq->frames[1].rgb_stamp_s, 10.066);
  EXPECT_FALSE(seq->frames[1].groundtruth.has_value());  // nearest pose 24 ms away

  TumRgbdOptions strict;
  strict.require_groundtruth = true;
  EXPECT_THAT(ReadTumRgbdSequence(tmp_.dir(), strict),
              IsOkAndHolds(Field(&TumRgbdSequence::frames, SizeIs(1))));
}

TEST_F(TumRgbdFolderTest, LoadsImagesLazily) {
  const auto seq = ReadTumRgbdSequence(tmp_.dir());
  ASSERT_TRUE(seq.ok()) << seq.status();
  const auto rgb = LoadRgb(seq->frames[0]);
  ASSERT_TRUE(rgb.ok()) << rgb.status();
  EXPECT_EQ(rgb->type(), CV_8UC3);
  EXPECT_EQ(rgb->at<cv::Vec3b>(0, 0)[2], 30);
  const auto depth = LoadDepthMeters(seq->frames[0]);
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_TRUE(std::isnan(depth->at<float>(0, 0)));
  EXPECT_FLOAT_EQ(depth->at<float>(1, 1), 1.0f);  // 5000 units = 1 m
  // The second frame's files were never written: only loading fails.
  EXPECT_THAT(LoadRgb(seq->frames[1]), StatusIs(absl::StatusCode::kNotFound, "10.066.png"));
  // A file that is not an image.
  tmp_.Write("depth/10.070.png", "not a png");
  EXPECT_THAT(LoadDepthRaw(seq->frames[1]),
              StatusIs(absl::StatusCode::kDataLoss, "cannot decode image"));
  // Colour PNG where depth is expected.
  TumRgbdFrame wrong = seq->frames[0];
  wrong.depth_path = wrong.rgb_path;
  EXPECT_THAT(LoadDepthRaw(wrong), StatusIs(absl::StatusCode::kInvalidArgument, "16-bit"));
}

TEST_F(TumRgbdFolderTest, MalformedListsAndMissingFiles) {
  tmp_.Write("depth.txt", "10.001 depth/10.001.png\n10.07x depth/10.070.png\n");
  EXPECT_THAT(ReadTumRgbdSequence(tmp_.dir()),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "depth.txt:2: timestamp: expected a number, got '10.07x'"));
  tmp_.Write("depth.txt", "10.001\n");
  EXPECT_THAT(ReadTumRgbdSequence(tmp_.dir()),
              StatusIs(absl::StatusCode::kInvalidArgument, "depth.txt:1: expected 2 fields"));
  std::filesystem::remove(tmp_.Path("rgb.txt"));
  EXPECT_THAT(ReadTumRgbdSequence(tmp_.dir()),
              StatusIs(absl::StatusCode::kNotFound, "rgb.txt: no such file"));
  TumRgbdOptions bad;
  bad.max_dt_s = 0.0;
  EXPECT_THAT(ReadTumRgbdSequence(tmp_.dir(), bad),
              StatusIs(absl::StatusCode::kInvalidArgument, "max_dt_s"));
}

TEST(TumFr1RpyTest, AssociatesRealSequence) {
  SIGNMAP_REQUIRE_SHARED_DATA(dir, "tum_fr1_rpy");
  const auto seq = ReadTumRgbdSequence(dir);
  ASSERT_TRUE(seq.ok()) << seq.status();
  EXPECT_THAT(seq->rgb, SizeIs(723));
  EXPECT_THAT(seq->depth, SizeIs(361));
  EXPECT_THAT(seq->groundtruth, SizeIs(2742));
  // Every depth frame (every second Kinect frame) finds its rgb frame; one
  // has no mocap pose within 20 ms (checked with associate.py's algorithm).
  ASSERT_THAT(seq->frames, SizeIs(361));
  EXPECT_EQ(std::count_if(seq->frames.begin(), seq->frames.end(),
                          [](const TumRgbdFrame& f) { return f.groundtruth.has_value(); }),
            360);
  EXPECT_DOUBLE_EQ(seq->frames[0].rgb_stamp_s, 1305031229.528748);
  EXPECT_DOUBLE_EQ(seq->frames[0].depth_stamp_s, 1305031229.528784);
  EXPECT_DOUBLE_EQ(seq->groundtruth[0].position_m.x(), 1.3357);

  const auto rgb = LoadRgb(seq->frames[0]);
  ASSERT_TRUE(rgb.ok()) << rgb.status();
  EXPECT_EQ(rgb->cols, 640);
  EXPECT_EQ(rgb->rows, 480);
  const auto depth = LoadDepthMeters(seq->frames[0]);
  ASSERT_TRUE(depth.ok()) << depth.status();
  const float centre = depth->at<float>(240, 320);
  ASSERT_FALSE(std::isnan(centre));
  EXPECT_GT(centre, 0.3f);  // a desk scene: the centre pixel is 0.3 .. 5 m away
  EXPECT_LT(centre, 5.0f);
}

}  // namespace
}  // namespace signmap::datasets
