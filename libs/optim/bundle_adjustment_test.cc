// Bundle adjustment and motion-only BA on a synthetic corridor with exact
// truth: 10 cameras, 500 points on the walls of a 1.85 m corridor, poses
// perturbed by 5 cm / 2°, points by 10 cm, 1 px noise and 5 % outliers.
#include "libs/optim/bundle_adjustment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "libs/optim/test_scenes.h"

namespace signmap::optim {
namespace {

using ::testing::HasSubstr;
using testing::CentreErrorM;
using testing::CorridorScene;
using testing::MakeCorridorScene;
using testing::RotationErrorRad;

constexpr double kDeg = M_PI / 180.0;

struct PoseErrors {
  double max_centre_m = 0, max_rot_rad = 0;
  double rms_centre_m = 0, rms_rot_rad = 0;  // over the free poses
};

PoseErrors Errors(const CorridorScene& s) {
  PoseErrors e;
  int n = 0;
  for (size_t i = 0; i < s.true_T_cw.size(); ++i) {
    const double c = CentreErrorM(s.problem.poses[i].T_cw, s.true_T_cw[i]);
    const double r = RotationErrorRad(s.problem.poses[i].T_cw, s.true_T_cw[i]);
    e.max_centre_m = std::max(e.max_centre_m, c);
    e.max_rot_rad = std::max(e.max_rot_rad, r);
    if (s.problem.poses[i].fixed) continue;
    e.rms_centre_m += c * c;
    e.rms_rot_rad += r * r;
    ++n;
  }
  e.rms_centre_m = std::sqrt(e.rms_centre_m / n);
  e.rms_rot_rad = std::sqrt(e.rms_rot_rad / n);
  return e;
}

// Sum of chi2 over the observations flagged inlier, for the problem's current
// estimate or for the truth.
double InlierChi2(const CorridorScene& s, const std::vector<bool>& inlier, bool at_truth) {
  double chi2 = 0;
  for (size_t i = 0; i < inlier.size(); ++i) {
    if (!inlier[i]) continue;
    const BaObservation& o = s.problem.observations[i];
    const Eigen::Isometry3d& T = at_truth ? s.true_T_cw[o.pose] : s.problem.poses[o.pose].T_cw;
    const Eigen::Vector3d p = T * (at_truth ? s.true_p_w[o.point] : s.problem.points[o.point].p_w);
    const Eigen::Vector2d uv(s.problem.camera.fx * p.x() / p.z() + s.problem.camera.cx,
                             s.problem.camera.fy * p.y() / p.z() + s.problem.camera.cy);
    chi2 += (uv - o.uv).squaredNorm() / (o.sigma_px * o.sigma_px);
  }
  return chi2;
}

double MedianPointError(const CorridorScene& s) {
  std::vector<double> d;
  for (size_t j = 0; j < s.true_p_w.size(); ++j) d.push_back((s.problem.points[j].p_w - s.true_p_w[j]).norm());
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

TEST(BundleAdjustTest, CorridorSceneRecoversTruthAndFlagsOutliers) {
  CorridorScene scene = MakeCorridorScene();  // poses 0 and 9 fixed
  ASSERT_GT(scene.problem.observations.size(), 3000u);
  const PoseErrors before = Errors(scene);
  const double points_before = MedianPointError(scene);
  EXPECT_GT(before.max_centre_m, 0.04);
  EXPECT_GT(before.max_rot_rad, 1.5 * kDeg);

  auto summary = BundleAdjust(scene.problem);
  ASSERT_TRUE(summary.ok()) << summary.status();
  const PoseErrors after = Errors(scene);
  std::printf("pose error rms %.4f m %.4f deg, max %.4f m %.4f deg; median point error %.3f -> %.3f m; "
              "rmse %.3f -> %.3f px, %d iterations\n",
              after.rms_centre_m, after.rms_rot_rad / kDeg, after.max_centre_m, after.max_rot_rad / kDeg,
              points_before, MedianPointError(scene), summary->initial_rmse_px, summary->final_rmse_px,
              summary->iterations);
  // What remains is the estimation error of this geometry at 1 px (forward
  // motion down a corridor), not a convergence failure: the estimate fits
  // the inliers better than the truth does (checked below).
  EXPECT_LT(after.rms_centre_m, 0.01);
  EXPECT_LT(after.rms_rot_rad, 0.1 * kDeg);
  EXPECT_LT(after.max_centre_m, 0.015);
  EXPECT_LT(after.max_rot_rad, 0.15 * kDeg);
  EXPECT_LT(MedianPointError(scene), 0.6 * points_before);
  EXPECT_LE(InlierChi2(scene, summary->inlier, false), InlierChi2(scene, summary->inlier, true));

  // 1 px per axis: the norm of the error has RMSE sqrt(2) px; the 95 % chi2
  // test trims the tail a little.
  EXPECT_GT(summary->initial_rmse_px, 5.0);
  EXPECT_GT(summary->final_rmse_px, 1.1);
  EXPECT_LT(summary->final_rmse_px, 1.45);

  int outliers = 0, outliers_flagged = 0, inliers = 0, inliers_kept = 0;
  for (size_t i = 0; i < scene.is_outlier.size(); ++i) {
    if (scene.is_outlier[i]) {
      ++outliers;
      outliers_flagged += !summary->inlier[i];
    } else {
      ++inliers;
      inliers_kept += summary->inlier[i];
    }
  }
  ASSERT_GT(outliers, 100);
  EXPECT_EQ(outliers_flagged, outliers);
  // The chi2 test at 95 % rejects ~5 % of true inliers by design.
  EXPECT_GT(inliers_kept, 0.93 * inliers);
  EXPECT_EQ(summary->num_inliers, inliers_kept + (outliers - outliers_flagged));
}

TEST(BundleAdjustTest, NoiseFreePixelsConvergeToTheTruth) {
  // Only the 5 % outliers disturb the pixels: BA must land on the truth.
  testing::CorridorSceneOptions o;
  o.pixel_noise_px = 0.0;
  CorridorScene scene = MakeCorridorScene(o);
  auto summary = BundleAdjust(scene.problem);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_LT(Errors(scene).max_centre_m, 1e-4);
  EXPECT_LT(Errors(scene).max_rot_rad, 1e-3 * kDeg);
  EXPECT_LT(MedianPointError(scene), 1e-4);
  EXPECT_LT(summary->final_rmse_px, 1e-3);
  for (size_t i = 0; i < scene.is_outlier.size(); ++i) EXPECT_NE(summary->inlier[i], scene.is_outlier[i]) << i;
}

TEST(BundleAdjustTest, TwoThreadsGiveTheSameResult) {
  CorridorScene a = MakeCorridorScene(), b = MakeCorridorScene();
  BaOptions options;
  auto sa = BundleAdjust(a.problem, options);
  options.num_threads = 2;
  auto sb = BundleAdjust(b.problem, options);
  ASSERT_TRUE(sa.ok() && sb.ok());
  for (size_t i = 0; i < a.problem.poses.size(); ++i) {
    EXPECT_LT(CentreErrorM(a.problem.poses[i].T_cw, b.problem.poses[i].T_cw), 1e-6);
  }
}

TEST(BundleAdjustTest, FixedPointsAloneFixTheGauge) {
  // Localization mode: map points held, every pose free.
  testing::CorridorSceneOptions o;
  o.fixed_poses = {};
  o.point_perturbation_m = 0.0;
  o.outlier_fraction = 0.0;
  CorridorScene scene = MakeCorridorScene(o);
  for (auto& p : scene.problem.points) p.fixed = true;
  auto summary = BundleAdjust(scene.problem);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_LT(Errors(scene).max_centre_m, 0.01);
  EXPECT_LT(Errors(scene).max_rot_rad, 0.1 * kDeg);
}

TEST(BundleAdjustTest, PosePriorFixesTheGauge) {
  testing::CorridorSceneOptions o;
  o.fixed_poses = {};
  CorridorScene scene = MakeCorridorScene(o);
  // Priors at the truth of the end poses (as odometry would give).
  for (int i : {0, 9}) {
    BaPosePrior prior;
    prior.pose = i;
    prior.T_cw = scene.true_T_cw[i];
    prior.information.diagonal() << 1e6, 1e6, 1e6, 1e6, 1e6, 1e6;  // 1 mrad, 1 mm
    scene.problem.pose_priors.push_back(prior);
  }
  auto summary = BundleAdjust(scene.problem);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_LT(Errors(scene).rms_centre_m, 0.01);
  EXPECT_LT(Errors(scene).rms_rot_rad, 0.1 * kDeg);
  EXPECT_LT(CentreErrorM(scene.problem.poses[0].T_cw, scene.true_T_cw[0]), 0.005);
}

// Relative-pose factors (odometry increments) between consecutive cameras
// fix the metric scale that one fixed camera leaves free: measured at the
// truth, they bring every camera back within 1 cm / 0.1°.
TEST(BundleAdjustTest, RelativePosesFixTheScale) {
  testing::CorridorSceneOptions o;
  o.fixed_poses = {0};
  CorridorScene scene = MakeCorridorScene(o);
  for (int i = 0; i + 1 < static_cast<int>(scene.true_T_cw.size()); ++i) {
    BaRelativePose rp;
    rp.pose_a = i;
    rp.pose_b = i + 1;
    rp.T_ab = scene.true_T_cw[i] * scene.true_T_cw[i + 1].inverse();
    rp.information.diagonal() << 1e4, 1e4, 1e4, 1e4, 1e4, 1e4;  // 10 mrad, 1 cm
    scene.problem.relative_poses.push_back(rp);
  }
  auto summary = BundleAdjust(scene.problem);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_LT(Errors(scene).rms_centre_m, 0.01);
  EXPECT_LT(Errors(scene).max_rot_rad, 0.1 * kDeg);
  EXPECT_LT(CentreErrorM(scene.problem.poses[9].T_cw, scene.true_T_cw[9]), 0.01);
}

// A wrong odometry increment pulls the free camera: with a 0.3 m error on the
// last increment and a strong weight, camera 9 ends up clearly off the truth
// (the factor is really in the problem and really weighted).
TEST(BundleAdjustTest, RelativePoseWeightMatters) {
  CorridorScene scene = MakeCorridorScene();  // cameras 0 and 9 fixed
  scene.problem.poses[9].fixed = false;
  scene.problem.poses[8].fixed = true;
  scene.problem.poses[8].T_cw = scene.true_T_cw[8];
  BaRelativePose rp;
  rp.pose_a = 8;
  rp.pose_b = 9;
  Eigen::Isometry3d wrong = scene.true_T_cw[8] * scene.true_T_cw[9].inverse();
  wrong.translation().x() += 0.3;
  rp.T_ab = wrong;
  rp.information.diagonal() << 1e8, 1e8, 1e8, 1e8, 1e8, 1e8;
  scene.problem.relative_poses.push_back(rp);
  auto summary = BundleAdjust(scene.problem);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_GT(CentreErrorM(scene.problem.poses[9].T_cw, scene.true_T_cw[9]), 0.2);
}

TEST(BundleAdjustTest, RejectsBadInputNamingTheField) {
  const CorridorScene good = MakeCorridorScene();
  {
    BaProblem p = good.problem;
    p.observations[12].point = 57 + static_cast<int>(p.points.size());
    auto s = BundleAdjust(p);
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(s.status().message(),
                HasSubstr("observations[12].point: " + std::to_string(57 + p.points.size()) +
                          " out of range [0, " + std::to_string(p.points.size()) + ")"));
  }
  {
    BaProblem p = good.problem;
    p.observations[3].pose = -1;
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("observations[3].pose: -1 out of range"));
  }
  {
    BaProblem p = good.problem;
    p.observations[5].sigma_px = 0.0;
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("observations[5].sigma_px"));
  }
  {
    BaProblem p = good.problem;
    p.points[7].p_w.y() = std::nan("");
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("points[7].p_w: not finite"));
  }
  {
    BaProblem p = good.problem;
    p.poses[4].T_cw.translation().x() = INFINITY;
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("poses[4].T_cw: not finite"));
  }
  {
    BaProblem p = good.problem;
    p.observations[9].uv.x() = std::nan("");
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("observations[9].uv: not finite"));
  }
  {
    BaProblem p = good.problem;
    p.camera.fx = 0.0;
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("camera: focal lengths"));
  }
  {
    BaProblem p = good.problem;
    for (auto& pose : p.poses) pose.fixed = false;
    auto s = BundleAdjust(p);
    EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(s.status().message(), HasSubstr("gauge freedom"));
  }
  {
    BaProblem p = good.problem;
    p.pose_priors.push_back({0, Eigen::Isometry3d::Identity(), Eigen::Matrix<double, 6, 6>::Zero()});
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("pose_priors[0].information: not positive definite"));
  }
  {
    BaProblem p = good.problem;
    p.relative_poses.push_back({0, 99, Eigen::Isometry3d::Identity(), Eigen::Matrix<double, 6, 6>::Identity()});
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("relative_poses[0].pose_b: 99 out of range"));
  }
  {
    BaProblem p = good.problem;
    p.relative_poses.push_back({1, 2, Eigen::Isometry3d::Identity(), Eigen::Matrix<double, 6, 6>::Zero()});
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("relative_poses[0].information: not positive definite"));
  }
  {
    BaProblem p = good.problem;
    p.relative_poses.push_back({3, 3, Eigen::Isometry3d::Identity(), Eigen::Matrix<double, 6, 6>::Identity()});
    EXPECT_THAT(BundleAdjust(p).status().message(), HasSubstr("relative_poses[0].pose_b: same as pose_a"));
  }
  {
    BaProblem p = good.problem;
    BaOptions o;
    o.num_threads = 0;
    EXPECT_THAT(BundleAdjust(p, o).status().message(), HasSubstr("options.num_threads"));
  }
}

