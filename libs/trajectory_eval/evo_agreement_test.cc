// The real check: signmap's APE / RPE against evo's own stored results for
// the trajectories in shared/data/trajectories_evo (evo's test data, commit
// in its SOURCE_COMMIT). Every result file there is reproduced: per-pose
// error arrays, all statistics, and evo's title string.
//
// The result files were made by (deduced from info.json and reproduced
// here exactly; evo's defaults otherwise):
//   evo_ape kitti KITTI_00_gt.txt KITTI_00_ORB.txt   -a --save_results orb_ape.zip
//   evo_ape kitti KITTI_00_gt.txt KITTI_00_SPTAM.txt -a --save_results sptam_ape.zip
//   evo_rpe kitti KITTI_00_gt.txt KITTI_00_ORB.txt   --delta 10 --delta_unit m --save_results
//   orb_rpe.zip evo_rpe kitti KITTI_00_gt.txt KITTI_00_SPTAM.txt --delta 10 --delta_unit m
//   --save_results sptam_rpe.zip
// i.e. translation part, SE(3) Umeyama without scale for APE; consecutive
// pairs every 10 m of path, no alignment for RPE; KITTI paths are paired by
// index (no association).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include "libs/trajectory_eval/evo_result.h"
#include "libs/trajectory_eval/metrics.h"

