// OcrPipeline with fake engines: ROI offsets, blocks/lines/words, option
// errors naming the field, stop checks.
#include "libs/ocr/ocr_pipeline.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/ocr/fake_engines.h"
#include "libs/ocr/rectify.h"
#include <opencv2/imgproc.hpp>
#include <cmath>

namespace signmap::ocr {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::FakeCounters;
using testing::MakeFakePipeline;
using testing::RectQuad;

const cv::Mat kFrame(240, 320, CV_8UC3, cv::Scalar::all(200));

std::vector<TextRegion> PlateRegions() {
  // Two lines of one plate and a far-away third line.
  return {{RectQuad(40, 40, 100, 20), 0.9f},
          {RectQuad(40, 66, 120, 16), 0.8f},
          {RectQuad(220, 200, 60, 14), 0.7f}};
}

TEST(OcrPipelineTest, ReadSignsGroupsLinesIntoBlocks) {
  FakeCounters counters;
  auto pipeline = MakeFakePipeline(PlateRegions(), 0, 0, &counters);
  auto result = pipeline->ReadSigns(kFrame, {});
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->blocks.size(), 2u);
  EXPECT_EQ(result->blocks[0].lines.size(), 2u);
  EXPECT_EQ(result->blocks[1].lines.size(), 1u);
  const Line& line = result->blocks[0].lines[0];
  EXPECT_EQ(line.text, "Room 7");
  EXPECT_FLOAT_EQ(line.confidence, 0.9f);
  EXPECT_FLOAT_EQ(line.detection_score, 0.9f);
  ASSERT_EQ(line.words.size(), 2u);
  EXPECT_EQ(line.words[0].text, "Room");
  EXPECT_EQ(line.words[1].text, "7");
  EXPECT_NEAR(line.words[0].quad_px[0].x, 40.0f, 1e-3);
  EXPECT_NEAR(line.words[1].quad_px[1].x, 140.0f, 1e-3);
  EXPECT_EQ(result->detector_engine, "fake_detector");
  EXPECT_EQ(result->recognizer_engine, "fake_recognizer");
  EXPECT_EQ(counters.recognize_calls.load(), 3);
  EXPECT_GE(result->timings.total_ms, result->timings.detect_ms);
}

// Reads "Room 7" with word positions at fixed fractions of the crop's
// text part (crop = the quad plus the pipeline's 0.15 x height margin).
class PositionRecognizer final : public TextRecognizer {
 public:
  absl::StatusOr<RecognizedText> Recognize(const cv::Mat& crop,
                                           const RecognizeOptions& options) const override {
    const float m = std::round(0.15f * 20.0f);  // margin of a 20 px high quad [px]
    const float w = crop.cols - 2 * m;
    RecognizedText r{"Room 7", 0.8f};
    r.words = {{"Room", m + 0.0f * w, m + 0.5f * w, 0.95f},
               {"7", m + 0.9f * w, m + 1.2f * w, 0.65f}};  // runs into the margin
    return r;
  }
  std::string_view name() const override { return "positions"; }
};

