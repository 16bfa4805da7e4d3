// Digits-only PP-OCR reading of blurred room numbers on the evaluation's
// simulator door-area frames (libs/eval/door_frames.h, `signmap eval ocr
// --seed S`), through OcrPipeline::RecognizeRegions with the service's
// rectification and re-reads, on the true number line: hard-difficulty
// plates whose 5 PP-OCR splits between "S", "5" and "$" and that the
// digit-restricted argmax read as a 3 (CtcDecodeOptions::
// fold_digit_lookalikes), and numbers that only a horizontally stretched
// re-read reads (PipelineOptions::reread_horizontal_stretches). Needs the
// converted models (scripts/setup.sh), like ocr_dnn_test.
#include <memory>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "libs/eval/door_frames.h"
#include "libs/ocr/door_frame_test_util.h"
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
  static const OcrPipeline* Pipeline(bool fold, bool stretch = true) {
    static const OcrPipeline* folded = MakePipeline(true, true).release();
    static const OcrPipeline* plain = MakePipeline(false, true).release();
    static const OcrPipeline* unstretched = MakePipeline(true, false).release();
    if (!stretch) return unstretched;
    return fold ? folded : plain;
  }

  // stretch: PipelineOptions::reread_horizontal_stretches as default, or none.
  static std::unique_ptr<OcrPipeline> MakePipeline(bool fold, bool stretch) {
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
    if (!stretch) po.reread_horizontal_stretches.clear();
    absl::StatusOr<std::unique_ptr<OcrPipeline>> p = OcrPipeline::Create(std::move(*engines), po);
    EXPECT_TRUE(p.ok()) << p.status();
    return p.ok() ? std::move(*p) : nullptr;
  }

  // Digits-only read of the target's number line (its true quad).
  static std::string ReadNumber(const eval::DoorFrame& f, bool fold, bool stretch = true) {
    if (f.Target().line_quads.empty()) return "<no quad>";
    return ReadQuad(f, f.Target().line_quads[0], fold, stretch).text;
  }

  // Digits-only read of `quad` (full-image pixels).
  static Line ReadQuad(const eval::DoorFrame& f, const Quad& quad, bool fold, bool stretch) {
    const OcrPipeline* p = Pipeline(fold, stretch);
    Line error;
    error.text = "<no pipeline>";
    if (p == nullptr) return error;
    ReadOptions ro;
    ro.digits_only = true;
    absl::StatusOr<RecognizeResult> r = p->RecognizeRegions(f.bgr, {quad}, ro);
    EXPECT_TRUE(r.ok()) << r.status();
    error.text = "<error>";
    return r.ok() ? r->lines.at(0) : error;
  }
};

// Seed 1, frame 96: hotel5 plate 520, hard, 1.45 m away at 27 deg, the
// number ~40x20 px and blurred. At the 5, PP-OCR gives "3" 0.37, "S" 0.30,
// "5" 0.22: the plain digit argmax read "320".
TEST_F(DigitRecognitionFramesTest, ReadsABlurredFiveSplitBetweenSAndFive) {
  const eval::DoorFrame f = testing::EvalDoorFrame(1, 96);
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

// The DB boxes the service's detector (480x352 + second look) gave on two
// hard hotel5 numbers, recorded so that these tests do not move with the
// detector [px, TL TR BR BL].
// Seed 3, frame 234: plate 502, 1.47 m away at 26 deg with horizontal motion
// blur; the plain re-reads read "0" (0.26): the blurred 5 and 2 lose their
// CTC steps to the 0 (about 4 steps per digit at 48 px input height).
const Quad kSeed3Frame234DbBox = {cv::Point2f(268.6f, 254.4f), cv::Point2f(313.4f, 250.6f),
                                      cv::Point2f(313.3f, 271.2f), cv::Point2f(267.2f, 276.0f)};
// Seed 2, frame 288: plate 529; the plain re-reads read "520" (0.62).
const Quad kSeed2Frame288DbBox = {cv::Point2f(302.8f, 201.7f), cv::Point2f(346.8f, 201.7f),
                                      cv::Point2f(346.8f, 227.9f), cv::Point2f(302.8f, 227.9f)};

// PipelineOptions::reread_horizontal_stretches: a crop stretched 1.25x / 1.5x
// gives each digit more CTC steps; its read is kept when it is the most
// confident one.
TEST_F(DigitRecognitionFramesTest, StretchedRereadReadsAMotionBlurredNumber) {
  const eval::DoorFrame f = testing::EvalDoorFrame(3, 234);
  ASSERT_EQ(f.Target().lines.at(0), "502");
  EXPECT_NE(ReadQuad(f, kSeed3Frame234DbBox, true, /*stretch=*/false).text, "502")
      << "read without the stretched re-reads: the test is stale";
  const Line line = ReadQuad(f, kSeed3Frame234DbBox, true, /*stretch=*/true);
  EXPECT_EQ(line.text, "502");
  // The word quad lies on the number (mapped back from the stretched crop).
  ASSERT_EQ(line.words.size(), 1u);
  const cv::Rect2f word = cv::boundingRect(
      std::vector<cv::Point2f>(line.words[0].quad_px.begin(), line.words[0].quad_px.end()));
  EXPECT_GE(word.x, 262.0f);
  EXPECT_LE(word.x + word.width, 318.0f);
  EXPECT_GE(word.width, 25.0f);
}

TEST_F(DigitRecognitionFramesTest, StretchedRereadReadsTheLastDigitOfABlurredNumber) {
  const eval::DoorFrame f = testing::EvalDoorFrame(2, 288);
  ASSERT_EQ(f.Target().lines.at(0), "529");
  EXPECT_NE(ReadQuad(f, kSeed2Frame288DbBox, true, /*stretch=*/false).text, "529")
      << "read without the stretched re-reads: the test is stale";
  EXPECT_EQ(ReadQuad(f, kSeed2Frame288DbBox, true, /*stretch=*/true).text, "529");
}

// A read that is confident at once (>= reread_below_confidence, 0.9) is not
// read again, so the stretched re-reads cannot change it: the first hotel5
// frames of seed 1 read the same text with the same confidence either way,
// and the right number.
TEST_F(DigitRecognitionFramesTest, ConfidentReadsAreNotChangedByStretchedRereads) {
  eval::DoorFrameOptions o;
  o.seed = 1;
  o.max_frames = 12;
  absl::StatusOr<std::unique_ptr<eval::DoorFrameGenerator>> gen =
      eval::DoorFrameGenerator::Create(o);
  ASSERT_TRUE(gen.ok()) << gen.status();
  int confident = 0;
  for (int i = 0; i < (*gen)->size(); ++i) {
    if ((*gen)->spec(i).world != "hotel5") continue;
    absl::StatusOr<eval::DoorFrame> f = (*gen)->Render(i);
    ASSERT_TRUE(f.ok()) << f.status();
    const Quad& quad = f->Target().line_quads.at(0);
    const Line plain = ReadQuad(*f, quad, true, /*stretch=*/false);
    if (plain.confidence < 0.9f) continue;
    ++confident;
    const Line stretched = ReadQuad(*f, quad, true, /*stretch=*/true);
    EXPECT_EQ(stretched.text, plain.text) << "frame " << i;
    EXPECT_EQ(stretched.confidence, plain.confidence) << "frame " << i;
    EXPECT_EQ(stretched.text, f->Target().lines.at(0)) << "frame " << i;
  }
  EXPECT_GE(confident, 4);
}

}  // namespace
}  // namespace signmap::ocr
