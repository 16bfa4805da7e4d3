// Tests of brute-force matching and of paper 002's constraints (eq 3, eqs
// 4–5): hand-checked values, and a synthetic pair related by a known affine
// warp with 30 % injected wrong matches.
#include "libs/vision/matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "libs/vision/test_images.h"

namespace signmap::vision {
namespace {

cv::Mat Texture(uint64_t seed) { return testing::RandomTexture(seed); }

TEST(GeometricConstraintTest, ScoresMatchEquation3ByHand) {
  // Three points, B = A shifted: all distances agree, r = 1, W(i) = Σ 1/(1+d).
  const std::vector<cv::Point2f> p = {{0, 0}, {3, 0}, {0, 4}};
  std::vector<cv::Point2f> q;
  for (const cv::Point2f& x : p) q.push_back(x + cv::Point2f(10, 10));
  const std::vector<double> w = GeometricCharacteristicScores(p, q);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR(w[0], 1 / 4.0 + 1 / 5.0, 1e-12);
  EXPECT_NEAR(w[1], 1 / 4.0 + 1 / 6.0, 1e-12);
  EXPECT_NEAR(w[2], 1 / 5.0 + 1 / 6.0, 1e-12);
  // Move point 2 in B: d_P(0,2) = 4, d_Q(0,2) = 8, D = 6, r = exp(−4/6).
  q[2] = q[0] + cv::Point2f(0, 8);
  const double d12q = std::hypot(3.0, 8.0);
  const double d12 = 0.5 * (5 + d12q);
  EXPECT_NEAR(GeometricCharacteristicScores(p, q)[2],
              std::exp(-4.0 / 6) / 7 + std::exp(-std::abs(5 - d12q) / d12) / (1 + d12), 1e-12);
}

TEST(GeometricConstraintTest, KeepsAboveStdOfW) {
  // A regular grid that moves rigidly, plus one match whose B end is far
  // away: its W is small and it is the one below Std(W).
  std::vector<cv::Point2f> p, q;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 6; ++x) {
      p.emplace_back(100 + 20 * x, 100 + 20 * y);
      q.emplace_back(130 + 20 * x, 90 + 20 * y);
    }
  p.emplace_back(150, 150);
  q.emplace_back(600, 450);
  const std::vector<bool> keep = GeometricCharacteristicConstraint(p, q);
  EXPECT_FALSE(keep.back());
  EXPECT_EQ(std::count(keep.begin(), keep.end(), true), 36);
}

TEST(AffineConstraintTest, KeepsAffineNeighbourhoodsRejectsSwaps) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 400);
  std::vector<cv::Point2f> p, q;
  // B = rotation by 20°, scale 1.1, shift — an affine map keeps neighbour ranks.
  const float c = 1.1f * std::cos(0.35f), s = 1.1f * std::sin(0.35f);
  for (int i = 0; i < 200; ++i) {
    const cv::Point2f a(u(rng), u(rng));
    p.push_back(a);
    q.emplace_back(c * a.x - s * a.y + 50, s * a.x + c * a.y + 20);
  }
  std::swap(q[0], q[100]);  // two wrong matches
  const std::vector<bool> keep = AffineInvariantConstraint(p, q, 10);
  EXPECT_FALSE(keep[0]);
  EXPECT_FALSE(keep[100]);
  EXPECT_GE(std::count(keep.begin(), keep.end(), true), 190);
  // Too few matches to judge: all kept.
  EXPECT_EQ(AffineInvariantConstraint({{0, 0}, {1, 1}, {2, 2}}, {{5, 5}, {0, 0}, {9, 1}}, 10),
            std::vector<bool>(3, true));
}