TEST(OcrPipelineTest, WordQuadsComeFromTheRecognizersPositions) {
  OcrEngines engines;
  engines.detectors["fake"] =
      std::make_unique<testing::FakeDetector>(std::vector<TextRegion>{}, 0, nullptr);
  engines.recognizers["positions"] = std::make_unique<PositionRecognizer>();
  PipelineOptions options;
  options.default_detector = "fake";
  options.default_recognizer = "positions";
  options.reread_below_confidence = 0.0f;
  auto pipeline = OcrPipeline::Create(std::move(engines), options);
  ASSERT_TRUE(pipeline.ok()) << pipeline.status();
  // A 100 x 20 px line at (40, 40).
  auto result = (*pipeline)->RecognizeRegions(kFrame, {RectQuad(40, 40, 100, 20)}, {});
  ASSERT_TRUE(result.ok()) << result.status();
  const Line& line = result->lines.at(0);
  ASSERT_EQ(line.words.size(), 2u);
  EXPECT_EQ(line.words[0].text, "Room");
  // The proportional split would end "Room" at 40 + 100 * 4 / 6 = 106.7.
  EXPECT_NEAR(line.words[0].quad_px[0].x, 40.0f, 0.1);
  EXPECT_NEAR(line.words[0].quad_px[1].x, 90.0f, 0.1);
  EXPECT_NEAR(line.words[0].quad_px[0].y, 40.0f, 0.1);
  EXPECT_NEAR(line.words[0].quad_px[3].y, 60.0f, 0.1);
  EXPECT_FLOAT_EQ(line.words[0].confidence, 0.95f);
  EXPECT_NEAR(line.words[1].quad_px[0].x, 130.0f, 0.1);
  EXPECT_NEAR(line.words[1].quad_px[1].x, 140.0f, 0.1);  // clamped to the quad's end
  EXPECT_FLOAT_EQ(line.words[1].confidence, 0.65f);
  EXPECT_FLOAT_EQ(line.confidence, 0.8f);
}

TEST(OcrPipelineTest, WordsFromPositionsFollowsARotatedQuadAndRejectsMismatches) {
  // A 100 x 20 quad rotated by 90 degrees: text running down the image.
  const Quad quad = {cv::Point2f(60, 10), cv::Point2f(60, 110), cv::Point2f(40, 110),
                     cv::Point2f(40, 10)};
  RectifyOptions rectify;
  rectify.margin_ratio = 0.5f;  // 10 px
  auto geometry = ComputeRectifyGeometry(quad, rectify);
  ASSERT_TRUE(geometry.ok()) << geometry.status();
  EXPECT_EQ(geometry->crop_size, cv::Size(120, 40));
  RecognizedText read{"ab cd", 0.7f};
  read.words = {{"ab", 10, 30, 0.9f}, {"cd", 90, 110, 0.5f}};
  const std::vector<Word> words = WordsFromPositions(read, *geometry);
  ASSERT_EQ(words.size(), 2u);
  EXPECT_NEAR(words[0].quad_px[0].x, 60.0f, 1e-3);  // top-left on the quad's top edge
  EXPECT_NEAR(words[0].quad_px[0].y, 10.0f, 1e-3);
  EXPECT_NEAR(words[0].quad_px[1].y, 30.0f, 1e-3);
  EXPECT_NEAR(words[0].quad_px[3].x, 40.0f, 1e-3);  // bottom edge
  EXPECT_NEAR(words[1].quad_px[0].y, 90.0f, 1e-3);
  EXPECT_NEAR(words[1].quad_px[1].y, 110.0f, 1e-3);
  // Positions that do not spell the text, or none: no words (the caller
  // falls back to SplitWords).
  read.text = "ab cde";
  EXPECT_TRUE(WordsFromPositions(read, *geometry).empty());
  EXPECT_TRUE(WordsFromPositions(RecognizedText{"ab cd", 0.7f}, *geometry).empty());
}

TEST(OcrPipelineTest, RoiOffsetsRegionsToFullImagePixels) {
  auto pipeline = MakeFakePipeline({{RectQuad(5, 5, 50, 10), 0.9f}}, 0, 0, nullptr);
  ReadOptions options;
  options.roi = cv::Rect(100, 50, 120, 80);
  auto detected = pipeline->Detect(kFrame, options);
  ASSERT_TRUE(detected.ok()) << detected.status();
  ASSERT_EQ(detected->regions.size(), 1u);
  EXPECT_FLOAT_EQ(detected->regions[0].quad_px[0].x, 105.0f);
  EXPECT_FLOAT_EQ(detected->regions[0].quad_px[0].y, 55.0f);
}

