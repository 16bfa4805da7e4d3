// Plate cues of the DB detector's second look on simulator door-area frames
// with ground truth (libs/eval/door_frames.h, the frames `signmap eval ocr
// --seed S` renders), at the service's 480x352 input: plates the cues of
// before missed are boxed and read, and the same frames with their plate
// painted out gain no box. Needs the converted models (scripts/setup.sh),
// like ocr_db_second_look_test.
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
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/rectify.h"

namespace signmap::ocr {
namespace {

using Quad4 = std::array<cv::Point2f, 4>;

cv::Rect2f Bounds(const Quad4& q) {
  return cv::boundingRect(std::vector<cv::Point2f>(q.begin(), q.end()));
}

// Axis-aligned IoU of two quads [px].
double BoxIoU(const Quad4& a, const Quad4& b) {
  const cv::Rect2f ra = Bounds(a), rb = Bounds(b);
  const float inter = (ra & rb).area();
  return inter / std::max(1e-6f, ra.area() + rb.area() - inter);
}

class PlateCueFramesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { cv::setNumThreads(1); }

  // The service's DB detector (480x352, second look on) with `edit` applied
  // to its options. Loading a network costs ~0.5 s: each caller keeps its own.
  template <typename Edit>
  static std::unique_ptr<DbDetector> MakeDetector(Edit edit) {
    DbDetectorOptions o;
    o.input_width_px = 480;
    o.input_height_px = 352;
    edit(&o);
    absl::StatusOr<std::unique_ptr<DbDetector>> d =
        DbDetector::Create(JoinModelPath(ResolveModelDir(), kPpocrDetModelFile), o);
    EXPECT_TRUE(d.ok()) << d.status() << " (run scripts/setup.sh)";
    return d.ok() ? std::move(*d) : nullptr;
  }
  static const DbDetector* Service() {
    static const DbDetector* d = MakeDetector([](DbDetectorOptions*) {}).release();
    return d;
  }

  // Frame `index` of the evaluation's frames for `seed` (one generator per
  // seed, kept for the binary: building the renderers dominates).
  static eval::DoorFrame Frame(uint64_t seed, int index) {
    static auto* generators = new std::map<uint64_t, std::unique_ptr<eval::DoorFrameGenerator>>();
    std::unique_ptr<eval::DoorFrameGenerator>& gen = (*generators)[seed];
    if (gen == nullptr) {
      eval::DoorFrameOptions o;
      o.seed = seed;
      o.max_frames = 348;  // the evaluation's set
      absl::StatusOr<std::unique_ptr<eval::DoorFrameGenerator>> created =
          eval::DoorFrameGenerator::Create(o);
      EXPECT_TRUE(created.ok()) << created.status();
      if (!created.ok()) return {};
      gen = std::move(*created);
    }
    absl::StatusOr<eval::DoorFrame> f = gen->Render(index);
    EXPECT_TRUE(f.ok()) << f.status();
    return f.ok() ? *f : eval::DoorFrame{};
  }

  // The detection that best overlaps the target's number line, or -1.
  static int BestOnLine(const std::vector<TextRegion>& regions, const eval::DoorFrame& f,
                        double* iou) {
    int best = -1;
    *iou = 0.0;
    for (size_t k = 0; k < regions.size(); ++k) {
      const double v = BoxIoU(regions[k].quad_px, f.Target().line_quads.at(0));
      if (v > *iou) {
        *iou = v;
        best = static_cast<int>(k);
      }
    }
    return best;
  }

  // PP-OCRv4 digits-only on the box, cut as the pipeline cuts it.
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

  // `former` misses the target's number, the service boxes it (IoU >= 0.5
  // with the true line) and the box reads `number`; at most one box added.
  static void ExpectOnlyTheServiceReads(const DbDetector& former, uint64_t seed, int index,
                                        const std::string& number) {
    const eval::DoorFrame f = Frame(seed, index);
    ASSERT_EQ(f.Target().lines.at(0), number);
    absl::StatusOr<std::vector<TextRegion>> before = former.Detect(f.bgr);
    absl::StatusOr<std::vector<TextRegion>> after = Service()->Detect(f.bgr);
    ASSERT_TRUE(before.ok() && after.ok());
    double iou = 0;
    EXPECT_LT(BestOnLine(*before, f, &iou), 0) << "found without the change: the test is stale";
    const int k = BestOnLine(*after, f, &iou);
    ASSERT_GE(k, 0) << "no box on the plate's number";
    EXPECT_GE(iou, 0.5);
    EXPECT_EQ(ReadDigits(f, (*after)[k]), number);
    EXPECT_LE(after->size(), before->size() + 1);
  }
};

// Seed 5, frame 332: hotel5 plate 522, hard, 1.25 m away, blurred. DB sees
// no text on it (not even in an upscaled window) and the doorplate filter
// no quadrilateral (the top border is cut off from the rest). Its light blob
// had two 8 px legs of wall below it (light reaching through the blurred
// bottom border; rectangularity 0.65); without them it is the plate, and
// its ink line reads "522".
TEST_F(PlateCueFramesTest, LightPlateWithLegsOfWallBelowIsRead) {
  const std::unique_ptr<DbDetector> former =
      MakeDetector([](DbDetectorOptions* o) { o->second_look.light_plate.trim_fraction = 0.0f; });
  ASSERT_TRUE(former && Service());
  ExpectOnlyTheServiceReads(*former, 5, 332, "522");
}

// The same frame with its plate painted over in the wall's colour (the
// mean of a strip left of it): no box appears where the plate was.
TEST_F(PlateCueFramesTest, TheFrameWithoutItsPlateGainsNoBox) {
  ASSERT_TRUE(Service());
  for (const auto& [seed, index] : {std::pair(5, 332)}) {
    eval::DoorFrame f = Frame(seed, index);
    const cv::Rect plate = Bounds(f.Target().plate_quad);
    const cv::Rect frame_rect(0, 0, f.bgr.cols, f.bgr.rows);
    const cv::Rect grown =
        cv::Rect(plate.x - 6, plate.y - 6, plate.width + 12, plate.height + 12) & frame_rect;
    const cv::Rect strip = cv::Rect(grown.x - 20, grown.y, 14, grown.height) & frame_rect;
    ASSERT_FALSE(strip.empty());
    f.bgr(grown).setTo(cv::mean(f.bgr(strip)));
    cv::GaussianBlur(f.bgr(grown), f.bgr(grown), cv::Size(5, 5), 0);
    absl::StatusOr<std::vector<TextRegion>> after = Service()->Detect(f.bgr);
    ASSERT_TRUE(after.ok());
    for (const TextRegion& r : *after) {
      const cv::Rect2f b = Bounds(r.quad_px);
      EXPECT_LE((b & cv::Rect2f(grown)).area(), 0.2f * b.area())
          << "seed " << seed << " frame " << index << ": a box on the blank wall: " << b;
    }
  }
}

}  // namespace
}  // namespace signmap::ocr
