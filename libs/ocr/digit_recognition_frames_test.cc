// Digits-only PP-OCR reading of blurred room numbers on the evaluation's
// simulator door-area frames (libs/eval/door_frames.h, `signmap eval ocr
// --seed S`), through OcrPipeline::RecognizeRegions with the service's
// rectification and re-reads, on the true number line: hard-difficulty
// plates whose 5 PP-OCR splits between "S", "5" and "$" and that the
// digit-restricted argmax read as a 3 (CtcDecodeOptions::
// fold_digit_lookalikes). Needs the converted models (scripts/setup.sh),
// like ocr_dnn_test.
#include <memory>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "libs/eval/door_frames.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_engines.h"
#include "libs/ocr/ocr_pipeline.h"

namespace signmap::ocr {
namespace {

class DigitRecognitionFramesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { cv::setNumThreads(1); }

  // The pipeline of the service (PP-OCR, default rectification and
  // re-reads), with the digit look-alikes folded or not. Created once per
  // test binary (loading the networks costs ~0.5 s).
  static const OcrPipeline* Pipeline(bool fold) {
    static const OcrPipeline* folded = MakePipeline(true).release();
    static const OcrPipeline* plain = MakePipeline(false).release();
    return fold ? folded : plain;
  }

  static std::unique_ptr<OcrPipeline> MakePipeline(bool fold) {
    EngineSetOptions eo;
    eo.model_dir = ResolveModelDir();
    eo.detectors = {"morph"};  // unused: the regions are given
    eo.recognizers = {"ppocr"};
    eo.ppocr.decode.fold_digit_lookalikes = fold;
    absl::StatusOr<OcrEngines> engines = CreateEngines(eo);
    EXPECT_TRUE(engines.ok()) << engines.status() << " (run scripts/setup.sh)";
    if (!engines.ok()) return nullptr;
    PipelineOptions po;
    po.default_detector = "morph";
    po.default_recognizer = "ppocr";
    absl::StatusOr<std::unique_ptr<OcrPipeline>> p = OcrPipeline::Create(std::move(*engines), po);
    EXPECT_TRUE(p.ok()) << p.status();
    return p.ok() ? std::move(*p) : nullptr;
  }

  // Frame `index` of the evaluation's door-area frames for `seed` (a
  // truncated set keeps frame indices).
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

  // Digits-only read of the target's number line (its true quad).
  static std::string ReadNumber(const eval::DoorFrame& f, bool fold) {
    const OcrPipeline* p = Pipeline(fold);
    if (p == nullptr || f.Target().line_quads.empty()) return "<no pipeline or quad>";
    ReadOptions ro;
    ro.digits_only = true;
    absl::StatusOr<RecognizeResult> r = p->RecognizeRegions(f.bgr, {f.Target().line_quads[0]}, ro);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? r->lines.at(0).text : "<error>";
  }
};

// Seed 1, frame 96: hotel5 plate 520, hard, 1.45 m away at 27 deg, the
// number ~40x20 px and blurred. At the 5, PP-OCR gives "3" 0.37, "S" 0.30,
// "5" 0.22: the plain digit argmax read "320".
TEST_F(DigitRecognitionFramesTest, ReadsABlurredFiveSplitBetweenSAndFive) {
  const eval::DoorFrame f = Frame(1, 96);
  ASSERT_EQ(f.Target().lines.at(0), "520");
  EXPECT_NE(ReadNumber(f, /*fold=*/false), "520") << "read without the fold: the test is stale";
  EXPECT_EQ(ReadNumber(f, /*fold=*/true), "520");
}

// The fold turns no right digit into a wrong one on the first hotel5
// frames of seed 1 (doors 501-512, all three difficulties).
TEST_F(DigitRecognitionFramesTest, FirstFramesOfEveryDifficultyStillRead) {
  eval::DoorFrameOptions o;
  o.seed = 1;
  o.max_frames = 24;
  absl::StatusOr<std::unique_ptr<eval::DoorFrameGenerator>> gen =
      eval::DoorFrameGenerator::Create(o);
  ASSERT_TRUE(gen.ok()) << gen.status();
  int total = 0;
  for (int i = 0; i < (*gen)->size(); ++i) {
    if ((*gen)->spec(i).world != "hotel5") continue;
    absl::StatusOr<eval::DoorFrame> f = (*gen)->Render(i);
    ASSERT_TRUE(f.ok()) << f.status();
    ++total;
    EXPECT_EQ(ReadNumber(*f, /*fold=*/true), f->Target().lines.at(0)) << "frame " << i << " ("
                                          << eval::DifficultyName(f->spec.difficulty) << ")";
  }
  EXPECT_GE(total, 10);
}

}  // namespace
}  // namespace signmap::ocr