TEST(OcrPipelineTest, BadOptionsNameTheField) {
  auto pipeline = MakeFakePipeline(PlateRegions(), 0, 0, nullptr);
  ReadOptions options;
  options.detector = "nope";
  auto r = pipeline->ReadSigns(kFrame, options);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(r.status().message()), StartsWith("options.detector: unknown"));
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("available: fake"));
  options = {};
  options.recognizer = "nope";
  r = pipeline->ReadSigns(kFrame, options);
  EXPECT_THAT(std::string(r.status().message()), StartsWith("options.recognizer: unknown"));
  for (const cv::Rect roi : {cv::Rect(300, 0, 50, 10), cv::Rect(0, 0, 0, 10),
                             cv::Rect(-1, 0, 10, 10), cv::Rect(0, 200, 10, 41)}) {
    options = {};
    options.roi = roi;
    r = pipeline->ReadSigns(kFrame, options);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << roi.x << "," << roi.y << " " << roi.width << "x" << roi.height;
    EXPECT_THAT(std::string(r.status().message()), StartsWith("options.roi:")) << roi.x << "," << roi.y << " " << roi.width << "x" << roi.height;
  }
}

TEST(OcrPipelineTest, RecognizeRegionsKeepsOrderAndValidatesQuads) {
  auto pipeline = MakeFakePipeline({}, 0, 0, nullptr);
  ReadOptions digits;
  digits.digits_only = true;
  auto r = pipeline->RecognizeRegions(kFrame, {RectQuad(10, 10, 50, 20), RectQuad(10, 40, 50, 20)},
                                      digits);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->lines.size(), 2u);
  EXPECT_EQ(r->lines[1].text, "42");
  EXPECT_FLOAT_EQ(r->lines[1].quad_px[0].y, 40.0f);

  auto bad = pipeline->RecognizeRegions(kFrame, {RectQuad(10, 10, 50, 20), RectQuad(500, 500, 5, 5)},
                                        {});
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(bad.status().message()), StartsWith("regions[1]:"));
  bad = pipeline->RecognizeRegions(kFrame, {RectQuad(10, 10, 0.1f, 20)}, {});
  EXPECT_THAT(std::string(bad.status().message()), StartsWith("regions[0]:"));
  Quad nan_quad = RectQuad(10, 10, 50, 20);
  nan_quad[2].x = std::nanf("");
  bad = pipeline->RecognizeRegions(kFrame, {nan_quad}, {});
  EXPECT_THAT(std::string(bad.status().message()), StartsWith("regions[0]: non-finite"));
  bad = pipeline->RecognizeRegions(kFrame, {}, {});
  EXPECT_THAT(std::string(bad.status().message()), StartsWith("regions:"));
}

TEST(OcrPipelineTest, StopCheckStopsBetweenRegions) {
  FakeCounters counters;
  std::vector<TextRegion> many;
  for (int i = 0; i < 10; ++i) many.push_back({RectQuad(10, 10 + 20 * i, 60, 12), 0.9f});
  auto pipeline = MakeFakePipeline(many, 0, 0, &counters);
  int checks = 0;
  const StopCheck stop = [&] {
    return ++checks > 3 ? absl::CancelledError("stop") : absl::OkStatus();
  };
  auto r = pipeline->ReadSigns(kFrame, {}, stop);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(counters.recognize_calls.load(), 2);  // check 1 before detection, then 2 lines
}

// Confident only on crops at least `min_width` px wide (a quiet zone wider
// than the first crop's); counts its calls.
class WidthSensitiveRecognizer final : public TextRecognizer {
 public:
  explicit WidthSensitiveRecognizer(int min_width) : min_width_(min_width) {}
  absl::StatusOr<RecognizedText> Recognize(const cv::Mat& crop,
                                           const RecognizeOptions& options) const override {
    ++calls;
    widths.push_back(crop.cols);
    if (crop.cols >= min_width_) return RecognizedText{"512", 0.97f};
    return RecognizedText{"572", 0.5f};
  }
  std::string_view name() const override { return "width_sensitive"; }
  mutable int calls = 0;
  mutable std::vector<int> widths;

 private:
  int min_width_;
};

