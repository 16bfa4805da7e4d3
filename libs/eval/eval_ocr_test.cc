// libs/eval: door-area frame generator (determinism, ground truth), metric
// plumbing on hand-made cases, the tesseract CLI wrapper, and a small
// end-to-end `signmap eval ocr` run (needs the PP-OCR models like
// ocr_dnn_test; fails with the set-up hint when they are missing).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "libs/eval/door_frames.h"
#include "libs/eval/eval_metrics.h"
#include "libs/eval/ocr_eval.h"
#include "libs/eval/tesseract_cli.h"
#include "libs/ocr/model_paths.h"
#include "libs/text/metrics.h"

namespace signmap::eval {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("signmap_eval_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

EvalQuad Box(float x0, float y0, float x1, float y1) {
  return {cv::Point2f(x0, y0), cv::Point2f(x1, y0), cv::Point2f(x1, y1), cv::Point2f(x0, y1)};
}

bool Inside(const Quad& q, cv::Point2f p, double tol) {
  std::vector<cv::Point2f> poly(q.begin(), q.end());
  return cv::pointPolygonTest(poly, p, true) >= -tol;
}

// One generator shared by the frame tests (Create renders every viewpoint).
class DoorFramesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    DoorFrameOptions o;
    o.views_per_door = 1;  // 58 frames: Create renders each once
    o.seed = 7;
    auto g = DoorFrameGenerator::Create(o);
    ASSERT_TRUE(g.ok()) << g.status();
    gen_ = g->release();
  }
  static void TearDownTestSuite() {
    delete gen_;
    gen_ = nullptr;
  }
  static DoorFrameGenerator* gen_;
};
DoorFrameGenerator* DoorFramesTest::gen_ = nullptr;

TEST_F(DoorFramesTest, CoversEveryPlatedDoorOfBothWorldsAtEveryLevel) {
  // hotel5: 30 plated doors, office: 28; one round.
  EXPECT_EQ(gen_->size(), 30 + 28);
  std::map<std::string, std::set<std::string>> doors;
  std::map<std::string, int> levels;
  for (const DoorFrameSpec& s : gen_->specs()) {
    doors[s.world].insert(s.door_id);
    ++levels[DifficultyName(s.difficulty)];
  }
  EXPECT_EQ(doors["hotel5"].size(), 30u);
  EXPECT_EQ(doors["office"].size(), 28u);
  EXPECT_GT(levels["easy"], 15);
  EXPECT_GT(levels["medium"], 15);
  EXPECT_GT(levels["hard"], 15);
  // Interleaved: the first frames alternate between the worlds.
  EXPECT_EQ(gen_->spec(0).world, "hotel5");
  EXPECT_EQ(gen_->spec(1).world, "office");
}

TEST_F(DoorFramesTest, ViewpointsStayInTheConfiguredRanges) {
  for (const DoorFrameSpec& s : gen_->specs()) {
    EXPECT_GE(s.standoff_m, 0.8 - 1e-9);
    EXPECT_LE(s.standoff_m, 1.6 + 1e-9);
    EXPECT_LE(std::fabs(s.view_angle_deg), 35.0 + 1e-9);
  }
}

TEST_F(DoorFramesTest, GroundTruthIsConsistent) {
  for (int i = 0; i < gen_->size(); i += 3) {
    auto f = gen_->Render(i);
    ASSERT_TRUE(f.ok()) << f.status();
    ASSERT_GE(f->target, 0);
    const TextTruth& t = f->Target();
    EXPECT_EQ(t.id, f->spec.door_id);
    EXPECT_GT(t.visible_fraction, 0.9) << "frame " << i;
    EXPECT_TRUE(t.care);
    for (const cv::Point2f& p : t.plate_quad) {
      EXPECT_GE(p.x, 0);
      EXPECT_GE(p.y, 0);
      EXPECT_LE(p.x, f->bgr.cols);
      EXPECT_LE(p.y, f->bgr.rows);
    }
    // The plate's lines are the world's.
    const sim::Door& door = gen_->world(f->spec.world_index).doors[f->spec.door_index];
    EXPECT_EQ(t.lines, door.plate->lines);
    ASSERT_EQ(t.line_quads.size(), t.lines.size()) << "frame " << i;
    double prev_y = -1;
    for (const Quad& q : t.line_quads) {
      const cv::Point2f c = 0.25f * (q[0] + q[1] + q[2] + q[3]);
      EXPECT_TRUE(Inside(t.plate_quad, c, 0.5));
      for (const cv::Point2f& p : q) EXPECT_TRUE(Inside(t.plate_quad, p, 1.0));
      EXPECT_GT(c.y, prev_y);  // top to bottom
      prev_y = c.y;
    }
    if (f->spec.world == "hotel5") {
      EXPECT_EQ(t.lines.size(), 1u);
    } else {
      EXPECT_EQ(t.lines.size(), 2u);
    }
  }
}

