// Tests of the true-correspondence computation (projection round trip,
// occlusion, missing depth, rendered plate corners with exact poses) and, when
// the shared TUM data is present, of I-ORB ≥ G-ORB on fr1_rpy pairs.
#include "libs/vision/matching_eval.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "libs/sim/builtin_worlds.h"
#include "libs/sim/camera.h"

namespace signmap::vision {
namespace {

ViewPair ConstantDepthPair(float depth_a, float depth_b) {
  ViewPair p;
  p.a.image = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  p.b.image = p.a.image;
  p.a.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(depth_a));
  p.b.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(depth_b));
  return p;
}

TEST(CorrespondenceTest, IdentityPoseRoundTripsThroughDistortion) {
  const CameraIntrinsics k = TumFreiburg1Intrinsics();
  const ViewPair p = ConstantDepthPair(2.0f, 2.0f);
  for (const cv::Point2f px : {cv::Point2f(20, 20), cv::Point2f(620, 460), cv::Point2f(318, 255),
                               cv::Point2f(600, 30)}) {
    const Correspondence c = PredictCorrespondence(p, k, px);
    ASSERT_EQ(c.status, CorrespondenceStatus::kVisible);
    EXPECT_NEAR(c.pixel_b.x(), px.x, 1e-3);
    EXPECT_NEAR(c.pixel_b.y(), px.y, 1e-3);
    EXPECT_NEAR(c.depth_b_m, 2.0, 1e-6);
    EXPECT_TRUE(c.depth_checked_b);
  }
}

TEST(CorrespondenceTest, PureTranslationShiftsByDisparity) {
  // b is 0.1 m to the right of a (x of the optical frame): a point at 2 m
  // moves fx · 0.1 / 2 px to the left.
  CameraIntrinsics k;  // 525 px pinhole
  ViewPair p = ConstantDepthPair(2.0f, 2.0f);
  p.b.T_world_camera.translation() = Eigen::Vector3d(0.1, 0, 0);
  const Correspondence c = PredictCorrespondence(p, k, cv::Point2f(300, 200));
  ASSERT_EQ(c.status, CorrespondenceStatus::kVisible);
  EXPECT_NEAR(c.pixel_b.x(), 300 - 525 * 0.05, 1e-9);
  EXPECT_NEAR(c.pixel_b.y(), 200, 1e-9);
}

TEST(CorrespondenceTest, OcclusionMissingDepthAndOutOfView) {
  const CameraIntrinsics k;
  EXPECT_EQ(PredictCorrespondence(ConstantDepthPair(2.0f, 1.0f), k, {100, 100}).status,
            CorrespondenceStatus::kOccluded);
  EXPECT_EQ(PredictCorrespondence(ConstantDepthPair(NAN, 1.0f), k, {100, 100}).status,
            CorrespondenceStatus::kNoDepth);
  EXPECT_EQ(PredictCorrespondence(ConstantDepthPair(0.0f, 1.0f), k, {100, 100}).status,
            CorrespondenceStatus::kNoDepth);
  // Missing depth in b: the reprojection decides alone.
  const Correspondence c = PredictCorrespondence(ConstantDepthPair(2.0f, 0.0f), k, {100, 100});
  EXPECT_EQ(c.status, CorrespondenceStatus::kVisible);
  EXPECT_FALSE(c.depth_checked_b);
  // A depth step inside the 3×3 neighbourhood: no trustworthy depth.
  ViewPair edge = ConstantDepthPair(2.0f, 2.0f);
  edge.a.depth_m.at<float>(101, 101) = 3.0f;
  EXPECT_EQ(PredictCorrespondence(edge, k, {100, 100}).status, CorrespondenceStatus::kNoDepth);
  // b turned 90°: out of view.
  ViewPair turned = ConstantDepthPair(2.0f, 2.0f);
  turned.b.T_world_camera.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).matrix();
  EXPECT_EQ(PredictCorrespondence(turned, k, {320, 240}).status, CorrespondenceStatus::kOutOfView);
}

