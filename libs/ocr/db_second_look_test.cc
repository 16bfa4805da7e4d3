// The DB detector's second look on simulator door-area frames with ground
// truth (libs/eval/door_frames.h), at the service's 480x352 input: far,
// blurred hotel5 plates the first pass misses or cuts short are read, and
// a frame without a plate gains no box. Needs the converted models
// (scripts/setup.sh), like ocr_dnn_test.
#include <algorithm>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "libs/eval/door_frames.h"
#include "libs/ocr/db_detector.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/rectify.h"

namespace signmap::ocr {
namespace {

// Axis-aligned IoU of two quads [px] (boxes of near-frontal plates).
double BoxIoU4(const std::array<cv::Point2f, 4>& a, const std::array<cv::Point2f, 4>& b) {
  const cv::Rect2f ra = cv::boundingRect(std::vector<cv::Point2f>(a.begin(), a.end()));
  const cv::Rect2f rb = cv::boundingRect(std::vector<cv::Point2f>(b.begin(), b.end()));
  const float inter = (ra & rb).area();
  return inter / std::max(1e-6f, ra.area() + rb.area() - inter);
}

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

  static std::unique_ptr<DbDetector> MakeDetector(bool former_cues) {
    DbDetectorOptions o;
    o.input_width_px = 480;
    o.input_height_px = 352;
    if (former_cues) {
      o.second_look.plate_adaptive_c = {2.0};
      o.second_look.plate_min_text_width_fraction = 0.0f;
    }
    absl::StatusOr<std::unique_ptr<DbDetector>> d = DbDetector::Create(
        JoinModelPath(ResolveModelDir(), kPpocrDetModelFile), o);
    EXPECT_TRUE(d.ok()) << d.status() << " (run scripts/setup.sh)";
    return d.ok() ? std::move(*d) : nullptr;
  }

  // Frame `index` of the evaluation's door-area frames for `seed`
  // (`signmap eval ocr --seed S`; a truncated set keeps frame indices).
  static eval::DoorFrame Frame(uint64_t seed, int index) {
    eval::DoorFrameOptions o;
    o.seed = seed;
    o.max_frames = index + 1;
    absl::StatusOr<std::unique_ptr<eval::DoorFrameGenerator>> gen =
        eval::DoorFrameGenerator::Create(o);
    EXPECT_TRUE(gen.ok()) << gen.status();
    absl::StatusOr<eval::DoorFrame> f = (*gen)->Render(index);
    EXPECT_TRUE(f.ok()) << f.status();
    return *f;
  }

  // The best-overlapping detection of the target's number line, or -1.
  static int BestOnLine(const std::vector<TextRegion>& regions, const eval::DoorFrame& f,
                        double* iou) {
    int best = -1;
    *iou = 0.0;
    for (size_t k = 0; k < regions.size(); ++k) {
      const double v = BoxIoU4(regions[k].quad_px, f.Target().line_quads.at(0));
      if (v > *iou) {
        *iou = v;
        best = static_cast<int>(k);
      }
    }
    return best;
  }

