#include "libs/ocr/rectify.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace signmap::ocr {

absl::Status RectifyOptions::Validate() const {
  if (!(margin_ratio >= 0.0f) || !std::isfinite(margin_ratio)) {
    return absl::InvalidArgumentError(
        absl::StrCat("margin_ratio must be >= 0, got ", margin_ratio));
  }
  if (output_height_px < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("output_height_px must be >= 0, got ", output_height_px));
  }
  if (max_side_px <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("max_side_px must be > 0, got ", max_side_px));
  }
  return absl::OkStatus();
}

absl::StatusOr<RectifyGeometry> ComputeRectifyGeometry(const std::array<cv::Point2f, 4>& quad_px,
                                                       const RectifyOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  for (const cv::Point2f& p : quad_px) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      return absl::InvalidArgumentError("RectifyQuad: non-finite quad corner");
    }
  }
  const auto dist = [](const cv::Point2f& a, const cv::Point2f& b) {
    return std::hypot(a.x - b.x, a.y - b.y);
  };
  const float top = dist(quad_px[0], quad_px[1]);
  const float bottom = dist(quad_px[3], quad_px[2]);
  const float left = dist(quad_px[0], quad_px[3]);
  const float right = dist(quad_px[1], quad_px[2]);
  if (std::min({top, bottom, left, right}) < 1.0f) {
    return absl::InvalidArgumentError(
        "RectifyQuad: degenerate quad (an edge is shorter than 1 px)");
  }
  const float text_w = std::max(top, bottom);
  const float text_h = std::max(left, right);
  const float margin = options.margin_ratio * text_h;
  float scale = 1.0f;
  if (options.output_height_px > 0) scale = options.output_height_px / (text_h + 2 * margin);
  const int out_w = std::max(1, static_cast<int>(std::lround((text_w + 2 * margin) * scale)));
  const int out_h = options.output_height_px > 0
                        ? options.output_height_px
                        : std::max(1, static_cast<int>(std::lround(text_h + 2 * margin)));
  if (out_w > options.max_side_px || out_h > options.max_side_px) {
    return absl::InvalidArgumentError(absl::StrCat("RectifyQuad: output ", out_w, "x", out_h,
                                                   " exceeds max_side_px ", options.max_side_px));
  }
  // Map the quad onto the inner rectangle; the margin then samples the image
  // around the quad through the same homography.
  const float m = margin * scale;
  const float w = text_w * scale;
  const float h = text_h * scale;
  const cv::Point2f dst[4] = {{m, m}, {m + w, m}, {m + w, m + h}, {m, m + h}};
  RectifyGeometry g;
  g.image_to_crop = cv::Matx33d(cv::getPerspectiveTransform(quad_px.data(), dst));
  g.crop_size = cv::Size(out_w, out_h);
  g.text_rect = cv::Rect2f(m, m, w, h);
  return g;
}

absl::StatusOr<cv::Mat> RectifyQuad(const cv::Mat& image, const std::array<cv::Point2f, 4>& quad_px,
                                    const RectifyOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (image.empty() || image.cols <= 0 || image.rows <= 0) {
    return absl::InvalidArgumentError("RectifyQuad: empty image");
  }
  absl::StatusOr<RectifyGeometry> g = ComputeRectifyGeometry(quad_px, options);
  if (!g.ok()) return g.status();
  cv::Mat out;
  cv::warpPerspective(image, out, cv::Mat(g->image_to_crop), g->crop_size, cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  return out;
}

cv::Mat StretchContrast(const cv::Mat& crop) {
  if (crop.empty() || crop.depth() != CV_8U || (crop.channels() != 1 && crop.channels() != 3)) {
    return crop.clone();
  }
  cv::Mat grey;
  if (crop.channels() == 3) {
    cv::cvtColor(crop, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = crop;
  }
  int histogram[256] = {0};
  for (int y = 0; y < grey.rows; ++y) {
    const uchar* row = grey.ptr<uchar>(y);
    for (int x = 0; x < grey.cols; ++x) ++histogram[row[x]];
  }
  const long long total = static_cast<long long>(grey.rows) * grey.cols;
  const long long low_count = total * 2 / 100, high_count = total * 98 / 100;
  int lo = 0, hi = 255;
  long long seen = 0;
  for (int v = 0; v < 256; ++v) {
    if (seen <= low_count) lo = v;
    seen += histogram[v];
    if (seen >= high_count) {
      hi = v;
      break;
    }
  }
  if (hi - lo < 8) return crop.clone();
  cv::Mat out;
  const double gain = 255.0 / (hi - lo);
  crop.convertTo(out, crop.type(), gain, -gain * lo);  // saturates to 0..255
  return out;
}

absl::StatusOr<cv::Mat> ToBgr8(const cv::Mat& image, int max_side_px) {
  if (image.empty() || image.cols <= 0 || image.rows <= 0) {
    return absl::InvalidArgumentError("empty image");
  }
  if (image.dims != 2) return absl::InvalidArgumentError("image must be 2-dimensional");
  if (image.cols > max_side_px || image.rows > max_side_px) {
    return absl::InvalidArgumentError(absl::StrCat("image ", image.cols, "x", image.rows,
                                                   " exceeds the limit of ", max_side_px,
                                                   " px per side"));
  }
  if (image.depth() != CV_8U) {
    return absl::InvalidArgumentError("image must be 8-bit unsigned (CV_8U)");
  }
  cv::Mat bgr;
  switch (image.channels()) {
    case 3:
      return image;
    case 1:
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      return bgr;
    case 4:
      cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      return bgr;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("image must have 1, 3 or 4 channels, got ", image.channels()));
  }
}

}  // namespace signmap::ocr
