// eval_map_test: the placement geometry and the paper-001 scoring on
// synthetic input, and a short hotel5 mapping run (the first 15 m) through
// the real OCR, checked against the simulator's plates.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "absl/strings/match.h"
#include "libs/eval/map_eval.h"
#include "libs/eval/map_eval_geometry.h"
#include "libs/eval/map_eval_metrics.h"
#include "libs/ocr/model_paths.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/recorder.h"

namespace signmap::eval {
namespace {

// A 360° scan from a laser at the origin of a corridor with walls at y = ±1
// (beams along ±x, which would hit nothing, are +inf).
LaserScan CorridorScan(int beams = 400, double half_width = 1.0) {
  LaserScan s;
  s.angle_min_rad = -M_PI;
  s.angle_increment_rad = 2 * M_PI / beams;
  s.range_min_m = 0.15;
  s.range_max_m = 12.0;
  for (int i = 0; i < beams; ++i) {
    const double a = s.BeamAngle(i);
    const double sn = std::abs(std::sin(a));
    const double r = sn > 1e-9 ? half_width / sn : std::numeric_limits<double>::infinity();
    s.ranges_m.push_back(r > s.range_max_m ? std::numeric_limits<float>::infinity()
                                           : static_cast<float>(r));
  }
  return s;
}

TEST(PlaceOnWallTest, FindsThePointAndNormalOnTheLeftWall) {
  CameraIntrinsics k;  // 640x480, f = 525, centre (319.5, 239.5)
  // Camera 1.2 m high at the laser, panned 90° left (toward +y).
  sim::CameraMount mount;
  mount.x_m = 0;
  mount.pan_rad = M_PI / 2;
  const Eigen::Isometry3d T = sim::CameraPoseInMap(Pose2D{0, 0, 0}, mount);
  // A pixel 105 px above the principal point: elevation atan(105/525) = 0.197 rad.
  const cv::Point2f px(k.cx, k.cy - 105);
  absl::StatusOr<WallPlacement> p = PlaceOnWall(px, k, T, CorridorScan(), Pose2D{0, 0, 0});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_NEAR(p->position_m.x(), 0.0, 0.01);
  EXPECT_NEAR(p->position_m.y(), 1.0, 0.005);
  EXPECT_NEAR(p->position_m.z(), 1.2 + 1.0 * 105.0 / 525.0, 0.005);
  EXPECT_NEAR(p->normal.y(), -1.0, 1e-3);  // toward the camera
  EXPECT_NEAR(p->range_m, 1.0, 0.005);
  EXPECT_GE(p->fit_points, 3);
  EXPECT_LT(p->fit_rms_m, 1e-3);
}

TEST(PlaceOnWallTest, OffsetCameraAndObliqueRayInterpolateBetweenBeams) {
  CameraIntrinsics k;
  sim::CameraMount mount;  // 0.10 m ahead of the laser
  mount.pan_rad = 0.7;
  const Pose2D base{2.0, -0.3, 0.1};
  const Eigen::Isometry3d T = sim::CameraPoseInMap(base, mount);
  const cv::Point2f px(200.0f, 240.0f);
  // The scan of walls y = ±1 (map) from a laser at `base`, in its own frame.
  LaserScan scan;
  scan.angle_min_rad = -M_PI;
  scan.angle_increment_rad = 2 * M_PI / 400;
  scan.range_min_m = 0.15;
  scan.range_max_m = 12;
  for (int i = 0; i < 400; ++i) {
    const double a = scan.BeamAngle(i) + base.yaw_rad;  // map direction
    double r = std::numeric_limits<double>::infinity();
    if (std::sin(a) > 1e-9) r = (1.0 - base.y_m) / std::sin(a);
    if (std::sin(a) < -1e-9) r = (-1.0 - base.y_m) / std::sin(a);
    scan.ranges_m.push_back(r > 12 ? std::numeric_limits<float>::infinity() : float(r));
  }
  absl::StatusOr<WallPlacement> p = PlaceOnWall(px, k, T, scan, base);
  ASSERT_TRUE(p.ok()) << p.status();
  const Eigen::Vector3d o = T.translation();
  const Eigen::Vector3d d =
      T.linear() * Eigen::Vector3d((px.x - k.cx) / k.fx, (px.y - k.cy) / k.fy, 1).normalized();
  const double t = (1.0 - o.y()) / d.y();
  const Eigen::Vector3d expected = o + t * d;
  EXPECT_NEAR((p->position_m - expected).norm(), 0.0, 0.01) << p->position_m.transpose();
}

TEST(PlaceOnWallTest, InfiniteBeamsAreSkipped) {
  CameraIntrinsics k;
  sim::CameraMount mount;
  mount.x_m = 0;  // looking along +x, where the scan has only +inf
  const Eigen::Isometry3d T = sim::CameraPoseInMap(Pose2D{0, 0, 0}, mount);
  absl::StatusOr<WallPlacement> p =
      PlaceOnWall(cv::Point2f(k.cx, k.cy), k, T, CorridorScan(400, 1.0), Pose2D{0, 0, 0});
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(absl::IsNotFound(p.status())) << p.status();
  EXPECT_TRUE(absl::StartsWith(p.status().message(), kNoWallHit)) << p.status();
  CameraIntrinsics bad;
  bad.fx = 0;
  EXPECT_TRUE(absl::IsInvalidArgument(PlaceOnWall({0, 0}, bad, T, CorridorScan(), {}).status()));
}

semantic_map::TextLandmark Landmark(const std::string& text, Eigen::Vector3d p) {
  semantic_map::TextLandmark l;
  l.text = text;
  l.kind = semantic_map::ClassifyLandmarkText(text);
  l.position_m = p;
  l.observation_count = 1;
  return l;
}

TEST(ScoreMapTest, CountsStringAndUserLevelAndFalsePositivesPerCategory) {
  const std::vector<TruthString> truth = {
      {"512", TextCategory::kRoomNumber, {0, 1, 1.5}, "d512"},
      {"Anna Weber", TextCategory::kName, {0, 1, 1.5}, "d512"},
      {"514", TextCategory::kRoomNumber, {4, 1, 1.5}, "d514"},
      {"John Smith", TextCategory::kName, {4, 1, 1.5}, "d514"},
  };
  const std::vector<DistractorText> signs = {{"EXIT", {10, 1, 2}}};
  const std::vector<semantic_map::TextLandmark> lms = {
      Landmark("512", {0.1, 1, 1.5}),          // exact: string + user level
      Landmark("Anna Weber", {0.7, 1, 1.5}),   // exact text, 0.7 m off: wrong place
      Landmark("5140", {4.0, 1, 1.5}),         // misread number: FP, user level via search
      Landmark("John Sm", {4.1, 1, 1.5}),      // partial name: FP misread
      Landmark("EXIT", {10, 1, 2}),            // distractor (kind name)
      Landmark("999", {20, 1, 1.5}),           // no text there
  };
  // A stand-in for SearchPlaces: the landmark with the longest common prefix.
  const PlaceSearch search = [&](const std::string& q) {
    std::vector<semantic_map::PlaceResult> out;
    size_t best = 0;
    for (const auto& l : lms) {
      size_t n = 0;
      while (n < q.size() && n < l.text.size() &&
             q[n] == l.text[n])
        ++n;
      if (n > best) {
        best = n;
        out = {{l, static_cast<int>(2 * n), 1.0}};
      }
    }
    return absl::StatusOr<std::vector<semantic_map::PlaceResult>>(out);
  };
  absl::StatusOr<MapScore> s = ScoreMap(truth, signs, lms, search, 0.5);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->numbers.truth_total, 2);
  EXPECT_EQ(s->numbers.detections, 3);
  EXPECT_EQ(s->numbers.correct, 1);
  EXPECT_EQ(s->numbers.false_positives, 2);
  EXPECT_EQ(s->numbers.fp_misread, 1);
  EXPECT_EQ(s->numbers.fp_no_text, 1);
  EXPECT_EQ(s->numbers.string_hits, 1);
  EXPECT_EQ(s->numbers.user_hits, 2);  // "514" finds "5140" at the right place
  EXPECT_EQ(s->numbers.false_negatives, 0);
  EXPECT_EQ(s->names.truth_total, 2);
  EXPECT_EQ(s->names.detections, 3);  // Anna Weber, John Sm, EXIT
  EXPECT_EQ(s->names.correct, 0);     // Anna Weber is 0.7 m away
  EXPECT_EQ(s->names.fp_misread, 1);
  EXPECT_EQ(s->names.fp_distractor, 1);
  EXPECT_EQ(s->names.fp_no_text, 1);
  EXPECT_EQ(s->names.string_hits, 0);
  EXPECT_EQ(s->names.user_hits, 1);        // "John Smith" → "John Sm"
  EXPECT_EQ(s->names.false_negatives, 1);  // nothing of kind name within 0.5 m of d512
}

TEST(TruthStringsTest, OfficePlatesGiveANumberAndANamePerPlate) {
  absl::StatusOr<sim::World> office = sim::BuiltinWorld("office");
  ASSERT_TRUE(office.ok());
  const std::vector<TruthString> t = TruthStrings(*office);
  int numbers = 0, names = 0;
  for (const TruthString& s : t) (s.category == TextCategory::kRoomNumber ? numbers : names)++;
  EXPECT_EQ(numbers, 28);
  EXPECT_EQ(names, 28);
  absl::StatusOr<sim::World> hotel = sim::BuiltinWorld("hotel5");
  ASSERT_TRUE(hotel.ok());
  EXPECT_EQ(TruthStrings(*hotel).size(), 30u);
}

TEST(MapEvaluationTest, OptionsAreValidated) {
  MapEvalOptions o;
  EXPECT_TRUE(absl::IsInvalidArgument(RunMapEvaluation(o).status()));  // no out_dir
  o.out_dir = "/tmp/x";
  o.run.rate_hz = 0;
  absl::Status s = RunMapEvaluation(o).status();
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_TRUE(absl::StrContains(s.message(), "rate_hz")) << s;
}

// Correct room numbers (exact text within 0.5 m) among the 8 plates passed.
// Measured 8/8 with SLAM and with true poses (seed 1, medium, 3 Hz; 90
// frames, 41 lines read, 12 CPU s); one miss of margin for float
// differences between machines.
constexpr int kMinHits = 7;

// The first 15 m of hotel5 through the real OCR. Bounds measured with seed 1,
// medium difficulty, 3 Hz (see the comments at the assertions).
TEST(MapEvaluationTest, ShortHotel5RunReadsAndPlacesTheRoomNumbers) {
  const std::string model_dir = ocr::ResolveModelDir();
  const absl::Status models = ocr::ValidateModelDir(model_dir, ocr::PpocrModelFiles(ocr::PpocrDefaultRecWidths()));
  ASSERT_TRUE(models.ok()) << models << " (run scripts/setup.sh)";
  MapEvalOptions o;
  o.out_dir = (std::filesystem::path(::testing::TempDir()) / "eval_map_test").string();
  o.worlds = {"hotel5"};
  o.run.max_distance_m = 15.0;
  o.command_line = "eval_map_test";
  absl::StatusOr<MapEvalSummary> s = RunMapEvaluation(o);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_TRUE(std::filesystem::exists(s->report_path));
  EXPECT_GT(std::filesystem::file_size(s->report_path), 2000u);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/hotel5_slam_free.png"));
  ASSERT_EQ(s->runs.size(), 1u);
  EXPECT_GT(s->runs[0].lines_read, 10);
  for (PoseSource p : {PoseSource::kSlam, PoseSource::kTruth}) {
    const MapVariant* v = s->Find("hotel5", p, EndGapReading::kFree);
    ASSERT_NE(v, nullptr);
    // The plates the robot has fully passed (x <= 12 m of the first 15 m).
    int passed = 0, hits = 0;
    for (const StringOutcome& out : v->incremental.outcomes) {
      if (out.truth.position_m.x() > 12.0) continue;
      ++passed;
      if (out.string_hit) {
        ++hits;
        EXPECT_LT(out.exact_error_m, 0.5) << out.truth.text;
      }
    }
    ASSERT_EQ(passed, 8);
    EXPECT_GE(hits, kMinHits) << PoseSourceName(p);
    EXPECT_LT(v->incremental.max_error_m, 0.5);
  }
}

}  // namespace
}  // namespace signmap::eval
