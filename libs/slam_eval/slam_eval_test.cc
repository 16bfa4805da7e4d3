// `signmap eval slam --quick` end to end on reduced sets, against bounds from
// the simulator's truth (and the shared data's references when present).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gtest/gtest.h"
#include "libs/slam_eval/slam_eval.h"

namespace signmap::slam_eval {
namespace {

namespace fs = std::filesystem;

std::string DataDir() {
  const std::string d = SIGNMAP_SHARED_DATA_DIR;
  return fs::is_directory(d) ? d : "";
}

TEST(SlamEvalTest, QuickReportHasTheTablesWithinBoundsOfTruth) {
  SlamEvalOptions o;
  o.data_dir = DataDir();
  if (o.data_dir.empty()) {
    std::printf("shared data %s absent: the TUM and CARMEN parts are skipped\n",
                SIGNMAP_SHARED_DATA_DIR);
  }
  o.out_dir = (fs::path(SIGNMAP_BINARY_DIR) / "eval_slam_test_out").string();
  o.quick = true;
  o.parts = {"matching", "laser", "place"};  // part vo: vo_report_test
  o.command_line = "eval_slam_test";
  std::ostringstream log;
  o.log = &log;
  absl::StatusOr<SlamEvalSummary> s = RunSlamEvaluation(o);
  ASSERT_TRUE(s.ok()) << s.status();
  std::printf("%s\n", log.str().c_str());

  std::ifstream in(s->report_path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string md = text.str();
  EXPECT_EQ(md, s->markdown);
  EXPECT_NE(md.find("## Matching: G-ORB vs I-ORB (paper 002 Table 3)"), std::string::npos);
  EXPECT_NE(md.find("56.6 %"), std::string::npos);
  EXPECT_NE(md.find("99.8 %"), std::string::npos);
  EXPECT_NE(md.find("### Corridor place classes"), std::string::npos);
  EXPECT_NE(md.find("## Place recognition"), std::string::npos);

  // Matching: exact poses on the simulator pairs; I-ORB beats G-ORB.
  ASSERT_TRUE(s->matching.has_value());
  bool saw_sim = false, saw_tum = false;
  for (const MatchingTable& t : s->matching->tables) {
    const vision::MatchingStats* g = t.Find("G-ORB");
    const vision::MatchingStats* i = t.Find("I-ORB");
    ASSERT_NE(g, nullptr);
    ASSERT_NE(i, nullptr);
    if (t.source == PairSource::kSimulator) {
      saw_sim = true;
      EXPECT_GT(i->Accuracy(0), g->Accuracy(0)) << t.title;
      EXPECT_GT(i->Accuracy(0), 0.8) << t.title;
      EXPECT_GT(g->evaluated, 100) << t.title;
    } else {
      saw_tum = true;
      EXPECT_GT(i->evaluated, 50) << t.title;
      EXPECT_GT(i->Accuracy(2), 0.5) << t.title;  // 10 px: mocap poses are ~0.5° off
    }
  }
  EXPECT_TRUE(saw_sim);
  EXPECT_EQ(saw_tum, !o.data_dir.empty() && fs::is_directory(o.data_dir + "/tum_fr1_rpy"));

  // Place classes against the world geometry's truth.
  ASSERT_EQ(s->place_class.size(), 2u);
  for (const PlaceClassResult& r : s->place_class) {
    EXPECT_GT(r.scans, 500) << r.world;
    EXPECT_GT(r.Accuracy(), r.world == "hotel5" ? 0.95 : 0.90) << r.world;
  }

  // BoW place recognition.
  ASSERT_EQ(s->place_recognition.size(), 2u);
  for (const PlaceRecognitionResult& r : s->place_recognition) {
    EXPECT_GT(r.nearby.queries, 10) << r.world;
    EXPECT_GT(r.nearby.Recall5(), 0.9) << r.world;
    EXPECT_GT(r.kidnapped.Recall5(), 0.9) << r.world;
    EXPECT_GE(r.nearby.Recall5(), r.nearby.Recall1()) << r.world;
  }

  // CARMEN: grids written, SLAM RMSE against the corrected poses bounded.
  if (!FindCarmenFolder(o.data_dir).empty()) {
    ASSERT_EQ(s->carmen.size(), 1u);
    const CarmenLogResult& aces = s->carmen[0];
    EXPECT_TRUE(fs::exists(aces.png_path));
    EXPECT_GT(aces.grid_w, 100);
    EXPECT_TRUE(std::isfinite(aces.slam_rmse_m));
    EXPECT_LT(aces.slam_rmse_m, 1.0);
    EXPECT_NE(md.find("aces.png"), std::string::npos);
  } else {
    EXPECT_NE(md.find("skipped"), std::string::npos);
  }
}

TEST(SlamEvalTest, RejectsBadOptionsNamingTheField) {
  SlamEvalOptions o;
  absl::StatusOr<SlamEvalSummary> s = RunSlamEvaluation(o);
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("out"), std::string::npos);
  o.out_dir = (fs::path(SIGNMAP_BINARY_DIR) / "eval_slam_test_bad").string();
  o.parts = {"matching", "vo2"};
  s = RunSlamEvaluation(o);
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("parts"), std::string::npos);
}

// The TUM-only parts are known part names; without the data they are
// skipped with a message naming the folder (and run no simulator work).
TEST(SlamEvalTest, TumOnlyPartsAreSkippedWithoutData) {
  SlamEvalOptions o;
  o.data_dir = (fs::path(SIGNMAP_BINARY_DIR) / "no_such_data").string();
  o.out_dir = (fs::path(SIGNMAP_BINARY_DIR) / "eval_slam_test_tum_skip").string();
  o.parts = {"matching-tum", "vo-tum"};
  absl::StatusOr<SlamEvalSummary> s = RunSlamEvaluation(o);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_FALSE(s->matching.has_value());
  ASSERT_TRUE(s->vo.has_value());
  EXPECT_TRUE(s->vo->sim.empty());
  EXPECT_TRUE(s->vo->tum.empty());
  ASSERT_EQ(s->skipped.size(), 2u);
  EXPECT_NE(s->skipped[0].find("matching-tum on TUM"), std::string::npos) << s->skipped[0];
  EXPECT_NE(s->skipped[1].find("TUM fr1_rpy"), std::string::npos) << s->skipped[1];
  EXPECT_EQ(s->markdown.find("### Simulator drives"), std::string::npos);
  // Bad TUM run options name the field.
  o.parts = {"vo-tum"};
  o.tum_extractors = {"X-ORB"};
  s = RunSlamEvaluation(o);
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("tum_extractors"), std::string::npos);
}

