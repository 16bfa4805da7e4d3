// Word quads through OcrPipeline with the real engines: on a rotated line
// with known word ink (RecognizeRegions), and on a simulator doorplate
// (ReadSigns with the DB detector). Needs the models like ocr_dnn_test and
// FAILS with a hint without them; run with OMP_THREAD_LIMIT=1.
#include <algorithm>
#include <cmath>
#include <memory>
#include <opencv2/freetype.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_engines.h"
#include "libs/ocr/ocr_pipeline.h"
#include "libs/ocr/ocr_test_util.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/camera.h"
#include "libs/sim/viewpoints.h"

namespace signmap::ocr {
namespace {

// Position along the unit direction `u` from `origin` [px].
float Along(const cv::Point2f& p, const cv::Point2f& origin, const cv::Point2f& u) {
  return (p - origin).dot(u);
}

// The [min, max] of a quad's corners along `u`.
std::pair<float, float> Extent(const Quad& q, const cv::Point2f& origin, const cv::Point2f& u) {
  float lo = Along(q[0], origin, u), hi = lo;
  for (const cv::Point2f& p : q) {
    lo = std::min(lo, Along(p, origin, u));
    hi = std::max(hi, Along(p, origin, u));
  }
  return {lo, hi};
}

double Iou1d(std::pair<float, float> a, std::pair<float, float> b) {
  const float inter = std::max(0.0f, std::min(a.second, b.second) - std::max(a.first, b.first));
  const float uni = std::max(a.second, b.second) - std::min(a.first, b.first);
  return uni > 0 ? inter / uni : 0.0;
}

Quad Corners(const cv::Rect2f& r) {
  return {cv::Point2f(r.x, r.y), cv::Point2f(r.x + r.width, r.y),
          cv::Point2f(r.x + r.width, r.y + r.height), cv::Point2f(r.x, r.y + r.height)};
}

Quad Transform(const Quad& q, const cv::Mat& affine) {
  std::vector<cv::Point2f> pts(q.begin(), q.end());
  cv::transform(pts, pts, affine);
  return {pts[0], pts[1], pts[2], pts[3]};
}

// A 640x480 frame with the words drawn on a light panel and rotated by
// `rotation_deg` about the centre; the true quads of each word's ink and of
// the whole line.
struct RotatedLine {
  cv::Mat bgr;
  std::string text;
  std::vector<Quad> word_quads;
  Quad line_quad;
};

RotatedLine RenderRotatedLine(const std::vector<std::string>& words, int height, int gap_px,
                              double rotation_deg) {
  cv::Ptr<cv::freetype::FreeType2> ft = cv::freetype::createFreeType2();
  ft->loadFontData(std::string(testing::kDejaVuDir) + "DejaVuSans.ttf", 0);
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(200, 205, 210));
  cv::rectangle(frame, cv::Rect(100, 170, 440, 140), cv::Scalar(228, 231, 233), cv::FILLED);
  RotatedLine out;
  std::vector<cv::Rect> boxes;
  int x = 140;
  for (const std::string& w : words) {
    cv::Mat mask = cv::Mat::zeros(frame.size(), CV_8UC3);
    ft->putText(mask, w, {x, 260}, height, cv::Scalar::all(255), -1, cv::LINE_AA, true);
    ft->putText(frame, w, {x, 260}, height, cv::Scalar(35, 30, 30), -1, cv::LINE_AA, true);
    cv::Mat grey;
    cv::cvtColor(mask, grey, cv::COLOR_BGR2GRAY);
    boxes.push_back(cv::boundingRect(grey > 64));
    x = boxes.back().x + boxes.back().width + gap_px;
    out.text += (out.text.empty() ? "" : " ") + w;
  }
  cv::Rect ink = boxes[0];
  for (const cv::Rect& b : boxes) ink |= b;
  const cv::Mat R = cv::getRotationMatrix2D(cv::Point2f(320, 240), rotation_deg, 1.0);
  cv::warpAffine(frame, out.bgr, R, frame.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  for (const cv::Rect& b : boxes) {
    out.word_quads.push_back(Transform(Corners(cv::Rect2f(b.x, ink.y, b.width, ink.height)), R));
  }
  out.line_quad = Transform(Corners(cv::Rect2f(ink)), R);
  return out;
}

class OcrWordPipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    EngineSetOptions options;
    options.model_dir = ResolveModelDir();
    options.detectors = {"db"};
    options.recognizers = {"tesseract", "ppocr"};
    auto engines = CreateEngines(options);
    if (!engines.ok()) {
      *load_error_ = engines.status().ToString();
      return;
    }
    auto pipeline = OcrPipeline::Create(std::move(*engines));
    if (!pipeline.ok()) {
      *load_error_ = pipeline.status().ToString();
      return;
    }
    pipeline_ = std::move(pipeline).value().release();
  }
  static void TearDownTestSuite() {
    delete pipeline_;
    pipeline_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(pipeline_, nullptr) << "The OCR engines could not be loaded (models from "
                                  << ResolveModelDir()
                                  << "; run scripts/setup.sh, which CI runs first): "
                                  << *load_error_;
  }

  static inline OcrPipeline* pipeline_ = nullptr;
  static inline std::string* load_error_ = new std::string;
};

