// Part vo of `signmap eval slam` in its --quick form, against truth: on the
// simulator (hotel5, 10 m, I-ORB) the visual estimate beats the odometry it
// starts from and tracks nearly every frame; on TUM fr1_rpy (first 150
// frames, G-ORB, no odometry) the figures are consistent with the ground truth when
// tracking starts. The TUM part is skipped with a message without the data.
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <sstream>

#include "gtest/gtest.h"
#include "libs/slam_eval/vo_report.h"

namespace signmap::slam_eval {
namespace {

namespace fs = std::filesystem;

TEST(VoReportTest, QuickReportAgainstTruth) {
  cv::setNumThreads(1);
  VoReportOptions o;
  o.quick = true;
  const fs::path tum = fs::path(SIGNMAP_SHARED_DATA_DIR) / "tum_fr1_rpy";
  if (fs::is_directory(tum)) {
    o.tum_folder = tum.string();
  } else {
    std::printf("%s absent: the TUM part is skipped\n", tum.string().c_str());
  }
  std::ostringstream log;
  o.log = &log;
  absl::StatusOr<VoReport> r = BuildVoReport(o);
  ASSERT_TRUE(r.ok()) << r.status();
  std::printf("%s\n%s\n", log.str().c_str(), r->markdown.c_str());

  EXPECT_NE(r->markdown.find("paper 002 Table 4"), std::string::npos);
  EXPECT_NE(r->markdown.find("0.075 / 0.019"), std::string::npos);  // the paper's fr1_desk
  EXPECT_NE(r->markdown.find("Ours in the form of paper 002 Table 4"), std::string::npos);
  ASSERT_EQ(r->sim.size(), 2u);  // hotel5 I-ORB, rotation-aware off / on
  for (const VoRun& v : r->sim) {
    const vslam::SlamEvalResult& s = v.result;
    SCOPED_TRACE(v.source + " " + v.extractor + (v.rotation_aware ? " rotation" : " standard"));
    ASSERT_GT(s.frames, 150);  // 10 m at 0.5 m/s, 10 Hz
    EXPECT_GT(s.ok_frames, 0.85 * s.frames);
    EXPECT_LT(s.lost_frames, 0.05 * s.frames);
    // Metric, odometry-scaled ATE below the odometry's own on the same frames.
    EXPECT_GT(s.odometry_ate_rmse_m, 0.0);
    EXPECT_LT(s.ate_rmse_m, s.odometry_ate_rmse_m);
    EXPECT_LT(s.ate_rmse_m, 0.15);
    EXPECT_GE(s.keyframes, 5);
    EXPECT_GT(s.map_points, 200);
    EXPECT_GT(s.map_points_on_surface, 0.7);
  }
  if (o.tum_folder.empty()) {
    EXPECT_EQ(r->skipped.size(), 1u);
    return;
  }
  ASSERT_EQ(r->tum.size(), 2u);
  // TUM has no odometry: neither the log nor the TUM table shows an odometry
  // figure (it used to print "odometry only 0.000 m").
  std::istringstream lines(log.str());
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("vo: tum_fr1_rpy", 0) != 0) continue;
    EXPECT_EQ(line.find("odometry"), std::string::npos) << line;
    EXPECT_EQ(line.find("surface"), std::string::npos) << line;
  }
  const std::string tum_md = r->markdown.substr(r->markdown.find("### TUM fr1_rpy"));
  EXPECT_EQ(tum_md.find("odometry ATE"), std::string::npos);
  // The loss summary pairs the two keyframe rules of each start / extractor.
  EXPECT_NE(tum_md.find("Tracking losses, standard → rotation-aware"), std::string::npos);
  EXPECT_NE(tum_md.find("| 0 | G-ORB | 150 | "), std::string::npos) << tum_md;
  for (const VoRun& v : r->tum) {
    const vslam::SlamEvalResult& s = v.result;
    SCOPED_TRACE(std::string("tum ") + (v.rotation_aware ? "rotation" : "standard"));
    EXPECT_EQ(s.frames, 150);
    EXPECT_EQ(s.ok_frames + s.lost_frames + s.not_initialized_frames, s.frames);
    if (s.ok_frames == 0) continue;  // no initialization in 5 s: honest zero
    EXPECT_GT(s.sim3_ate_frames, 0);
    // fr1_rpy's camera centre stays within ~0.07 m (RMS) of its mean: the
    // Sim(3)-aligned estimate must beat a motionless one on the same frames.
    EXPECT_GT(s.sim3_static_rmse_m, 0.0);
    EXPECT_LT(s.sim3_ate_rmse_m, s.sim3_static_rmse_m);
  }
}

// A TUM run that never initialized: no Sim(3) ATE is shown as "–", not 0.000.
TEST(VoReportTest, TumLineHasNoFakeZeros) {
  vslam::SlamEvalResult never;
  never.frames = 150;
  never.not_initialized_frames = 150;
  const std::string line = FormatTumRun("vo: tum_fr1_rpy from 0 G-ORB standard", never);
  EXPECT_NE(line.find("first OK frame never"), std::string::npos) << line;
  EXPECT_NE(line.find("Sim(3) ATE RMSE – m over 0 frames"), std::string::npos) << line;
  EXPECT_EQ(line.find("0.000"), std::string::npos) << line;
  EXPECT_EQ(line.find("odometry"), std::string::npos) << line;
}

}  // namespace
}  // namespace signmap::slam_eval