TEST_F(DoorFramesTest, DeterministicBySeed) {
  DoorFrameOptions o;
  o.worlds = {"hotel5"};  // one renderer each: fast
  o.difficulties = {sim::Difficulty::kMedium};
  o.views_per_door = 1;
  o.max_frames = 4;
  o.seed = 7;
  auto a = DoorFrameGenerator::Create(o);
  auto b = DoorFrameGenerator::Create(o);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ((*a)->size(), 4);
  for (int i = 0; i < 4; ++i) {
    const DoorFrameSpec& sa = (*a)->spec(i);
    const DoorFrameSpec& sb = (*b)->spec(i);
    EXPECT_EQ(sa.door_id, sb.door_id);
    EXPECT_DOUBLE_EQ(sa.T_map_base.x_m, sb.T_map_base.x_m);
    EXPECT_DOUBLE_EQ(sa.mount.pan_rad, sb.mount.pan_rad);
    // The viewpoint depends on (seed, world, round, door), not on the other
    // worlds or levels: the shared generator drew the same one.
    EXPECT_DOUBLE_EQ(sa.T_map_base.y_m, gen_->spec(2 * i).T_map_base.y_m);
    auto fa = (*a)->Render(i);
    auto fb = (*b)->Render(i);
    ASSERT_TRUE(fa.ok() && fb.ok());
    EXPECT_EQ(cv::norm(fa->bgr, fb->bgr, cv::NORM_INF), 0.0);
  }
  o.seed = 8;
  auto c = DoorFrameGenerator::Create(o);
  ASSERT_TRUE(c.ok());
  int differ = 0;
  for (int i = 0; i < 4; ++i) differ += (*c)->spec(i).T_map_base.x_m != (*a)->spec(i).T_map_base.x_m;
  EXPECT_GT(differ, 0);
}

TEST(PlateLineLayoutTest, TwoLinePlateGivesTwoBandsTopToBottom) {
  sim::TextStyle style;
  auto l = PlateLineLayout({"512", "Dr. Anna Weber"}, style, 0.24, 0.14);
  ASSERT_TRUE(l.ok()) << l.status();
  ASSERT_EQ(l->size(), 2u);
  EXPECT_LT((*l)[0].v1, (*l)[1].v0);
  // The number is drawn larger than the name.
  EXPECT_GT((*l)[0].v1 - (*l)[0].v0, (*l)[1].v1 - (*l)[1].v0);
  for (const LineBox& b : *l) {
    EXPECT_GT(b.u0, 0.0);
    EXPECT_LT(b.u1, 1.0);
  }
  // Mapping to the image with the identity plate keeps the box.
  const Quad q = LineQuadInImage({{0, 0}, {100, 0}, {100, 100}, {0, 100}}, (*l)[0], 0.0);
  EXPECT_NEAR(q[0].x, 100 * (*l)[0].u0, 1e-3);
  EXPECT_NEAR(q[2].y, 100 * (*l)[0].v1, 1e-3);
}

TEST(EvalMetricsTest, QuadIoU) {
  EXPECT_DOUBLE_EQ(QuadIoU(Box(0, 0, 10, 10), Box(0, 0, 10, 10)), 1.0);
  EXPECT_NEAR(QuadIoU(Box(0, 0, 10, 10), Box(5, 0, 15, 10)), 50.0 / 150.0, 1e-6);
  EXPECT_DOUBLE_EQ(QuadIoU(Box(0, 0, 10, 10), Box(20, 20, 30, 30)), 0.0);
  EXPECT_DOUBLE_EQ(QuadIoU(Box(0, 0, 0, 10), Box(0, 0, 10, 10)), 0.0);  // degenerate
  EXPECT_NEAR(QuadCoverage(Box(0, 0, 10, 10), Box(5, 0, 15, 10)), 0.5, 1e-6);
}