TEST(BruteForceTest, RatioAndCrossCheck) {
  // Descriptors a0 = zeros, a1 = ones in the first byte; b0 = a0 with 1 bit,
  // b1 = a0 with 2 bits: both b are nearest to a0.
  cv::Mat a = cv::Mat::zeros(2, 32, CV_8UC1), b = cv::Mat::zeros(2, 32, CV_8UC1);
  a.at<uchar>(1, 0) = 0xff;
  b.at<uchar>(0, 1) = 0x01;
  b.at<uchar>(1, 1) = 0x03;
  BruteForceOptions o;
  o.cross_check = false;
  auto m = BruteForceMatch(a, b, o);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m->size(), 2u);  // a0→b0, a1→b0
  EXPECT_EQ((*m)[1].trainIdx, 0);
  o.cross_check = true;  // b0's nearest is a0: a1→b0 is not mutual
  m = BruteForceMatch(a, b, o);
  ASSERT_EQ(m->size(), 1u);
  EXPECT_EQ((*m)[0].queryIdx, 0);
  o.ratio = 0.4;  // a0: 1 vs 2 bits, 1 < 0.4·2 fails
  EXPECT_TRUE(BruteForceMatch(a, b, o)->empty());
  EXPECT_EQ(BruteForceMatch(cv::Mat(2, 16, CV_8UC1), b, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(BruteForceMatch(cv::Mat(), b, {})->empty());
}

// The synthetic pair: a textured image and its affine warp (rotation 12°,
// scale 1.08, shift). The correct G-ORB rough matches plus injected random
// wrong ones (30 % of the list). I-ORB's constraints must raise the precision
// above G-ORB's and keep most of the correct matches.
TEST(IOrbConstraintsTest, RejectInjectedOutliersOnAffinePair) {
  const cv::Mat a = Texture(5);
  const cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(320, 240), 12.0, 1.08);
  cv::Mat b;
  cv::warpAffine(a, b, M, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  auto extractor = CreateOrbExtractor(GOrbExtractorOptions());
  ASSERT_TRUE(extractor.ok());
  const OrbFeatures fa = *(*extractor)->Extract(a), fb = *(*extractor)->Extract(b);
  auto is_correct = [&](const cv::DMatch& m) {
    const cv::Point2f pa = fa.keypoints[m.queryIdx].pt, pb = fb.keypoints[m.trainIdx].pt;
    const double x = M.at<double>(0, 0) * pa.x + M.at<double>(0, 1) * pa.y + M.at<double>(0, 2);
    const double y = M.at<double>(1, 0) * pa.x + M.at<double>(1, 1) * pa.y + M.at<double>(1, 2);
    return std::hypot(x - pb.x, y - pb.y) < 3.0;
  };
  auto rough = BruteForceMatch(fa.descriptors, fb.descriptors, {});
  ASSERT_TRUE(rough.ok());
  // The correct rough matches, then 30 % of the list injected wrong ones.
  std::vector<cv::DMatch> list;
  std::copy_if(rough->begin(), rough->end(), std::back_inserter(list), is_correct);
  const int wanted_wrong = static_cast<int>(0.3 / 0.7 * list.size());
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> qa(0, static_cast<int>(fa.keypoints.size()) - 1),
      qb(0, static_cast<int>(fb.keypoints.size()) - 1);
  for (int injected = 0; injected < wanted_wrong;) {
    const cv::DMatch m(qa(rng), qb(rng), 100.0f);
    if (is_correct(m)) continue;
    list.push_back(m);
    ++injected;
  }
  std::shuffle(list.begin(), list.end(), rng);
  const int correct_in = static_cast<int>(std::count_if(list.begin(), list.end(), is_correct));
  const double precision_g = static_cast<double>(correct_in) / list.size();
  ASSERT_GT(list.size(), 500u);

  ConstraintReport report;
  auto kept = ApplyIOrbConstraints(fa.keypoints, fb.keypoints, list, IOrbConstraintOptions(), &report);
  ASSERT_TRUE(kept.ok()) << kept.status();
  const int correct_out = static_cast<int>(std::count_if(kept->begin(), kept->end(), is_correct));
  const double precision_i = static_cast<double>(correct_out) / kept->size();
  const double recall_i = static_cast<double>(correct_out) / correct_in;
  EXPECT_EQ(report.rough, static_cast<int>(list.size()));
  EXPECT_EQ(report.after_affine, static_cast<int>(kept->size()));
  EXPECT_LT(precision_g, 0.72);
  EXPECT_GT(precision_i, precision_g);
  EXPECT_GT(precision_i, 0.95);
  EXPECT_GT(recall_i, 0.80);
  RecordProperty("precision_g", std::to_string(precision_g));
  RecordProperty("precision_i", std::to_string(precision_i));
  RecordProperty("recall_i", std::to_string(recall_i));
  std::printf("G-ORB precision %.3f; I-ORB precision %.3f recall %.3f (eq 3 kept %d of %d)\n",
              precision_g, precision_i, recall_i, report.after_geometric, report.rough);

  // The matcher object runs the same pipeline on the features.
  auto matcher = CreateFeatureMatcher(IOrbMatcherOptions());
  ASSERT_TRUE(matcher.ok());
  EXPECT_EQ((*matcher)->Name(), "I-ORB");
  auto direct = (*matcher)->Match(fa, fb);
  ASSERT_TRUE(direct.ok());
  EXPECT_GT(std::count_if(direct->begin(), direct->end(), is_correct), 0.95 * direct->size());
}

TEST(IOrbConstraintsTest, OutOfRangeIndexIsInvalidArgument) {
  std::vector<cv::KeyPoint> k(3, cv::KeyPoint(1, 1, 31));
  EXPECT_EQ(ApplyIOrbConstraints(k, k, {cv::DMatch(0, 5, 0)}, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  IOrbConstraintOptions o;
  o.k = 2;
  EXPECT_EQ(ApplyIOrbConstraints(k, k, {}, o).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace signmap::vision
