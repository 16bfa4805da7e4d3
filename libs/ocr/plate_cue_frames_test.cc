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

  // `former` misses the target's number, the service boxes it (IoU >= 0.5
  // with the true line) and the box reads `number`; at most one box added.
  static void ExpectOnlyTheServiceReads(const DbDetector& former, uint64_t seed, int index,
                                        const std::string& number) {
    const eval::DoorFrame f = EvalDoorFrame(seed, index);
    ASSERT_EQ(f.Target().lines.at(0), number);
    absl::StatusOr<std::vector<TextRegion>> before = former.Detect(f.bgr);
    absl::StatusOr<std::vector<TextRegion>> after = Service()->Detect(f.bgr);
    ASSERT_TRUE(before.ok() && after.ok());
    double iou = 0;
    EXPECT_LT(BestOnTargetLine(*before, f, &iou), 0) << "found without the change: the test is stale";
    const int k = BestOnTargetLine(*after, f, &iou);
    ASSERT_GE(k, 0) << "no box on the plate's number";
    EXPECT_GE(iou, 0.5);
    EXPECT_EQ(ReadDigitsAsPipeline(f, (*after)[k]), number);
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
    eval::DoorFrame f = EvalDoorFrame(seed, index);
    const cv::Rect painted = PaintOverPlate(&f);
    absl::StatusOr<std::vector<TextRegion>> after = Service()->Detect(f.bgr);
    ASSERT_TRUE(after.ok());
    ExpectNoBoxOn(*after, painted,
                  "seed " + std::to_string(seed) + " frame " + std::to_string(index));
  }
}

}  // namespace
}  // namespace signmap::ocr