std::unique_ptr<OcrPipeline> WidthPipeline(int min_width, const WidthSensitiveRecognizer** rec,
                                           PipelineOptions options = {}) {
  OcrEngines engines;
  engines.detectors["fake"] = std::make_unique<testing::FakeDetector>(std::vector<TextRegion>{}, 0, nullptr);
  auto r = std::make_unique<WidthSensitiveRecognizer>(min_width);
  *rec = r.get();
  engines.recognizers["fake"] = std::move(r);
  options.default_detector = "fake";
  options.default_recognizer = "fake";
  return std::move(OcrPipeline::Create(std::move(engines), options)).value();
}

TEST(OcrPipelineTest, UncertainDigitReadIsReadAgainFromAWiderCropAndTheConfidentReadWins) {
  // A 100 x 20 quad: margin 0.15 -> 106 px wide, 0.05 -> 102, 0.35 -> 114.
  const WidthSensitiveRecognizer* rec = nullptr;
  auto pipeline = WidthPipeline(110, &rec);
  ReadOptions options;
  options.digits_only = true;
  auto r = pipeline->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->lines[0].text, "512");
  EXPECT_FLOAT_EQ(r->lines[0].confidence, 0.97f);
  // First crop, contrast-stretched crop, margin 0.05, margin 0.35 (then confident).
  EXPECT_EQ(rec->calls, 4);
  EXPECT_EQ(rec->widths.back(), 114);
}

TEST(OcrPipelineTest, StillUncertainDigitReadIsReadAgainFromHorizontallyStretchedCrops) {
  // Crops 106 (first), 106 (contrast), 102 (margin 0.05), 114 (0.35) px wide;
  // then stretched 1.25x: 133, 128, 143 (confident: stop).
  const WidthSensitiveRecognizer* rec = nullptr;
  auto pipeline = WidthPipeline(140, &rec);
  ReadOptions options;
  options.digits_only = true;
  auto r = pipeline->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->lines[0].text, "512");
  EXPECT_EQ(rec->calls, 7);
  EXPECT_EQ(rec->widths.back(), 143);
  PipelineOptions none;
  none.reread_horizontal_stretches.clear();
  auto unstretched = WidthPipeline(140, &rec, none);
  r = unstretched->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, options);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->lines[0].text, "572");
  EXPECT_EQ(rec->calls, 4);
  PipelineOptions bad;
  bad.reread_horizontal_stretches = {0.0f};
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(OcrPipelineTest, ConfidentOrGeneralTextReadsAreNotReadAgain) {
  const WidthSensitiveRecognizer* rec = nullptr;
  auto pipeline = WidthPipeline(0, &rec);  // always confident
  ReadOptions digits;
  digits.digits_only = true;
  ASSERT_TRUE(pipeline->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, digits).ok());
  EXPECT_EQ(rec->calls, 1);
  auto unsure = WidthPipeline(1000, &rec);  // never confident, general text: one read
  auto r = unsure->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, {});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(rec->calls, 1);
  EXPECT_EQ(r->lines[0].text, "572");
  PipelineOptions off;
  off.reread_below_confidence = 0.0f;
  auto disabled = WidthPipeline(1000, &rec, off);
  ASSERT_TRUE(disabled->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, digits).ok());
  EXPECT_EQ(rec->calls, 1);
  PipelineOptions bad;
  bad.reread_margin_ratios = {-1.0f};
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(OcrPipelineTest, RereadsStopOnceEnoughReadsAgree) {
  // Never confident ("572" at 0.5 from every crop): all 9 alternatives run.
  const WidthSensitiveRecognizer* rec = nullptr;
  ReadOptions digits;
  digits.digits_only = true;
  auto all = WidthPipeline(1000, &rec);
  ASSERT_TRUE(all->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, digits).ok());
  EXPECT_EQ(rec->calls, 10);
  // Two agreeing reads at >= 0.5: the first and the contrast-stretched one.
  PipelineOptions agree;
  agree.reread_agreeing_reads = 2;
  agree.reread_agreeing_min_confidence = 0.5f;
  auto early = WidthPipeline(1000, &rec, agree);
  auto r = early->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, digits);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->lines[0].text, "572");
  EXPECT_EQ(rec->calls, 2);
  // Agreement below the minimum confidence does not stop.
  agree.reread_agreeing_min_confidence = 0.6f;
  auto unsure = WidthPipeline(1000, &rec, agree);
  ASSERT_TRUE(unsure->RecognizeRegions(kFrame, {RectQuad(100, 100, 100, 20)}, digits).ok());
  EXPECT_EQ(rec->calls, 10);
  for (int bad_count : {-1, 1, 17}) {
    PipelineOptions bad;
    bad.reread_agreeing_reads = bad_count;
    const absl::Status s = bad.Validate();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << bad_count;
    EXPECT_NE(s.message().find("reread_agreeing_reads"), std::string::npos) << s;
  }
  PipelineOptions bad;
  bad.reread_agreeing_min_confidence = 1.5f;
  EXPECT_NE(bad.Validate().message().find("reread_agreeing_min_confidence"), std::string::npos);
}

