#include "libs/ocr/doorplate_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/ocr/detector_util.h"

namespace signmap::ocr {
namespace {

// Orders 4 corners TL, TR, BR, BL: clockwise on screen around the centroid,
// starting from the corner with the smallest x + y.
std::array<cv::Point2f, 4> OrderCorners(std::array<cv::Point2f, 4> p) {
  const cv::Point2f c = (p[0] + p[1] + p[2] + p[3]) * 0.25f;
  std::sort(p.begin(), p.end(), [&c](const cv::Point2f& a, const cv::Point2f& b) {
    return std::atan2(a.y - c.y, a.x - c.x) < std::atan2(b.y - c.y, b.x - c.x);
  });
  const int first =
      static_cast<int>(std::min_element(p.begin(), p.end(),
                                        [](const cv::Point2f& a, const cv::Point2f& b) {
                                          return a.x + a.y < b.x + b.y;
                                        }) -
                       p.begin());
  std::rotate(p.begin(), p.begin() + first, p.end());
  return p;
}

// Refines the corners of a quadrilateral approximation: fits a line to the
// contour points of each side (leaving out 15 % at each end, where the
// corners are rounded by blur) and intersects neighbouring lines. Falls back
// to the polygon vertex when a side has too few points or lines are parallel.
std::array<cv::Point2f, 4> RefineCorners(const std::vector<cv::Point>& contour,
                                         const std::vector<int>& vertex_index) {
  const int n = static_cast<int>(contour.size());
  std::array<cv::Vec4f, 4> lines;
  std::array<bool, 4> ok{};
  for (int s = 0; s < 4; ++s) {
    const int a = vertex_index[s], b = vertex_index[(s + 1) % 4];
    const int len = (b - a + n) % n;
    std::vector<cv::Point2f> pts;
    for (int k = len * 15 / 100; k <= len - len * 15 / 100; ++k)
      pts.push_back(contour[(a + k) % n]);
    if (pts.size() >= 4) {
      cv::fitLine(pts, lines[s], cv::DIST_HUBER, 0, 0.01, 0.01);
      ok[s] = true;
    }
  }
  std::array<cv::Point2f, 4> corners;
  for (int v = 0; v < 4; ++v) {
    corners[v] = contour[vertex_index[v]];
    const cv::Vec4f& l1 = lines[(v + 3) % 4];  // side ending at vertex v
    const cv::Vec4f& l2 = lines[v];            // side starting at vertex v
    if (!ok[(v + 3) % 4] || !ok[v]) continue;
    const float det = l1[0] * l2[1] - l1[1] * l2[0];
    if (std::fabs(det) < 0.2f) continue;  // nearly parallel
    const float dx = l2[2] - l1[2], dy = l2[3] - l1[3];
    const float t = (dx * l2[1] - dy * l2[0]) / det;
    const cv::Point2f p(l1[2] + t * l1[0], l1[3] + t * l1[1]);
    if (cv::norm(p - corners[v]) < 10.0) corners[v] = p;  // a sane refinement only
  }
  return corners;
}

}  // namespace

absl::Status DoorplateDetectorOptions::Validate() const {
  auto bad = [](absl::string_view field, absl::string_view what) {
    return absl::InvalidArgumentError(absl::StrCat("doorplate.", field, " ", what));
  };
  auto range_ok = [](int lo, int hi) { return 0 <= lo && lo <= hi && hi <= 255; };
  if (!range_ok(y_min, y_max)) return bad("y_min/y_max", "must satisfy 0 <= min <= max <= 255");
  if (!range_ok(cr_min, cr_max)) return bad("cr_min/cr_max", "must satisfy 0 <= min <= max <= 255");
  if (!range_ok(cb_min, cb_max)) return bad("cb_min/cb_max", "must satisfy 0 <= min <= max <= 255");
  if (adaptive_block_px < 3 || adaptive_block_px % 2 == 0) {
    return bad("adaptive_block_px", absl::StrCat("must be odd and >= 3, got ", adaptive_block_px));
  }
  if (!std::isfinite(adaptive_c)) return bad("adaptive_c", "must be finite");
  if (close_px < 1 || close_px > 64) return bad("close_px", "must be in [1, 64]");
  if (open_px < 1 || open_px > 64) return bad("open_px", "must be in [1, 64]");
  if (!(approx_epsilon > 0 && approx_epsilon < 0.5))
    return bad("approx_epsilon", "must be in (0, 0.5)");
  if (!(min_aspect > 0)) return bad("min_aspect", "must be > 0");
  if (!(max_aspect >= min_aspect)) return bad("max_aspect", "must be >= min_aspect");
  if (!(min_area_px > 0)) return bad("min_area_px", "must be > 0");
  if (!(max_area_fraction > 0 && max_area_fraction <= 1)) {
    return bad("max_area_fraction", "must be in (0, 1]");
  }
  if (!(duplicate_overlap > 0 && duplicate_overlap <= 1)) {
    return bad("duplicate_overlap", "must be in (0, 1]");
  }
  if (max_frame_side_px < 16) return bad("max_frame_side_px", "must be >= 16");
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<DoorplateDetector>> DoorplateDetector::Create(
    const DoorplateDetectorOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<DoorplateDetector>(new DoorplateDetector(options));
}

absl::StatusOr<std::vector<TextRegion>> DoorplateDetector::Detect(const cv::Mat& bgr_in) const {
  const DoorplateDetectorOptions& o = options_;
  ASSIGN_OR_RETURN(const cv::Mat bgr, PrepareBgr(bgr_in, name(), 16, o.max_frame_side_px));
  cv::Mat ycrcb, grey;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  // Step 1: border colour, adaptive threshold, closing and opening.
  cv::Mat colour, dark, mask;
  cv::inRange(ycrcb, cv::Scalar(o.y_min, o.cr_min, o.cb_min),
              cv::Scalar(o.y_max, o.cr_max, o.cb_max), colour);
  cv::adaptiveThreshold(grey, dark, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV,
                        o.adaptive_block_px, o.adaptive_c);
  cv::bitwise_and(colour, dark, mask);
  if (o.close_px > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.close_px, o.close_px)));
  }
  if (o.open_px > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.open_px, o.open_px)));
  }
  // Step 2: closed contours → polygons; step 3: quadrilateral and aspect.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  const double max_area = o.max_area_fraction * bgr.total();
  std::vector<TextRegion> candidates;
  std::vector<cv::Rect2f> boxes;
  std::vector<float> areas;
  for (const std::vector<cv::Point>& contour : contours) {
    if (contour.size() < 8) continue;
    std::vector<cv::Point> poly;
    cv::approxPolyDP(contour, poly, o.approx_epsilon * cv::arcLength(contour, true), true);
    if (poly.size() != 4 || !cv::isContourConvex(poly)) continue;
    const double area = std::fabs(cv::contourArea(poly));
    if (area < o.min_area_px || area > max_area) continue;
    // approxPolyDP returns contour points; find their indices for refinement.
    std::vector<int> index;
    for (const cv::Point& v : poly) {
      index.push_back(
          static_cast<int>(std::find(contour.begin(), contour.end(), v) - contour.begin()));
    }
    // The vertices follow the contour (from some start), so sorting the
    // indices gives the same cyclic order.
    std::sort(index.begin(), index.end());
    std::array<cv::Point2f, 4> corners;
    if (index.back() < static_cast<int>(contour.size())) {
      corners = RefineCorners(contour, index);
    } else {
      for (int k = 0; k < 4; ++k) corners[k] = poly[k];
    }
    corners = OrderCorners(corners);
    const double width =
        0.5 * (cv::norm(corners[1] - corners[0]) + cv::norm(corners[2] - corners[3]));
    const double height =
        0.5 * (cv::norm(corners[3] - corners[0]) + cv::norm(corners[2] - corners[1]));
    if (height <= 0) continue;
    const double aspect = width / height;
    if (aspect < o.min_aspect || aspect > o.max_aspect) continue;
    const cv::RotatedRect min_rect = cv::minAreaRect(poly);
    TextRegion region;
    region.quad_px = corners;
    region.score =
        static_cast<float>(std::clamp(area / std::max(1.0f, min_rect.size.area()), 0.0, 1.0));
    candidates.push_back(region);
    boxes.push_back(cv::boundingRect(poly));
    areas.push_back(static_cast<float>(area));
  }
  std::vector<TextRegion> regions;
  for (int i : NonMaxSuppression(boxes, areas, o.duplicate_overlap, /*over_smaller=*/true)) {
    regions.push_back(candidates[i]);
  }
  SortReadingOrder(&regions);
  return regions;
}

}  // namespace signmap::ocr
