#include "libs/ocr/detector_util.h"

#include <algorithm>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "absl/strings/str_cat.h"

namespace signmap::ocr {
namespace {

absl::Status CheckFrame(const cv::Mat& image, std::string_view detector_name, int min_side_px,
                        int max_side_px) {
  const std::string detector(detector_name);
  if (image.empty() || image.dims != 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("image: empty frame given to the ", detector, " detector"));
  }
  if (image.depth() != CV_8U) {
    return absl::InvalidArgumentError(absl::StrCat(
        "image: the ", detector, " detector needs 8-bit pixels, got OpenCV depth ", image.depth()));
  }
  if (image.channels() != 1 && image.channels() != 3 && image.channels() != 4) {
    return absl::InvalidArgumentError(absl::StrCat(
        "image: the ", detector, " detector needs 1, 3 or 4 channels, got ", image.channels()));
  }
  if (std::min(image.cols, image.rows) < min_side_px ||
      std::max(image.cols, image.rows) > max_side_px) {
    return absl::InvalidArgumentError(
        absl::StrCat("image: ", image.cols, "x", image.rows, " px is outside the ", detector,
                     " detector's range of sides [", min_side_px, ", ", max_side_px, "] px"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<cv::Mat> PrepareGrey(const cv::Mat& image, std::string_view detector,
                                    int min_side_px, int max_side_px) {
  if (absl::Status s = CheckFrame(image, detector, min_side_px, max_side_px); !s.ok()) return s;
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  return grey;
}

absl::StatusOr<cv::Mat> PrepareBgr(const cv::Mat& image, std::string_view detector, int min_side_px,
                                   int max_side_px) {
  if (absl::Status s = CheckFrame(image, detector, min_side_px, max_side_px); !s.ok()) return s;
  if (image.channels() == 3) return image;
  cv::Mat bgr;
  cv::cvtColor(image, bgr, image.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR);
  return bgr;
}

std::array<cv::Point2f, 4> RectToQuad(const cv::Rect2f& box) {
  return {cv::Point2f(box.x, box.y), cv::Point2f(box.x + box.width, box.y),
          cv::Point2f(box.x + box.width, box.y + box.height),
          cv::Point2f(box.x, box.y + box.height)};
}

std::array<cv::Point2f, 4> RotatedRectToQuad(const cv::RotatedRect& rect) {
  cv::Point2f p[4];
  rect.points(p);
  std::sort(p, p + 4, [](const cv::Point2f& a, const cv::Point2f& b) { return a.x < b.x; });
  const auto [tl, bl] = p[0].y <= p[1].y ? std::pair(p[0], p[1]) : std::pair(p[1], p[0]);
  const auto [tr, br] = p[2].y <= p[3].y ? std::pair(p[2], p[3]) : std::pair(p[3], p[2]);
  return {tl, tr, br, bl};
}

void SortReadingOrder(std::vector<TextRegion>* regions) {
  std::sort(regions->begin(), regions->end(), [](const TextRegion& a, const TextRegion& b) {
    const float ay = std::min(a.quad_px[0].y, a.quad_px[1].y);
    const float by = std::min(b.quad_px[0].y, b.quad_px[1].y);
    if (ay != by) return ay < by;
    return a.quad_px[0].x < b.quad_px[0].x;
  });
}

cv::Rect2f RegionBounds(const TextRegion& region) {
  float x0 = region.quad_px[0].x, x1 = x0, y0 = region.quad_px[0].y, y1 = y0;
  for (const cv::Point2f& p : region.quad_px) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

float BoxIoU(const cv::Rect2f& a, const cv::Rect2f& b) {
  const float inter = (a & b).area();
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

std::vector<int> NonMaxSuppression(const std::vector<cv::Rect2f>& boxes,
                                   const std::vector<float>& scores, float max_overlap,
                                   bool over_smaller) {
  std::vector<int> order(boxes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return scores[a] > scores[b]; });
  std::vector<int> kept;
  for (int i : order) {
    bool suppressed = false;
    for (int k : kept) {
      const float inter = (boxes[i] & boxes[k]).area();
      const float denom = over_smaller ? std::min(boxes[i].area(), boxes[k].area())
                                       : boxes[i].area() + boxes[k].area() - inter;
      if (denom > 0 && inter / denom > max_overlap) {
        suppressed = true;
        break;
      }
    }
    if (!suppressed) kept.push_back(i);
  }
  return kept;
}

}  // namespace signmap::ocr