TEST(CorrespondenceTest, CheckMatchesValidatesInput) {
  const ViewPair p = ConstantDepthPair(2.0f, 2.0f);
  std::vector<cv::KeyPoint> kps = {cv::KeyPoint(100, 100, 31), cv::KeyPoint(104, 100, 31)};
  auto checks = CheckMatches(p, CameraIntrinsics(), kps, kps, {cv::DMatch(0, 0, 0), cv::DMatch(0, 1, 0)});
  ASSERT_TRUE(checks.ok()) << checks.status();
  EXPECT_TRUE((*checks)[0].CorrectAt(3.0));
  EXPECT_NEAR((*checks)[1].error_px, 4.0, 1e-4);
  EXPECT_FALSE((*checks)[1].CorrectAt(3.0));
  EXPECT_TRUE((*checks)[1].CorrectAt(5.0));
  EXPECT_EQ(CheckMatches(p, CameraIntrinsics(), kps, kps, {cv::DMatch(0, 7, 0)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  CameraIntrinsics small;
  small.width_px = 320;
  EXPECT_FALSE(CheckMatches(p, small, kps, kps, {}).ok());
}

// Rendered doorplate corners: the renderer reports each plate's corners
// projected from their 3D positions; back-projecting A's corners with A's
// rendered depth and predicting them in B must land on B's reported corners.
TEST(CorrespondenceTest, RenderedPlateCornersAgreeToSubPixel) {
  absl::StatusOr<sim::World> world = sim::BuiltinWorld("hotel5");
  ASSERT_TRUE(world.ok());
  sim::CameraOptions o;
  o.difficulty = sim::Difficulty::kClean;
  o.render_depth = true;
  auto renderer = sim::CameraRenderer::Create(*world, o);
  ASSERT_TRUE(renderer.ok()) << renderer.status();
  int corners = 0;
  double worst = 0;
  for (double x0 : {8.0, 17.0, 30.0}) {
    const Pose2D base_a{x0, -0.2, 0.0};
    sim::CameraMount mount;
    mount.pan_rad = sim::PanTowardNearestPlate(*world, base_a, mount).pan_rad;
    const Pose2D base_b = base_a * Pose2D{0.25, 0.05, 4.0 * M_PI / 180};
    const sim::RenderedView va = (*renderer)->Render(base_a, mount, 0);
    const sim::RenderedView vb = (*renderer)->Render(base_b, mount, 1);
    ViewPair pair;
    pair.a = {va.bgr, va.depth_m, va.T_map_camera, 0.0};
    pair.b = {vb.bgr, vb.depth_m, vb.T_map_camera, 0.0};
    for (const sim::VisibleText& ta : va.texts) {
      // Near plates only: far down the corridor the wall is seen at a grazing
      // angle (depth changes by > 0.3 m per pixel) and beyond max_depth_m.
      // (visible_fraction counts rendered pixels: ~0.99 for a whole plate.)
      if (ta.visible_fraction < 0.95 || ta.distance_m > 6.0) continue;
      for (const sim::VisibleText& tb : vb.texts) {
        if (tb.source != ta.source || tb.index != ta.index || tb.visible_fraction < 0.95) continue;
        for (int c = 0; c < 4; ++c) {
          const Correspondence pred = PredictCorrespondence(pair, o.intrinsics, ta.corners_px[c]);
          if (pred.status != CorrespondenceStatus::kVisible) {
            const cv::Point2f q = ta.corners_px[c];
            const cv::Rect r(cvRound(q.x) - 2, cvRound(q.y) - 2, 5, 5);
            ADD_FAILURE() << x0 << " corner " << c << " at " << q << " status "
                          << static_cast<int>(pred.status) << "\n" << va.depth_m(r & cv::Rect(0, 0, 640, 480));
            continue;
          }
          const double e = std::hypot(pred.pixel_b.x() - tb.corners_px[c].x,
                                      pred.pixel_b.y() - tb.corners_px[c].y);
          worst = std::max(worst, e);
          EXPECT_LT(e, 0.5) << "x0 " << x0 << " corner " << c;
          ++corners;
        }
      }
    }
  }
  EXPECT_GE(corners, 8);
  std::printf("%d plate corners, worst error %.3f px\n", corners, worst);
}

TEST(MatchingEvalTest, TumIOrbAtLeastAsAccurateAsGOrb) {
  const std::string folder = std::string(SIGNMAP_SHARED_DATA_DIR) + "/tum_fr1_rpy";
  if (!std::filesystem::exists(folder + "/rgb.txt")) GTEST_SKIP() << "no " << folder;
  cv::setNumThreads(1);
  absl::StatusOr<std::vector<ViewPair>> pairs = LoadTumPairs(folder, 12, 2);
  ASSERT_TRUE(pairs.ok()) << pairs.status();
  const CameraIntrinsics k = TumFreiburg1Intrinsics();
  std::vector<ViewPair> refined;
  for (ViewPair& p : *pairs)
    if (RefineRotationWithSift(&p, k).applied) refined.push_back(std::move(p));
  ASSERT_GE(refined.size(), 8u);
  std::vector<MethodSpec> methods;
  for (const MethodSpec& m : Table3Methods())
    if (m.name == "G-ORB" || m.name == "I-ORB") methods.push_back(m);
  ASSERT_EQ(methods.size(), 2u);
  auto stats = EvaluateMatching(refined, k, methods);
  ASSERT_TRUE(stats.ok()) << stats.status();
  const MatchingStats& g = (*stats)[0];
  const MatchingStats& i = (*stats)[1];
  std::printf("%s", MarkdownTable("TUM fr1_rpy, gap 2", *stats).c_str());
  ASSERT_GT(g.evaluated, 1000);
  ASSERT_GT(i.evaluated, 500);
  EXPECT_GE(i.Accuracy(0), g.Accuracy(0));  // 3 px
  EXPECT_GE(i.Accuracy(1), g.Accuracy(1));  // 5 px
}

}  // namespace
}  // namespace signmap::vision
