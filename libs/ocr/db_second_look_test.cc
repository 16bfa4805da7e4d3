// The DB detector's second look on simulator door-area frames with ground
// truth (libs/eval/door_frames.h), at the service's 480x352 input: far,
// blurred hotel5 plates the first pass misses or cuts short are read (also
// those whose side borders motion blur erased and those DB sees no text on:
// light-plate cues and the ink fallback), and frames without their plate
// gain no box. Needs the converted models
// (scripts/setup.sh), like ocr_dnn_test.
#include <algorithm>
#include <map>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "libs/eval/door_frames.h"
#include "libs/ocr/db_detector.h"
#include "libs/ocr/door_frame_test_util.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/rectify.h"

namespace signmap::ocr {
namespace {

using testing::BestOnTargetLine;
using testing::EvalDoorFrame;
using testing::ExpectNoBoxOn;
using testing::PaintOverPlate;
using testing::ReadDigitsAsPipeline;

class DbSecondLookFramesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { cv::setNumThreads(1); }

  // The detector of the service (480x352, second look on), or with the cues
  // of before this change: one doorplate adaptive constant (2), plates with
  // any first-pass text in them counted as read.
  // Created once per test binary (loading a network costs ~0.5 s).
  static const DbDetector* Detector(bool former_cues) {
    static const DbDetector* former = MakeDetector(true).release();
    static const DbDetector* now = MakeDetector(false).release();
    return former_cues ? former : now;
  }
  // The service's detector without the blur-tolerant plate cues: no light
  // plates, no ink fallback (the detector before that change).
  static const DbDetector* WithoutBlurCues() {
    static const DbDetector* d = MakeDetector(false, /*blur_cues=*/false).release();
    return d;
  }

  // The service's detector as it was before the ink fallback ran beside
  // other boxes and before the light-plate spur opening and the
  // rectangularity and chroma checks of fallback plates.
  static const DbDetector* BeforeFallbackBesideBoxes() {
    static const DbDetector* d = [] {
      DbDetectorOptions o;
      o.input_width_px = 480;
      o.input_height_px = 352;
      o.second_look.ink_fallback_beside_boxes = false;
      o.second_look.ink_fallback_min_rectangularity = 0.0f;
      o.second_look.ink_fallback_max_chroma = 255.0;
      o.second_look.light_plate.spur_px = 1;
      o.second_look.light_plate.trim_fraction = 0.0f;  // the later protrusion trim
      o.second_look.light_plate.max_chroma = 255.0;
      absl::StatusOr<std::unique_ptr<DbDetector>> made = DbDetector::Create(
          JoinModelPath(ResolveModelDir(), kPpocrDetModelFile), o);
      EXPECT_TRUE(made.ok()) << made.status() << " (run scripts/setup.sh)";
      return made.ok() ? made->release() : nullptr;
    }();
    return d;
  }

  // An older and a newer detector on frame `f`: both sets of boxes, and the
  // newer one's box on the target's number line (BestOnTargetLine).
  struct OldNew {
    std::vector<TextRegion> before, after;
    bool found_before = false;  // the older detector had a box on the line
    int k = -1;                 // index in `after` of the box on the line; -1: none
    double iou = 0.0;           // its overlap with the line
  };
  static OldNew DetectOldNew(const DbDetector& older, const DbDetector& newer,
                             const eval::DoorFrame& f) {
    OldNew r;
    absl::StatusOr<std::vector<TextRegion>> before = older.Detect(f.bgr);
    absl::StatusOr<std::vector<TextRegion>> after = newer.Detect(f.bgr);
    EXPECT_TRUE(before.ok()) << before.status();
    EXPECT_TRUE(after.ok()) << after.status();
    if (!before.ok() || !after.ok()) return r;
    r.before = std::move(*before);
    r.after = std::move(*after);
    double before_iou = 0;
    r.found_before = BestOnTargetLine(r.before, f, &before_iou) >= 0;
    r.k = BestOnTargetLine(r.after, f, &r.iou);
    return r;
  }

