// Synthetic checks of signmap::trajectory_eval: exact recovery of known
// alignments, noise statistics, association and pair-selection rules, and
// the small parsers. The comparison with evo's own results on real data is
// in evo_agreement_test.cc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "libs/trajectory_eval/evo_result.h"
#include "libs/trajectory_eval/metrics.h"

namespace signmap::trajectory_eval {
namespace {

using ::testing::ElementsAre;
using ::testing::Pair;

constexpr double kPi = 3.14159265358979323846;

// A smooth 3-D loop with rotating orientation, stamped at 30 Hz.
Trajectory MakeTrajectory(int n, double t0 = 100.0) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(3 * std::cos(a), 2 * std::sin(a), 0.5 * std::sin(3 * a));
    T.linear() = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(0.2 * std::sin(2 * a), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t.poses.push_back(T);
    t.stamps_s.push_back(t0 + i / 30.0);
  }
  return t;
}

Similarity3 KnownSimilarity() {
  Similarity3 s;
  s.scale = 2.5;
  s.rotation = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  s.translation = Eigen::Vector3d(4, -1, 2);
  return s;
}

// est = S⁻¹ applied to ref, so aligning est with S gives ref back.
Trajectory TransformedCopy(const Trajectory& ref, const Similarity3& s) {
  Similarity3 inv;
  inv.scale = 1.0 / s.scale;
  inv.rotation = s.rotation.transpose();
  inv.translation = -inv.scale * (inv.rotation * s.translation);
  return ApplyAlignment(inv, ref);
}

TEST(Alignment, Sim3RecoversKnownSimilarityWithZeroError) {
  const Trajectory ref = MakeTrajectory(300);
  const Similarity3 truth = KnownSimilarity();
  const Trajectory est = TransformedCopy(ref, truth);
  ApeOptions options;
  options.alignment.mode = AlignmentMode::kSim3;
  auto r = ComputeApe(ref, est, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->alignment.scale, 2.5, 1e-12);
  EXPECT_TRUE(r->alignment.rotation.isApprox(truth.rotation, 1e-12));
  EXPECT_TRUE(r->alignment.translation.isApprox(truth.translation, 1e-12));
  EXPECT_LT(r->stats.rmse, 1e-12);
  EXPECT_LT(r->stats.max, 1e-12);
  EXPECT_EQ(r->stats.count, 300u);
  // Orientations come back too: the rotation-angle APE is zero.
  options.relation = PoseRelation::kRotationAngleDeg;
  auto angles = ComputeApe(ref, est, options);
  ASSERT_TRUE(angles.ok());
  EXPECT_LT(angles->stats.max, 1e-6);
  EXPECT_EQ(r->title, "APE w.r.t. translation part (m)\n(with Sim(3) Umeyama alignment)");
}

TEST(Alignment, Se3CannotFixScaleButScaleOnlyAndSe3DoOnRigidCopies) {
  const Trajectory ref = MakeTrajectory(200);
  Similarity3 rigid = KnownSimilarity();
  rigid.scale = 1.0;
  ApeOptions options;
  options.alignment.mode = AlignmentMode::kSe3;
  auto r = ComputeApe(ref, TransformedCopy(ref, rigid), options);
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->stats.rmse, 1e-12);
  EXPECT_DOUBLE_EQ(r->alignment.scale, 1.0);
  // A scaled copy keeps an error under SE(3) ...
  auto scaled = ComputeApe(ref, TransformedCopy(ref, KnownSimilarity()), options);
  ASSERT_TRUE(scaled.ok());
  EXPECT_GT(scaled->stats.rmse, 0.5);
  // ... and a pure scale change is undone by scale-only correction.
  Similarity3 only_scale;
  only_scale.scale = 0.25;
  options.alignment.mode = AlignmentMode::kScaleOnly;
  auto s = ComputeApe(ref, TransformedCopy(ref, only_scale), options);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->alignment.scale, 0.25, 1e-12);
  EXPECT_LT(s->stats.rmse, 1e-12);
  EXPECT_EQ(s->title, "APE w.r.t. translation part (m)\n(scale corrected)");
}