namespace signmap::trajectory_eval {
namespace {

std::string EvoDataDir() {
  const std::filesystem::path p =
      std::filesystem::path(SIGNMAP_SHARED_DATA_DIR) / "trajectories_evo";
  std::error_code ec;
  return std::filesystem::exists(p / "res_files", ec) ? p.string() : std::string();
}

#define REQUIRE_EVO_DATA(dir)                                              \
  const std::string dir = EvoDataDir();                                    \
  if (dir.empty()) {                                                       \
    GTEST_SKIP() << "no evo reference data at " << SIGNMAP_SHARED_DATA_DIR \
                 << "/trajectories_evo (shared data folder missing)";      \
  }

// Relative agreement required with evo. Everything is double precision on
// both sides; the only differences are summation order (numpy's pairwise
// sums) and the SVD used by Umeyama (LAPACK vs Eigen's Jacobi), which move
// results by ~1e-13 relative, far inside this bound.
constexpr double kRelTol = 1e-9;

void ExpectNear(double ours, double evo, const std::string& what) {
  EXPECT_LE(std::abs(ours - evo), kRelTol * std::max(std::abs(evo), 1e-12))
      << what << ": ours " << ours << " evo " << evo;
}

void ExpectMatchesEvo(const std::vector<double>& errors, const Statistics& stats,
                      const std::string& title, const EvoResult& evo) {
  ASSERT_EQ(errors.size(), evo.error_array.size());
  double worst = 0;
  for (size_t i = 0; i < errors.size(); ++i) {
    worst = std::max(worst, std::abs(errors[i] - evo.error_array[i]) /
                                std::max(std::abs(evo.error_array[i]), 1e-12));
  }
  EXPECT_LE(worst, kRelTol) << "worst per-element relative difference";
  const std::pair<const char*, double> ours[] = {
      {"rmse", stats.rmse}, {"mean", stats.mean}, {"median", stats.median}, {"std", stats.std},
      {"min", stats.min},   {"max", stats.max},   {"sse", stats.sse}};
  for (const auto& [name, value] : ours) {
    ASSERT_TRUE(evo.stats.count(name)) << name;
    ExpectNear(value, evo.stats.at(name), name);
  }
  EXPECT_EQ(title, evo.info.at("title"));
}

Trajectory ReadKitti(const std::string& path) {
  auto t = ReadTrajectory(path, TrajectoryFormat::kKitti);
  EXPECT_TRUE(t.ok()) << t.status();
  return t.ok() ? *t : Trajectory{};
}

struct EvoCase {
  const char* result;    // res_files/<result>.zip
  const char* estimate;  // estimate file
  bool rpe;
};

class EvoAgreementTest : public ::testing::TestWithParam<EvoCase> {};

TEST_P(EvoAgreementTest, ReproducesEvoResult) {
  REQUIRE_EVO_DATA(dir);
  const EvoCase& c = GetParam();
  auto evo = ReadEvoResult(dir + "/res_files/" + c.result + ".zip");
  ASSERT_TRUE(evo.ok()) << evo.status();
  // The result file names the inputs; make sure we compare the right pair.
  EXPECT_EQ(evo->info.at("ref_name"), "../data/KITTI_00_gt.txt");
  EXPECT_EQ(evo->info.at("est_name"), std::string("../data/") + c.estimate);
  const Trajectory ref = ReadKitti(dir + "/KITTI_00_gt.txt");
  const Trajectory est = ReadKitti(dir + "/" + c.estimate);
  if (c.rpe) {
    RpeOptions options;
    options.delta = 10.0;
    options.delta_unit = DeltaUnit::kMeters;
    auto r = ComputeRpe(ref, est, options);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectMatchesEvo(r->errors, r->stats, r->title, *evo);
  } else {
    ApeOptions options;
    options.alignment.mode = AlignmentMode::kSe3;
    auto r = ComputeApe(ref, est, options);
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectMatchesEvo(r->errors, r->stats, r->title, *evo);
  }
}

INSTANTIATE_TEST_SUITE_P(AllResultFiles, EvoAgreementTest,
                         ::testing::Values(EvoCase{"orb_ape", "KITTI_00_ORB.txt", false},
                                           EvoCase{"sptam_ape", "KITTI_00_SPTAM.txt", false},
                                           EvoCase{"orb_rpe", "KITTI_00_ORB.txt", true},
                                           EvoCase{"sptam_rpe", "KITTI_00_SPTAM.txt", true}),
                         [](const ::testing::TestParamInfo<EvoCase>& info) {
                           return std::string(info.param.result);
                         });

// Every result file in res_files/ is covered by the cases above.
TEST(EvoAgreement, EveryResultFileIsChecked) {
  REQUIRE_EVO_DATA(dir);
  std::set<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/res_files")) {
    files.insert(e.path().stem().string());
  }
  EXPECT_EQ(files, (std::set<std::string>{"orb_ape", "orb_rpe", "sptam_ape", "sptam_rpe"}));
}

// The TUM and EuRoC estimates have no evo result file in the shared data.
// They are checked against a numpy transcription of evo's code paths
// (file_interface readers, sync.matching_time_indices, geometry.
// umeyama_alignment, trajectory.align, metrics.APE; numpy 1.24, LAPACK SVD),
// run with evo's default --t_max_diff 0.01 — an independent implementation in
// another language, not evo's own numbers. -a for the RGB-D estimates and
// the stereo/VIO-like V102 estimate, -as for the monocular keyframe files.
struct CrossCheckCase {
  const char* ref;
  TrajectoryFormat ref_format;
  const char* est;  // TUM
  AlignmentMode mode;
  size_t pairs;
  double rmse, mean, median, std, min, max, sse;
};

const CrossCheckCase kCrossChecks[] = {
    {"freiburg1_xyz-groundtruth.txt", TrajectoryFormat::kTum, "freiburg1_xyz-rgbdslam.txt",
     AlignmentMode::kSe3, 785, 0.0134700888497337, 0.0120244987091102, 0.0111831867750611,
     0.0060708092058906, 0.000955046181317786, 0.0347595458950092, 0.14243298549148},
    {"freiburg1_xyz-groundtruth.txt", TrajectoryFormat::kTum, "freiburg1_xyz-rgbdslam_drift.txt",
     AlignmentMode::kSe3, 785, 0.0134701189513683, 0.0120245160622022, 0.0111831379573571,
     0.00607084162483682, 0.000955520301245059, 0.0347598971740925, 0.142433622082749},
    {"freiburg1_xyz-groundtruth.txt", TrajectoryFormat::kTum, "freiburg1_xyz-ORB_kf_mono.txt",
     AlignmentMode::kSim3, 32, 0.0097545818986851, 0.00821869858881662, 0.00790907025995121,
     0.00525403288192402, 0.00187684809702765, 0.027924001734076, 0.00304485977658096},
    {"fr2_desk_groundtruth.txt", TrajectoryFormat::kTum, "fr2_desk_ORB.txt", AlignmentMode::kSe3,
     2174, 0.00811897756204491, 0.00749177687021614, 0.00741462982931691, 0.00312906950703931,
     0.000349636198406765, 0.0242995936943847, 0.143305289923598},
    {"fr2_desk_groundtruth.txt", TrajectoryFormat::kTum, "fr2_desk_ORB_kf_mono.txt",
     AlignmentMode::kSim3, 118, 0.00772926478342409, 0.00710361595162563, 0.00709982221133378,
     0.00304633788409785, 0.00121635969843099, 0.0156885575952426, 0.00704950102288902},
    {"V102_groundtruth.csv", TrajectoryFormat::kEuroc, "V102.txt", AlignmentMode::kSe3, 798,
     0.0917271152068575, 0.0815216219461985, 0.0779119490194951, 0.0420486482473956,
     0.00261998709738303, 0.255816733813972, 6.71426320400935},
    {"V102_groundtruth.csv", TrajectoryFormat::kEuroc, "V102.txt", AlignmentMode::kSim3, 798,
     0.0838413880429529, 0.0748410847826337, 0.0719451786662258, 0.0377914061332419,
     0.00700029057942662, 0.226651792382772, 5.60944392247726},
};

TEST(EvoAgreement, TumAndEurocEstimatesMatchNumpyTranscriptionOfEvo) {
  REQUIRE_EVO_DATA(dir);
  for (const CrossCheckCase& c : kCrossChecks) {
    SCOPED_TRACE(c.est);
    auto ref = ReadTrajectory(dir + "/" + c.ref, c.ref_format);
    auto est = ReadTrajectory(dir + "/" + c.est, TrajectoryFormat::kTum);
    ASSERT_TRUE(ref.ok()) << ref.status();
    ASSERT_TRUE(est.ok()) << est.status();
    ApeOptions options;
    options.association.max_diff_s = 0.01;
    options.alignment.mode = c.mode;
    auto r = ComputeApe(*ref, *est, options);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->stats.count, c.pairs);
    ExpectNear(r->stats.rmse, c.rmse, "rmse");
    ExpectNear(r->stats.mean, c.mean, "mean");
    ExpectNear(r->stats.median, c.median, "median");
    ExpectNear(r->stats.std, c.std, "std");
    ExpectNear(r->stats.min, c.min, "min");
    ExpectNear(r->stats.max, c.max, "max");
    ExpectNear(r->stats.sse, c.sse, "sse");
  }
}

}  // namespace
}  // namespace signmap::trajectory_eval
