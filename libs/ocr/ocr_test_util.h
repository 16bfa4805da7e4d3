// Synthetic doorplate images with ground truth, for ocr_dnn_test and
// ocr_dnn_bench (test-only helpers; not part of signmap::ocr).
#pragma once

#include <array>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace signmap::ocr::testing {

inline constexpr char kDejaVuDir[] = "/usr/share/fonts/truetype/dejavu/";

struct RenderedLine {
  std::string text;
  std::array<cv::Point2f, 4> quad_px;  // tight glyph box, TextRegion order
};

struct RenderedScene {
  cv::Mat bgr;  // 640 x 480
  std::vector<RenderedLine> lines;
};

// A light doorplate with "Room 512" (bold) and "Dr. Anna Weber" on a
// textured wall, rotated by `rotation_deg` about the image centre, slightly
// blurred, with sensor noise. Deterministic for a given seed.
RenderedScene RenderDoorplateScene(double rotation_deg = 4.0, unsigned seed = 1);

// One dark line of text on a light background with a margin of ~height/4,
// glyphs about `text_height_px` tall.
cv::Mat RenderLineCrop(const std::string& text, int text_height_px = 40,
                       const std::string& font_file = "DejaVuSans.ttf");

// Intersection over union of two convex quads.
double QuadIoU(const std::array<cv::Point2f, 4>& a, const std::array<cv::Point2f, 4>& b);

}  // namespace signmap::ocr::testing