TEST(Alignment, OriginAndFirstNPoses) {
  const Trajectory ref = MakeTrajectory(100);
  Similarity3 rigid = KnownSimilarity();
  rigid.scale = 1.0;
  Trajectory est = TransformedCopy(ref, rigid);
  // Drift after pose 50: only the first 50 poses fit exactly.
  for (size_t i = 50; i < est.size(); ++i) {
    est.poses[i].translation() += Eigen::Vector3d(0.01 * (i - 49.0), 0, 0);
  }
  ApeOptions options;
  options.alignment.mode = AlignmentMode::kOrigin;
  auto origin = ComputeApe(ref, est, options);
  ASSERT_TRUE(origin.ok());
  EXPECT_LT(origin->errors[0], 1e-12);
  EXPECT_LT(origin->errors[49], 1e-9);
  EXPECT_NEAR(origin->errors[99], 0.5, 1e-9);  // the drift is seen as is
  options.alignment = {AlignmentMode::kSe3, 50};
  auto first = ComputeApe(ref, est, options);
  ASSERT_TRUE(first.ok());
  EXPECT_LT(first->errors[49], 1e-9);
  EXPECT_NEAR(first->errors[99], 0.5, 1e-9);
  EXPECT_EQ(first->title,
            "APE w.r.t. translation part (m)\n(with SE(3) Umeyama alignment) (aligned poses: 50)");
}