TEST_F(OcrWordPipelineTest, WordQuadsOfARotatedLineMatchTheInk) {
  const RotatedLine line = RenderRotatedLine({"fill", "WOMMW", "7"}, 40, 20, 6.0);
  const cv::Point2f origin = line.line_quad[0];
  cv::Point2f u = line.line_quad[1] - line.line_quad[0];
  u *= 1.0f / std::hypot(u.x, u.y);
  for (const std::string recognizer : {"ppocr", "tesseract"}) {
    ReadOptions options;
    options.recognizer = recognizer;
    auto result = pipeline_->RecognizeRegions(line.bgr, {line.line_quad}, options);
    ASSERT_TRUE(result.ok()) << result.status();
    ASSERT_EQ(result->lines.size(), 1u);
    const Line& read = result->lines[0];
    ASSERT_EQ(read.text, line.text) << recognizer;
    ASSERT_EQ(read.words.size(), 3u) << recognizer;
    const std::vector<Word> proportional = SplitWords(read.text, line.line_quad, 1.0f);
    double proportional_worst = 1.0;
    for (size_t i = 0; i < 3; ++i) {
      const auto truth = Extent(line.word_quads[i], origin, u);
      const auto got = Extent(read.words[i].quad_px, origin, u);
      EXPECT_GT(Iou1d(got, truth), 0.8)
          << recognizer << " \"" << read.words[i].text << "\": along the line [" << got.first
          << ", " << got.second << "] true [" << truth.first << ", " << truth.second << "]";
      proportional_worst =
          std::min(proportional_worst, Iou1d(Extent(proportional[i].quad_px, origin, u), truth));
      // Full line height, inside the line quad.
      for (const cv::Point2f& p : read.words[i].quad_px) {
        EXPECT_GE(
            cv::pointPolygonTest(
                std::vector<cv::Point2f>(line.line_quad.begin(), line.line_quad.end()), p, true),
            -1.0)
            << recognizer << " \"" << read.words[i].text << "\" corner " << p;
      }
    }
    EXPECT_LT(proportional_worst, 0.8) << "the proportional split would pass as well";
  }
}

// A simulator frame of an office doorplate ("514" / "John Smith") seen
// head-on from 0.6 m, read by the whole pipeline (DB detector): the name
// line's two words lie inside its quad, left to right, not overlapping.
TEST_F(OcrWordPipelineTest, SimulatorDoorplateWordsLieInsideTheLineInOrder) {
  auto world = sim::BuiltinWorld("office");
  ASSERT_TRUE(world.ok()) << world.status();
  sim::CameraOptions camera;
  camera.difficulty = sim::Difficulty::kEasy;
  auto renderer = sim::CameraRenderer::Create(*world, camera);
  ASSERT_TRUE(renderer.ok()) << renderer.status();
  sim::CameraMount mount;
  auto view = sim::ViewpointForPlate(*world, "d514", mount, 0.6);
  ASSERT_TRUE(view.ok()) << view.status();
  mount.pan_rad = view->pan_rad;
  mount.tilt_rad = view->tilt_rad;
  const sim::RenderedView rendered = (*renderer)->Render(view->T_map_base, mount, 0);
  const std::string name = "John Smith";
  for (const std::string recognizer : {"ppocr", "tesseract"}) {
    ReadOptions options;
    options.recognizer = recognizer;
    auto result = pipeline_->ReadSigns(rendered.bgr, options);
    ASSERT_TRUE(result.ok()) << result.status();
    const Line* found = nullptr;
    std::string all;
    for (const Block& b : result->blocks) {
      for (const Line& l : b.lines) {
        all += "\"" + l.text + "\" ";
        if (l.text == name) found = &l;
      }
    }
    ASSERT_NE(found, nullptr) << recognizer << " read " << all;
    ASSERT_EQ(found->words.size(), 2u) << recognizer;
    EXPECT_EQ(found->words[0].text, "John");
    EXPECT_EQ(found->words[1].text, "Smith");
    const std::vector<cv::Point2f> line_poly(found->quad_px.begin(), found->quad_px.end());
    cv::Point2f u = found->quad_px[1] - found->quad_px[0];
    u *= 1.0f / std::hypot(u.x, u.y);
    const cv::Point2f origin = found->quad_px[0];
    const float line_length = Extent(found->quad_px, origin, u).second;
    std::pair<float, float> previous{-1e9f, -1e9f};
    for (const Word& w : found->words) {
      for (const cv::Point2f& p : w.quad_px) {
        EXPECT_GE(cv::pointPolygonTest(line_poly, p, true), -1.0)
            << recognizer << " \"" << w.text << "\" corner " << p << " outside the line quad";
      }
      const auto extent = Extent(w.quad_px, origin, u);
      EXPECT_GT(extent.second - extent.first, 0.1f * line_length) << recognizer << " " << w.text;
      EXPECT_GE(extent.first, previous.second - 1.0f)
          << recognizer << " \"" << w.text << "\" overlaps or precedes the previous word";
      EXPECT_GT(w.confidence, 0.3f);
      EXPECT_LE(w.confidence, 1.0f);
      previous = extent;
    }
    // The words leave a gap (the space) and are not the proportional cut.
    const auto first = Extent(found->words[0].quad_px, origin, u);
    const auto second = Extent(found->words[1].quad_px, origin, u);
    EXPECT_GT(second.first - first.second, 0.02f * line_length) << recognizer << ": no gap";
  }
}

}  // namespace
}  // namespace signmap::ocr