TEST(OcrPipelineTest, UncertainLinesBesideAConfidentOneAreNotReadAgain) {
  // Crop widths: a 100 x 20 quad -> 106 px ("572", 0.5, uncertain), a
  // 120 x 20 quad -> 126 px ("512", 0.97, confident at once).
  const std::vector<Quad> both = {RectQuad(100, 100, 100, 20), RectQuad(100, 200, 120, 20)};
  ReadOptions digits;
  digits.digits_only = true;
  const WidthSensitiveRecognizer* rec = nullptr;
  PipelineOptions each;
  each.reread_only_without_confident_line = false;
  auto per_line = WidthPipeline(110, &rec, each);
  auto r = per_line->RecognizeRegions(kFrame, both, digits);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(rec->calls, 5);  // the uncertain line: 4 reads (the margin 0.35 crop wins)
  EXPECT_EQ(r->lines[0].text, "512");
  PipelineOptions gate;
  gate.reread_only_without_confident_line = true;
  auto gated = WidthPipeline(110, &rec, gate);
  r = gated->RecognizeRegions(kFrame, both, digits);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(rec->calls, 2);  // one read each
  ASSERT_EQ(r->lines.size(), 2u);
  EXPECT_EQ(r->lines[0].text, "572");
  EXPECT_EQ(r->lines[1].text, "512");
  // Without a confident line, the uncertain one is still read again; the
  // same through ReadSigns.
  r = gated->RecognizeRegions(kFrame, {both[0]}, digits);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(rec->calls, 2 + 4);
  EXPECT_EQ(r->lines[0].text, "512");
  // A degenerate quad still names its index.
  const Quad point = {cv::Point2f(5, 5), cv::Point2f(5, 5), cv::Point2f(5, 5), cv::Point2f(5, 5)};
  auto bad = gated->RecognizeRegions(kFrame, {both[1], point}, digits);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("regions[1]"), std::string::npos) << bad.status();
}

TEST(StretchContrastTest, StretchesADarkFlatCropToTheFullRange) {
  cv::Mat crop(20, 100, CV_8UC3, cv::Scalar::all(60));
  cv::rectangle(crop, cv::Rect(40, 5, 20, 10), cv::Scalar::all(30), cv::FILLED);
  const cv::Mat out = StretchContrast(crop);
  double lo = 0, hi = 0;
  cv::minMaxLoc(out.reshape(1), &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 255.0);
  EXPECT_EQ(out.type(), crop.type());
  // Nothing to stretch: unchanged.
  const cv::Mat flat(20, 100, CV_8UC1, cv::Scalar(90));
  EXPECT_EQ(cv::norm(StretchContrast(flat), flat, cv::NORM_INF), 0.0);
}

TEST(OcrPipelineTest, CreateNeedsTheDefaultEngines) {
  OcrEngines engines;
  EXPECT_EQ(OcrPipeline::Create(std::move(engines)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace signmap::ocr