  static std::string ReadDigits(const eval::DoorFrame& f, const TextRegion& r) {
    static const auto* rec = [] {
      auto p = PpocrRecognizer::Create(ResolveModelDir());
      EXPECT_TRUE(p.ok()) << p.status();
      return p.ok() ? p->release() : nullptr;
    }();
    if (rec == nullptr) return "";
    RectifyOptions ro;
    ro.margin_ratio = 0.15f;  // the pipeline's default quiet zone
    absl::StatusOr<cv::Mat> crop = RectifyQuad(f.bgr, r.quad_px, ro);
    EXPECT_TRUE(crop.ok()) << crop.status();
    if (!crop.ok()) return "";
    RecognizeOptions opts;
    opts.digits_only = true;
    absl::StatusOr<RecognizedText> t = rec->Recognize(*crop, opts);
    EXPECT_TRUE(t.ok()) << t.status();
    return t.ok() ? t->text : "";
  }
};

// Seed 2, frame 34: hotel5 plate 518, hard, 1.55 m away, text ~40x22 px.
// The first pass sees nothing there and the weak adaptive constant (2)
// merges the blurred border with the text; the stronger one (5) finds the
// plate, and the second look reads it.
TEST_F(DbSecondLookFramesTest, ReadsAFarBlurredPlateTheFormerCuesMissed) {
  const eval::DoorFrame f = Frame(2, 34);
  ASSERT_EQ(f.Target().lines.at(0), "518");
  const DbDetector* former = Detector(/*former_cues=*/true);
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(former && now);
  absl::StatusOr<std::vector<TextRegion>> before = former->Detect(f.bgr);
  absl::StatusOr<std::vector<TextRegion>> after = now->Detect(f.bgr);
  ASSERT_TRUE(before.ok() && after.ok());
  double iou = 0;
  EXPECT_LT(BestOnLine(*before, f, &iou), 0) << "the former cues found it: the test is stale";
  const int k = BestOnLine(*after, f, &iou);
  ASSERT_GE(k, 0) << "no box on the plate's number";
  EXPECT_GE(iou, 0.3);
  EXPECT_EQ(ReadDigits(f, (*after)[k]), "518");
  EXPECT_LE(after->size(), before->size() + 1);
}

// Seed 1, frame 202: hotel5 plate 515, hard. The first pass cuts the
// blurred number short ("51", 37 of the 70 px plate width); the plate cue
// now looks again and the longer second-look line replaces the short box.
TEST_F(DbSecondLookFramesTest, RereadsANumberCutShortInsideItsPlate) {
  const eval::DoorFrame f = Frame(1, 202);
  ASSERT_EQ(f.Target().lines.at(0), "515");
  const DbDetector* former = Detector(/*former_cues=*/true);
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(former && now);
  absl::StatusOr<std::vector<TextRegion>> before = former->Detect(f.bgr);
  absl::StatusOr<std::vector<TextRegion>> after = now->Detect(f.bgr);
  ASSERT_TRUE(before.ok() && after.ok());
  double iou_before = 0, iou_after = 0;
  const int kb = BestOnLine(*before, f, &iou_before);
  const int ka = BestOnLine(*after, f, &iou_after);
  ASSERT_GE(kb, 0);
  ASSERT_GE(ka, 0);
  EXPECT_NE(ReadDigits(f, (*before)[kb]), "515") << "the first pass reads it: the test is stale";
  EXPECT_GT(iou_after, iou_before);
  EXPECT_EQ(ReadDigits(f, (*after)[ka]), "515");
  // The short box is replaced, not kept beside the long one.
  EXPECT_EQ(after->size(), before->size());
}

// The same frame with its plate painted over in the wall's colour: no cue
// fires on the wall, and no box appears where the plate was.
TEST_F(DbSecondLookFramesTest, AFrameWithoutItsPlateGainsNoBox) {
  eval::DoorFrame f = Frame(2, 34);
  const cv::Rect plate =
      cv::boundingRect(std::vector<cv::Point2f>(f.Target().plate_quad.begin(),
                                                f.Target().plate_quad.end()));
  const cv::Rect grown = cv::Rect(plate.x - 6, plate.y - 6, plate.width + 12, plate.height + 12) &
                         cv::Rect(0, 0, f.bgr.cols, f.bgr.rows);
  // Wall colour: the median of a strip left of the plate.
  const cv::Rect strip = cv::Rect(grown.x - 20, grown.y, 14, grown.height) &
                         cv::Rect(0, 0, f.bgr.cols, f.bgr.rows);
  ASSERT_FALSE(strip.empty());
  const cv::Scalar wall = cv::mean(f.bgr(strip));
  f.bgr(grown).setTo(wall);
  cv::GaussianBlur(f.bgr(grown), f.bgr(grown), cv::Size(5, 5), 0);
  const DbDetector* now = Detector(/*former_cues=*/false);
  ASSERT_TRUE(now);
  absl::StatusOr<std::vector<TextRegion>> after = now->Detect(f.bgr);
  ASSERT_TRUE(after.ok());
  for (const TextRegion& r : *after) {
    const cv::Rect2f b = cv::boundingRect(std::vector<cv::Point2f>(r.quad_px.begin(), r.quad_px.end()));
    EXPECT_LE((b & cv::Rect2f(grown)).area(), 0.2f * b.area()) << "a box on the blank wall: " << b;
  }
}

}  // namespace
}  // namespace signmap::ocr