  // The check of a frame the change repaired: the older detector had no box
  // on the number line (else `stale` explains the failure), the newer one has
  // one overlapping it by at least 0.3 that reads `number`, and it added at
  // most one box.
  static void ExpectRepaired(const OldNew& r, const eval::DoorFrame& f, const std::string& number,
                             const std::string& stale) {
    EXPECT_FALSE(r.found_before) << stale;
    ASSERT_GE(r.k, 0) << "no box on the plate's number";
    EXPECT_GE(r.iou, 0.3);
    EXPECT_EQ(ReadDigitsAsPipeline(f, r.after[r.k]), number);
    EXPECT_LE(r.after.size(), r.before.size() + 1);
  }

  static std::unique_ptr<DbDetector> MakeDetector(bool former_cues, bool blur_cues = true) {
    DbDetectorOptions o;
    o.input_width_px = 480;
    o.input_height_px = 352;
    if (former_cues) {
      o.second_look.plate_adaptive_c = {2.0};
      o.second_look.plate_min_text_width_fraction = 0.0f;
    }
    if (former_cues || !blur_cues) {
      o.second_look.light_plate_cues = false;
      o.second_look.ink_fallback_max_plate_height_px = 0.0f;
    }
    absl::StatusOr<std::unique_ptr<DbDetector>> d = DbDetector::Create(
        JoinModelPath(ResolveModelDir(), kPpocrDetModelFile), o);
    EXPECT_TRUE(d.ok()) << d.status() << " (run scripts/setup.sh)";
    return d.ok() ? std::move(*d) : nullptr;
  }
};

// Seed 2, frame 34: hotel5 plate 518, hard, 1.55 m away, text ~40x22 px.
// The first pass sees nothing there and the weak adaptive constant (2)
// merges the blurred border with the text; the stronger one (5) finds the
// plate, and the second look reads it.
TEST_F(DbSecondLookFramesTest, ReadsAFarBlurredPlateTheFormerCuesMissed) {
  const eval::DoorFrame f = EvalDoorFrame(2, 34);
  ASSERT_EQ(f.Target().lines.at(0), "518");
  const DbDetector* former = Detector(/*former_cues=*/true);
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(former && now);
  ExpectRepaired(DetectOldNew(*former, *now, f), f, "518",
                 "the former cues found it: the test is stale");
}

// Seed 1, frame 202: hotel5 plate 515, hard. The first pass cuts the
// blurred number short ("51", 37 of the 70 px plate width); the plate cue
// now looks again and the longer second-look line replaces the short box.
TEST_F(DbSecondLookFramesTest, RereadsANumberCutShortInsideItsPlate) {
  const eval::DoorFrame f = EvalDoorFrame(1, 202);
  ASSERT_EQ(f.Target().lines.at(0), "515");
  const DbDetector* former = Detector(/*former_cues=*/true);
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(former && now);
  absl::StatusOr<std::vector<TextRegion>> before = former->Detect(f.bgr);
  absl::StatusOr<std::vector<TextRegion>> after = now->Detect(f.bgr);
  ASSERT_TRUE(before.ok() && after.ok());
  double iou_before = 0, iou_after = 0;
  const int kb = BestOnTargetLine(*before, f, &iou_before);
  const int ka = BestOnTargetLine(*after, f, &iou_after);
  ASSERT_GE(kb, 0);
  ASSERT_GE(ka, 0);
  EXPECT_NE(ReadDigitsAsPipeline(f, (*before)[kb]), "515") << "the first pass reads it: the test is stale";
  EXPECT_GT(iou_after, iou_before);
  EXPECT_EQ(ReadDigitsAsPipeline(f, (*after)[ka]), "515");
  // The short box is replaced, not kept beside the long one.
  EXPECT_EQ(after->size(), before->size());
}

// Frames with their plate painted over in the wall's colour: no cue fires
// on the wall, and no box appears where the plate was. Seed 2 frame 34 (a
// plate the doorplate filter finds), seed 1 frames 326 (a light-plate cue)
// and 96 (the ink fallback), seed 3 frames 28 and 52 (the ink fallback
// beside other boxes) and 302 (a light plate with wall specks above it).
TEST_F(DbSecondLookFramesTest, AFrameWithoutItsPlateGainsNoBox) {
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(now);
  for (const auto& [seed, index] : {std::pair(2, 34), std::pair(1, 326), std::pair(1, 96),
                                    std::pair(3, 28), std::pair(3, 52), std::pair(3, 302)}) {
    eval::DoorFrame f = EvalDoorFrame(seed, index);
    const cv::Rect painted = PaintOverPlate(&f);
    absl::StatusOr<std::vector<TextRegion>> after = now->Detect(f.bgr);
    ASSERT_TRUE(after.ok());
    ExpectNoBoxOn(*after, painted,
                  "seed " + std::to_string(seed) + " frame " + std::to_string(index));
  }
}

// Seed 1, frame 326: hotel5 plate 519, hard, 1.53 m away, under horizontal
// motion blur that erases the plate's side borders. The doorplate filter
// finds no quadrilateral and DB sees no text, even in an upscaled window on
// the plate; the plate is still a light rectangle on the wall holding one
// ink line (FindLightPlates), and the ink fallback's box reads "519".
TEST_F(DbSecondLookFramesTest, ReadsAPlateWhoseSideBordersBlurErased) {
  const eval::DoorFrame f = EvalDoorFrame(1, 326);
  ASSERT_EQ(f.Target().lines.at(0), "519");
  const DbDetector* before_d = WithoutBlurCues();
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(before_d && now);
  ExpectRepaired(DetectOldNew(*before_d, *now, f), f, "519",
                 "found without the blur cues: the test is stale");
}

// Seed 1, frames 96 and 128: hotel5 plates 520 and 507, hard, ~1.5 m away,
// blurred. The doorplate filter finds the plate, but DB finds no text on it,
// neither in the first pass nor in the second look; the ink fallback's line
// inside the plate is on the number, and reads "520" on frame 96 (on frame
// 128 PP-OCR reads "567" even from the true line crop: a recognition case).
TEST_F(DbSecondLookFramesTest, InkFallbackReadsFarPlatesDbSeesNoTextOn) {
  const DbDetector* before_d = WithoutBlurCues();
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(before_d && now);
  for (const auto& [index, number] : {std::pair(96, "520"), std::pair(128, "507")}) {
    const eval::DoorFrame f = EvalDoorFrame(1, index);
    ASSERT_EQ(f.Target().lines.at(0), number);
    const OldNew r = DetectOldNew(*before_d, *now, f);
    EXPECT_FALSE(r.found_before)
        << "frame " << index << " found without the fallback: the test is stale";
    ASSERT_GE(r.k, 0) << "frame " << index << ": no box on the plate's number";
    EXPECT_GE(r.iou, 0.3) << "frame " << index;
    if (index == 96) {
      EXPECT_EQ(ReadDigitsAsPipeline(f, r.after[r.k]), number) << "frame " << index;
    }
    EXPECT_LE(r.after.size(), r.before.size() + 1) << "frame " << index;
  }
}

// Seed 3, frames 28 and 52: hotel5 plates 515 and 527, hard, 1.50 and
// 1.58 m away. The doorplate filter finds the plate, DB sees no text on it
// (first pass or second look), and the frame has another box — a notice
// board (28), a door's window (52) — so the fallback for frames without any
// box never ran. It now reads doorplate cues no box overlaps beside them;
// the other box stays, and exactly one box is added.
TEST_F(DbSecondLookFramesTest, InkFallbackReadsAPlateBesideOtherText) {
  const DbDetector* before_d = BeforeFallbackBesideBoxes();
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(before_d && now);
  for (const auto& [index, number] : {std::pair(28, "515"), std::pair(52, "527")}) {
    const eval::DoorFrame f = EvalDoorFrame(3, index);
    ASSERT_EQ(f.Target().lines.at(0), number);
    const OldNew r = DetectOldNew(*before_d, *now, f);
    EXPECT_FALSE(r.found_before)
        << "frame " << index << " found without the change: the test is stale";
    EXPECT_FALSE(r.before.empty()) << "frame " << index << ": no other box, the test is stale";
    ASSERT_GE(r.k, 0) << "frame " << index << ": no box on the plate's number";
    EXPECT_GE(r.iou, 0.5) << "frame " << index;
    EXPECT_EQ(ReadDigitsAsPipeline(f, r.after[r.k]), number) << "frame " << index;
    EXPECT_EQ(r.after.size(), r.before.size() + 1) << "frame " << index;
  }
}

// Seed 3, frame 302: hotel5 plate 507, hard, 1.50 m away, 31 degrees off
// axis. Its right border is faint and the number touches the left one, so
// the doorplate filter sees no quadrilateral and DB no text. The plate is a
// light rectangle, but the vertical bridge grew wall specks above and below
// into spurs (a 38 x 63 px blob of rectangularity 0.56); the horizontal
// opening removes them, and the light plate's ink line reads "507".
TEST_F(DbSecondLookFramesTest, LightPlateWithWallSpecksAroundItIsRead) {
  const eval::DoorFrame f = EvalDoorFrame(3, 302);
  ASSERT_EQ(f.Target().lines.at(0), "507");
  const DbDetector* before_d = BeforeFallbackBesideBoxes();
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(before_d && now);
  absl::StatusOr<std::vector<TextRegion>> before = before_d->Detect(f.bgr);
  absl::StatusOr<std::vector<TextRegion>> after = now->Detect(f.bgr);
  ASSERT_TRUE(before.ok() && after.ok());
  EXPECT_TRUE(before->empty()) << "found without the spur opening: the test is stale";
  double iou = 0;
  const int k = BestOnTargetLine(*after, f, &iou);
  ASSERT_GE(k, 0) << "no box on the plate's number";
  EXPECT_GE(iou, 0.5);
  EXPECT_EQ(ReadDigitsAsPipeline(f, (*after)[k]), "507");
  EXPECT_EQ(after->size(), 1u);
  // The light plate itself is the target plate.
  absl::StatusOr<std::vector<TextRegion>> lights =
      FindLightPlates(f.bgr, DbSecondLookOptions().light_plate);
  ASSERT_TRUE(lights.ok()) << lights.status();
  ASSERT_EQ(lights->size(), 1u);
  EXPECT_GE(testing::BoxIoU((*lights)[0].quad_px, f.Target().plate_quad), 0.5);
}

// DetectWithStats reports the network passes a frame cost (profiling the
// per-frame latency, bench/ocr_latency_profile.cc) and finds the same boxes
// as Detect. Seed 3 frame 0 (hotel5 501, easy): the first pass reads the
// plate, so the plate cue is covered and no second-look window runs. Seed 3
// frame 28 (515, hard; see InkFallbackReadsAPlateBesideOtherText): the
// plate cue gets a window, DB sees no text in it, and the ink fallback adds
// one line.
TEST_F(DbSecondLookFramesTest, StatsCountTheNetworkPassesOfAFrame) {
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(now);
  {
    const eval::DoorFrame f = EvalDoorFrame(3, 0);
    ASSERT_EQ(f.Target().lines.at(0), "501");
    DbDetectStats stats;
    absl::StatusOr<std::vector<TextRegion>> with = now->DetectWithStats(f.bgr, &stats);
    absl::StatusOr<std::vector<TextRegion>> plain = now->Detect(f.bgr);
    ASSERT_TRUE(with.ok() && plain.ok());
    ASSERT_EQ(with->size(), plain->size());
    for (size_t k = 0; k < with->size(); ++k) {
      EXPECT_GT(testing::BoxIoU((*with)[k].quad_px, (*plain)[k].quad_px), 0.99);
    }
    EXPECT_EQ(stats.first_pass_inferences, 1);
    EXPECT_EQ(stats.first_pass_input_px, cv::Size(480, 352));
    EXPECT_GE(stats.plate_cues, 1);
    EXPECT_EQ(stats.second_look_inferences, 0);
    EXPECT_TRUE(stats.window_sizes_px.empty());
    EXPECT_EQ(stats.ink_fallback_lines, 0);
    EXPECT_GT(stats.first_pass_net_ms, 0.0);
    EXPECT_GE(stats.total_ms, stats.first_pass_net_ms + stats.cues_ms);
  }
  {
    const eval::DoorFrame f = EvalDoorFrame(3, 28);
    ASSERT_EQ(f.Target().lines.at(0), "515");
    DbDetectStats stats;
    absl::StatusOr<std::vector<TextRegion>> with = now->DetectWithStats(f.bgr, &stats);
    ASSERT_TRUE(with.ok());
    EXPECT_EQ(stats.first_pass_inferences, 1);
    EXPECT_GE(stats.second_look_inferences, 1);
    EXPECT_EQ(stats.window_sizes_px.size(), static_cast<size_t>(stats.second_look_inferences));
    EXPECT_TRUE(stats.ink_fallback_ran);
    EXPECT_EQ(stats.ink_fallback_lines, 1);
    EXPECT_GT(stats.second_look_ms, 0.0);
  }
}

}  // namespace
}  // namespace signmap::ocr