TEST(EvalMetricsTest, MatchingIsOneToOneWithDontCare) {
  const std::vector<EvalQuad> truth = {Box(0, 0, 100, 20), Box(0, 40, 100, 60)};
  const std::vector<EvalQuad> dont_care = {Box(300, 0, 400, 100)};
  const std::vector<EvalQuad> det = {
      Box(2, 1, 98, 21),      // TP for truth 0
      Box(0, 0, 100, 22),     // second box on line 0: FP
      Box(310, 10, 390, 90),  // on the don't-care region: ignored
      Box(500, 0, 600, 20),   // FP
  };
  const MatchResult m = MatchDetections(det, truth, dont_care, 0.5);
  EXPECT_EQ(m.true_positives, 1);
  EXPECT_EQ(m.false_positives, 2);
  EXPECT_EQ(m.ignored, 1);
  EXPECT_EQ(m.false_negatives, 1);
  EXPECT_EQ(m.truth_to_detection[1], -1);
  EXPECT_EQ(m.detection_to_truth[2], MatchResult::kIgnored);
  // The better-overlapping box wins truth 0.
  EXPECT_EQ(m.truth_to_detection[0], 1);
  DetectionTally t;
  t.Add(m, 10.0);
  t.Add(MatchDetections({}, {Box(0, 0, 10, 10)}, {}, 0.5), 30.0);
  EXPECT_EQ(t.frames, 2);
  EXPECT_DOUBLE_EQ(t.BoxesPerFrame(), 2.0);
  EXPECT_DOUBLE_EQ(t.Precision(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(t.Recall(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(t.F1(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(Median(t.ms), 20.0);
}

TEST(EvalMetricsTest, OrderStatisticsAndStrings) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({}), 0.0);
  EXPECT_DOUBLE_EQ(Percentile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 90), 9.0);
  EXPECT_DOUBLE_EQ(Mean({1, 2, 3}), 2.0);
  EXPECT_EQ(DigitsOf("Room 5l2."), "52");
  EXPECT_EQ(CollapseWhitespace("  512\n\fDr.  Anna \n"), "512 Dr. Anna");
}

// Paper 003's worked example (Table 2) as the report computes it.
TEST(EvalMetricsTest, Paper003WorkedExample) {
  const text::TokenCharacterAccuracy a = text::ComputeTokenCharacterAccuracy(
      "P 0.20 Labor Robotik u. Bildverarbeitung Bereich Allgemeine Mikroinformatik Fachbereich "
      "Informatik",
      "Labor Robotik u. Bildverarbeitun Bereich Allgemeine Nlikroinformatik Fachbereich Informatik");
  EXPECT_EQ(a.correct_characters, 59);
  EXPECT_EQ(a.total_characters, 99);
}

TEST(TextdetListTest, WritesFramesAndQuadsInTheTrainerFormat) {
  DoorFrameOptions o;
  o.views_per_door = 1;
  o.max_frames = 3;
  auto g = DoorFrameGenerator::Create(o);
  ASSERT_TRUE(g.ok()) << g.status();
  const std::string dir = TempDir("textdet");
  int n = 0;
  ASSERT_TRUE(WriteTextdetList(**g, dir, &n).ok());
  EXPECT_EQ(n, 3);
  std::ifstream list(dir + "/list.txt");
  std::string line;
  int frames = 0;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f = absl::StrSplit(line, ' ', absl::SkipEmpty());
    ASSERT_FALSE(f.empty());
    EXPECT_TRUE(fs::exists(dir + "/" + f[0])) << f[0];
    EXPECT_EQ((f.size() - 1) % 8, 0u);
    EXPECT_GE(f.size() - 1, 8u);  // at least the target plate's line
    ++frames;
  }
  EXPECT_EQ(frames, 3);
}

TEST(TesseractCliTest, ReadsABatchInOrder) {
  if (!TesseractCliAvailable()) GTEST_SKIP() << "tesseract command not installed";
  std::vector<cv::Mat> images;
  for (const std::string s : {"501", "", "Kitchen"}) {
    cv::Mat img(80, 260, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(img, s, cv::Point(20, 58), cv::FONT_HERSHEY_SIMPLEX, 1.6, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    images.push_back(img);
  }
  TesseractCliOptions o;
  o.psm = 7;
  auto r = RunTesseractCli(images, TempDir("cli"), o);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->texts.size(), 3u);
  EXPECT_EQ(CollapseWhitespace(r->texts[0]), "501");
  EXPECT_EQ(CollapseWhitespace(r->texts[2]), "Kitchen");
  o.psm = 3;
  o.tsv = true;
  r = RunTesseractCli(images, TempDir("cli_tsv"), o);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->lines.size(), 3u);
  EXPECT_TRUE(r->lines[1].empty());
}

TEST(OcrEvaluationTest, SmallRunWritesTheReport) {
  const std::string model_dir = ocr::ResolveModelDir();
  if (!ocr::ValidateModelDir(model_dir, ocr::PpocrModelFiles(ocr::PpocrDefaultRecWidths())).ok()) {
    FAIL() << "PP-OCR models missing in " << model_dir << ": run scripts/setup.sh";
  }
  OcrEvalOptions o;
  o.out_dir = TempDir("e2e");
  o.frames = 6;
  o.limit_iiit5k = 5;
  o.overlays = 4;
  std::ostringstream log;
  o.log = &log;
  auto s = RunOcrEvaluation(o);
  ASSERT_TRUE(s.ok()) << s.status() << "\n" << log.str();
  EXPECT_EQ(s->frames, 6);
  EXPECT_EQ(s->hotel5_frames, 3);
  EXPECT_EQ(s->office_frames, 3);
  std::ifstream f(s->report_path);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string md = ss.str();
  for (const char* heading :
       {"## Paper 000 Table 1", "## Paper 000 Table 2", "## Paper 001 Table II",
        "## Paper 003 Tables 1–2", "## Per-stage latency", "| Morphological | 7.4 |",
        "| paper 000: Tesseract | 150 | 83 | 55.3 % |", "59 / 99", "## Examples"}) {
    EXPECT_NE(md.find(heading), std::string::npos) << heading << "\n" << md;
  }
  for (const std::string name : {"morph", "mser", "mser_nms", "patch_lr", "doorplate", "db"}) {
    EXPECT_TRUE(s->boxes_per_frame.count(name)) << name;
  }
  EXPECT_TRUE(s->room_number_accuracy.count("e2e_ppocr"));
  EXPECT_TRUE(s->room_number_accuracy.count("e2e_tesseract"));
  // The latency pass re-read every frame with the service's read alone, and
  // on the 3 easy-to-hard hotel5 frames read as many numbers as the frame
  // loop's DB + PP-OCR (the same engines; only the JPEG round trip differs).
  EXPECT_GT(s->median_service_read_cpu_ms, 0.0);
  EXPECT_GT(s->median_service_read_ms, 0.0);
  EXPECT_NE(md.find("the service's read alone, hotel5 frames"), std::string::npos) << md;
  const std::string read_count =
      absl::StrCat("read ", static_cast<int>(std::lround(3 * s->room_number_accuracy["e2e_ppocr"])),
                   " of 3 room numbers exactly");
  EXPECT_NE(md.find(read_count), std::string::npos) << read_count << "\n" << md;
  EXPECT_GE(s->overlay_paths.size(), 3u);
  for (const std::string& p : s->overlay_paths) EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / p)) << p;
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "frames.tsv"));
  // With the real data present, its sections appear.
  if (fs::exists(fs::path(ResolveSharedDataDir("")) / "icdar2015_toy_mmocr")) {
    EXPECT_NE(md.find("## ICDAR 2015"), std::string::npos);
    EXPECT_NE(md.find("iiit5k"), std::string::npos);
  }
}

}  // namespace
}  // namespace signmap::eval