// Part ate: libs/trajectory_eval reproduces evo's stored results (rows of
// the report), skipped without the shared data.
TEST(SlamEvalTest, AtePartReproducesEvoResults) {
  const std::string data = DataDir();
  if (data.empty() || !fs::is_directory(fs::path(data) / "trajectories_evo" / "res_files")) {
    GTEST_SKIP() << "no " << SIGNMAP_SHARED_DATA_DIR << "/trajectories_evo/res_files";
  }
  SlamEvalOptions o;
  o.data_dir = data;
  o.out_dir = (fs::path(SIGNMAP_BINARY_DIR) / "eval_slam_test_ate").string();
  o.parts = {"ate"};
  absl::StatusOr<SlamEvalSummary> s = RunSlamEvaluation(o);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(s->evo.has_value());
  ASSERT_EQ(s->evo->rows.size(), 4u);
  for (const EvoCheckRow& r : s->evo->rows) {
    SCOPED_TRACE(r.result);
    EXPECT_GT(r.ours_count, 100u);
    EXPECT_EQ(r.ours_count, r.evo_count);
    EXPECT_GT(r.evo_rmse_m, 0.0);
    EXPECT_LE(r.max_stat_rel_diff, 1e-9);
    EXPECT_LE(r.max_error_rel_diff, 1e-9);
    EXPECT_TRUE(r.title_matches);
  }
  EXPECT_NE(s->markdown.find("## ATE implementation against evo's own results"),
            std::string::npos);
  EXPECT_NE(s->markdown.find("| orb_ape.zip | KITTI_00_ORB.txt |"), std::string::npos);
}

TEST(SlamEvalTest, AtePartIsSkippedWithoutData) {
  SlamEvalOptions o;
  o.data_dir = (fs::path(SIGNMAP_BINARY_DIR) / "no_such_data").string();
  o.out_dir = (fs::path(SIGNMAP_BINARY_DIR) / "eval_slam_test_ate_skip").string();
  o.parts = {"ate"};
  absl::StatusOr<SlamEvalSummary> s = RunSlamEvaluation(o);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_FALSE(s->evo.has_value());
  ASSERT_EQ(s->skipped.size(), 1u);
  EXPECT_NE(s->skipped[0].find("trajectories_evo"), std::string::npos);
}

}  // namespace
}  // namespace signmap::slam_eval