TEST(BundleAdjustTest, EmptyProblemIsANoOp) {
  BaProblem p;
  p.camera = {500, 500, 320, 240};
  auto s = BundleAdjust(p);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->num_inliers, 0);
}

// Motion-only BA: one camera of the scene against the true points.
TEST(OptimizePoseTest, RecoversTheTruePoseAndFlagsOutliers) {
  const CorridorScene scene = MakeCorridorScene();
  const int cam = 6;
  std::vector<PoseObservation> corr;
  std::vector<bool> outlier;
  for (size_t i = 0; i < scene.problem.observations.size(); ++i) {
    const BaObservation& o = scene.problem.observations[i];
    if (o.pose != cam) continue;
    corr.push_back({scene.true_p_w[o.point], o.uv, o.sigma_px});
    outlier.push_back(scene.is_outlier[i]);
  }
  ASSERT_GT(corr.size(), 200u);
  Eigen::Isometry3d initial = scene.true_T_cw[cam];
  initial.linear() = Eigen::AngleAxisd(2.0 * kDeg, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix() *
                     initial.linear();
  initial.translation() += Eigen::Vector3d(0.03, -0.03, 0.02);  // 4.7 cm

  auto r = OptimizePose(scene.problem.camera, initial, corr);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LT(CentreErrorM(r->T_cw, scene.true_T_cw[cam]), 0.01);
  EXPECT_LT(RotationErrorRad(r->T_cw, scene.true_T_cw[cam]), 0.1 * kDeg);
  EXPECT_LT(r->final_rmse_px, 1.45);
  EXPECT_GT(r->initial_rmse_px, 5.0);
  for (size_t i = 0; i < corr.size(); ++i) {
    if (outlier[i]) {
      EXPECT_FALSE(r->inlier[i]) << i;
    }
  }
  EXPECT_GT(r->num_inliers, 0.85 * corr.size());
}

TEST(OptimizePoseTest, RejectsBadInput) {
  const BaCamera camera{500, 500, 320, 240};
  std::vector<PoseObservation> two = {{{0, 0, 5}, {320, 240}}, {{1, 0, 5}, {420, 240}}};
  auto r = OptimizePose(camera, Eigen::Isometry3d::Identity(), two);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("observations: 2 given, at least 3 needed"));
  two.push_back({{0, 1, 5}, {320, 340}, -1.0});
  EXPECT_THAT(OptimizePose(camera, Eigen::Isometry3d::Identity(), two).status().message(),
              HasSubstr("observations[2].sigma_px"));
  two[2].sigma_px = 1.0;
  two[1].p_w.z() = INFINITY;
  EXPECT_THAT(OptimizePose(camera, Eigen::Isometry3d::Identity(), two).status().message(),
              HasSubstr("observations[1].p_w: not finite"));
}

}  // namespace
}  // namespace signmap::optim
