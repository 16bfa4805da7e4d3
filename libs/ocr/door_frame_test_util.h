// Helpers of the OCR tests on the evaluation's simulator door-area frames
// (libs/eval/door_frames.h, the frames `signmap eval ocr --seed S` renders):
// the frames themselves, overlap with the target's number line, a
// digits-only read cut as the pipeline cuts it, and the plate painted out.
// Header-only; tests only. Needs the converted models (scripts/setup.sh).
#pragma once

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "libs/eval/door_frames.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/rectify.h"
#include "libs/ocr/text_types.h"

namespace signmap::ocr::testing {

using Quad4 = std::array<cv::Point2f, 4>;

inline cv::Rect2f QuadBounds(const Quad4& q) {
  return cv::boundingRect(std::vector<cv::Point2f>(q.begin(), q.end()));
}

// Axis-aligned IoU of two quads [px] (boxes of near-frontal plates).
inline double BoxIoU(const Quad4& a, const Quad4& b) {
  const cv::Rect2f ra = QuadBounds(a), rb = QuadBounds(b);
  const float inter = (ra & rb).area();
  return inter / std::max(1e-6f, ra.area() + rb.area() - inter);
}

// Frame `index` of the evaluation's door-area frames for `seed` (a
// truncated set keeps frame indices). One generator per seed, kept for the
// test binary (Create builds the worlds' renderers, the dominant cost).
inline eval::DoorFrame EvalDoorFrame(uint64_t seed, int index) {
  static auto* generators = new std::map<uint64_t, std::unique_ptr<eval::DoorFrameGenerator>>();
  std::unique_ptr<eval::DoorFrameGenerator>& gen = (*generators)[seed];
  if (gen == nullptr) {
    eval::DoorFrameOptions o;
    o.seed = seed;
    o.max_frames = 348;  // the evaluation's set (frame indices are kept)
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

// The detection that best overlaps the target's number line (its IoU in
// *iou), or -1.
inline int BestOnTargetLine(const std::vector<TextRegion>& regions, const eval::DoorFrame& f,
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

// PP-OCRv4 digits-only on the box, cut as the pipeline cuts it (quiet zone
// 0.15 of the text height); "" on an error (reported as a failure).
inline std::string ReadDigitsAsPipeline(const eval::DoorFrame& f, const TextRegion& r) {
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

// Paints the target plate of `f` over in the wall's colour (the mean of a
// strip left of it) and returns the painted area [px].
inline cv::Rect PaintOverPlate(eval::DoorFrame* f) {
  const cv::Rect frame_rect(0, 0, f->bgr.cols, f->bgr.rows);
  const cv::Rect plate = QuadBounds(f->Target().plate_quad);
  const cv::Rect grown =
      cv::Rect(plate.x - 6, plate.y - 6, plate.width + 12, plate.height + 12) & frame_rect;
  const cv::Rect strip = cv::Rect(grown.x - 20, grown.y, 14, grown.height) & frame_rect;
  EXPECT_FALSE(strip.empty());
  if (strip.empty()) return grown;
  f->bgr(grown).setTo(cv::mean(f->bgr(strip)));
  cv::GaussianBlur(f->bgr(grown), f->bgr(grown), cv::Size(5, 5), 0);
  return grown;
}

// No box of `regions` lies mostly (> 0.2 of its area) inside `painted`.
inline void ExpectNoBoxOn(const std::vector<TextRegion>& regions, const cv::Rect& painted,
                          const std::string& what) {
  for (const TextRegion& r : regions) {
    const cv::Rect2f b = QuadBounds(r.quad_px);
    EXPECT_LE((b & cv::Rect2f(painted)).area(), 0.2f * b.area())
        << what << ": a box on the blank wall: " << b;
  }
}

}  // namespace signmap::ocr::testing