TEST(Alignment, DegenerateConfigurationsAreErrors) {
  Eigen::Matrix3Xd same(3, 5);
  same.colwise() = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(UmeyamaAlignment(same, same, true).status().code(),
            absl::StatusCode::kFailedPrecondition);
  Eigen::Matrix3Xd line(3, 5);
  for (int i = 0; i < 5; ++i) line.col(i) = Eigen::Vector3d(i, 0, 0);
  EXPECT_EQ(UmeyamaAlignment(line, line, false).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(UmeyamaAlignment(line, same.leftCols(3), false).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE((AlignmentOptions{AlignmentMode::kSe3, 0}).Validate().ok());
}

TEST(Ape, GaussianNoiseGivesRmseSigmaSqrt3) {
  const Trajectory ref = MakeTrajectory(20000);
  Trajectory est = ref;
  std::mt19937 rng(7);
  const double sigma = 0.05;
  std::normal_distribution<double> noise(0.0, sigma);
  for (auto& T : est.poses) T.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  for (AlignmentMode mode : {AlignmentMode::kNone, AlignmentMode::kSe3, AlignmentMode::kSim3}) {
    ApeOptions options;
    options.alignment.mode = mode;
    auto r = ComputeApe(ref, est, options);
    ASSERT_TRUE(r.ok());
    // E[e²] = 3σ²; with 60,000 squared normals the RMSE is within ~0.5 %.
    EXPECT_NEAR(r->stats.rmse, sigma * std::sqrt(3.0), 0.01 * sigma * std::sqrt(3.0));
    // |e| follows a Maxwell distribution: mean 2σ·sqrt(2/π).
    EXPECT_NEAR(r->stats.mean, 2 * sigma * std::sqrt(2 / kPi), 0.01 * sigma);
  }
}

TEST(Statistics, MatchNumpyDefinitions) {
  auto s = ComputeStatistics({4, 1, 3, 2});
  ASSERT_TRUE(s.ok());
  EXPECT_DOUBLE_EQ(s->mean, 2.5);
  EXPECT_DOUBLE_EQ(s->median, 2.5);           // mean of the two middle values
  EXPECT_DOUBLE_EQ(s->std, std::sqrt(1.25));  // population std (ddof = 0)
  EXPECT_DOUBLE_EQ(s->sse, 30);
  EXPECT_DOUBLE_EQ(s->rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s->min, 1);
  EXPECT_DOUBLE_EQ(s->max, 4);
  EXPECT_DOUBLE_EQ(ComputeStatistics({5, 1, 3})->median, 3);
  EXPECT_FALSE(ComputeStatistics({}).ok());
  EXPECT_FALSE(ComputeStatistics({1, NAN}).ok());
  EXPECT_EQ(FormatStatistics("T", *s),
            "T\n\n       max\t4.000000\n      mean\t2.500000\n    median\t2.500000\n"
            "       min\t1.000000\n      rmse\t2.738613\n       sse\t30.000000\n"
            "       std\t1.118034\n");
}

Trajectory Stamped(const std::vector<double>& stamps) {
  Trajectory t;
  for (double s : stamps) {
    t.stamps_s.push_back(s);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = s;
    t.poses.push_back(T);
  }
  return t;
}

std::vector<std::pair<size_t, size_t>> Pairs(const std::vector<IndexPair>& p) {
  std::vector<std::pair<size_t, size_t>> out;
  for (const auto& x : p) out.emplace_back(x.ref, x.est);
  return out;
}

TEST(Association, EvoNearestMatchesShorterToLonger) {
  const Trajectory ref = Stamped({0.0, 0.1, 0.2, 0.3, 0.4, 0.5});
  const Trajectory est = Stamped({0.105, 0.31, 0.45, 0.515});
  AssociationOptions options;
  options.max_diff_s = 0.02;
  auto m = MatchStamps(ref, est, options);
  ASSERT_TRUE(m.ok());
  // 0.45 is 0.05 from both neighbours: dropped.
  EXPECT_THAT(Pairs(*m), ElementsAre(Pair(1, 0), Pair(3, 1), Pair(5, 3)));
  // A time offset shifts the estimate's stamps.
  options.offset_s = -0.05;
  EXPECT_THAT(Pairs(*MatchStamps(ref, est, options)), ElementsAre(Pair(4, 2)));
  // Ties go to the first index, as numpy's argmin.
  options = {};
  options.max_diff_s = 1.0;
  EXPECT_THAT(Pairs(*MatchStamps(Stamped({0.0, 2.0}), Stamped({1.0}), options)),
              ElementsAre(Pair(0, 0)));
  // Boundary: evo accepts |Δt| == max_diff.
  options.max_diff_s = 0.5;
  EXPECT_EQ(MatchStamps(Stamped({0.0, 1.0}), Stamped({0.5}), options)->size(), 1u);
}

TEST(Association, OneToOneLikeTumAssociatePy) {
  // Two reference stamps near the same estimate stamp: evo pairs both with
  // it, associate.py only the closer one.
  const Trajectory ref = Stamped({0.99, 1.005});
  const Trajectory est = Stamped({0.0, 1.0, 2.0});
  AssociationOptions options;
  options.max_diff_s = 0.02;
  EXPECT_THAT(Pairs(*MatchStamps(ref, est, options)), ElementsAre(Pair(0, 1), Pair(1, 1)));
  options.method = AssociationMethod::kOneToOne;
  EXPECT_THAT(Pairs(*MatchStamps(ref, est, options)), ElementsAre(Pair(1, 1)));
  // Strictly below max_diff in associate.py.
  options.max_diff_s = 0.5;
  EXPECT_TRUE(MatchStamps(Stamped({0.0}), Stamped({0.5}), options)->empty());
}

TEST(Association, FastPathOnSortedStampsEqualsEvoBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::vector<double> long_stamps, short_stamps;
  for (int i = 0; i < 400; ++i) long_stamps.push_back(std::round(u(rng) * 100) / 100);
  std::sort(long_stamps.begin(), long_stamps.end());  // with repeated stamps
  for (int i = 0; i < 150; ++i) short_stamps.push_back(std::round(u(rng) * 200) / 200);
  AssociationOptions options;
  options.max_diff_s = 0.004;
  options.offset_s = 0.0025;
  auto fast = MatchStamps(Stamped(long_stamps), Stamped(short_stamps), options);
  ASSERT_TRUE(fast.ok());
  std::vector<std::pair<size_t, size_t>> brute;  // evo's loop, literally
  for (size_t j = 0; j < short_stamps.size(); ++j) {
    size_t best = 0;
    for (size_t i = 1; i < long_stamps.size(); ++i) {
      if (std::abs(long_stamps[i] - options.offset_s - short_stamps[j]) <
          std::abs(long_stamps[best] - options.offset_s - short_stamps[j])) {
        best = i;
      }
    }
    if (std::abs(long_stamps[best] - options.offset_s - short_stamps[j]) <= options.max_diff_s) {
      brute.emplace_back(best, j);
    }
  }
  EXPECT_GT(brute.size(), 20u);
  EXPECT_EQ(Pairs(*fast), brute);
}

TEST(Association, ErrorsAndPaths) {
  AssociationOptions options;
  EXPECT_EQ(Associate(Stamped({0}), Stamped({5}), options).status().code(),
            absl::StatusCode::kFailedPrecondition);
  Trajectory path_a = Stamped({0, 1, 2}), path_b = Stamped({0, 1});
  path_a.stamps_s.clear();
  path_b.stamps_s.clear();
  EXPECT_EQ(Associate(path_a, path_b).status().code(), absl::StatusCode::kInvalidArgument);
  auto same = Associate(path_a, path_a);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->pairs.size(), 3u);
  options.max_diff_s = -1;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(Rpe, PairsByFramesAndMeters) {
  const Trajectory line = Stamped({0, 1, 2, 3, 4, 5, 6, 7, 8, 9});  // 1 m steps
  RpeOptions options;
  options.delta = 3;
  EXPECT_THAT(*RpePairs(line, options), ElementsAre(Pair(0, 3), Pair(3, 6), Pair(6, 9)));
  options.all_pairs = true;
  EXPECT_EQ(RpePairs(line, options)->size(), 7u);
  options.all_pairs = false;
  options.delta_unit = DeltaUnit::kMeters;
  options.delta = 2.5;
  // evo: ids where the path since the last id reaches 2.5 m; pose 0 is no id.
  EXPECT_THAT(*RpePairs(line, options), ElementsAre(Pair(3, 6), Pair(6, 9)));
  options.all_pairs = true;
  options.delta = 2.0;
  EXPECT_EQ(RpePairs(line, options)->size(), 8u);  // (i, i + 2)
  options.delta = 50;
  EXPECT_EQ(RpePairs(line, options).status().code(), absl::StatusCode::kFailedPrecondition);
  options.delta_unit = DeltaUnit::kFrames;
  options.delta = 1.5;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(Rpe, RigidMotionOfTheEstimateDoesNotChangeIt) {
  const Trajectory ref = MakeTrajectory(300);
  Similarity3 rigid = KnownSimilarity();
  rigid.scale = 1.0;
  RpeOptions options;
  options.delta = 10;
  auto r = ComputeRpe(ref, TransformedCopy(ref, rigid), options);
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->stats.max, 1e-12);
  EXPECT_EQ(r->title,
            "RPE w.r.t. translation part (m)\nfor delta = 10 (frames) using consecutive "
            "pairs\n(not aligned)");
  // A heading drift of 1° per frame (about the world z axis) shows in the
  // rotation RPE as 10° per 10-frame pair.
  Trajectory turned = ref;
  for (size_t i = 0; i < turned.size(); ++i) {
    turned.poses[i].linear() =
        Eigen::AngleAxisd(i * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        ref.poses[i].linear();
  }
  options.relation = PoseRelation::kRotationAngleDeg;
  auto rot = ComputeRpe(ref, turned, options);
  ASSERT_TRUE(rot.ok());
  EXPECT_NEAR(rot->stats.min, 10.0, 1e-9);
  EXPECT_NEAR(rot->stats.max, 10.0, 1e-9);
}

TEST(Readers, EurocCsvAndParsers) {
  auto t = ParseEurocCsv(
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z []\n1403715524907143168,1,2,3,1,0,0,0,9\n1403715524912143104, 4, 5, 6, 0, 0, 0, 1\n",
      "gt.csv");
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_EQ(t->size(), 2u);
  EXPECT_DOUBLE_EQ(t->stamps_s[0], 1403715524907143168.0 / 1e9);
  EXPECT_EQ(t->position(1), Eigen::Vector3d(4, 5, 6));
  EXPECT_NEAR(Eigen::AngleAxisd(t->poses[1].linear()).angle(), kPi, 1e-12);  // qz = 1
  EXPECT_THAT(ParseEurocCsv("1,2,3\n", "x.csv").status().message(),
              ::testing::HasSubstr("x.csv:1"));
  auto json = ParseFlatJson(R"({"title": "a\nb \"q\"", "rmse": 1.5e-3, "n": NaN})");
  ASSERT_TRUE(json.ok()) << json.status();
  EXPECT_EQ(json->strings["title"], "a\nb \"q\"");
  EXPECT_DOUBLE_EQ(json->numbers["rmse"], 1.5e-3);
  EXPECT_FALSE(ParseFlatJson("[1]").ok());
  EXPECT_FALSE(ParseNpyFloat64("garbage").ok());
  EXPECT_FALSE(ReadZipEntries("PK not really").ok());
}

}  // namespace
}  // namespace signmap::trajectory_eval
