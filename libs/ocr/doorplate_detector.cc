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

absl::Status PlateInkOptions::Validate() const {
  auto bad = [](absl::string_view field, absl::string_view what) {
    return absl::InvalidArgumentError(absl::StrCat("plate_ink.", field, " ", what));
  };
  if (canonical_width_px < 32 || canonical_width_px > 1024) {
    return bad("canonical_width_px", "must be in [32, 1024]");
  }
  if (!(border_margin >= 0.0f && border_margin <= 0.3f)) return bad("border_margin", "must be in [0, 0.3]");
  if (!(min_contrast > 0.0)) return bad("min_contrast", "must be > 0");
  if (!(min_ink_delta >= 0.0) || !std::isfinite(min_ink_delta)) {
    return bad("min_ink_delta", "must be >= 0");
  }
  if (!(ink_delta_ratio > 0.0 && ink_delta_ratio < 1.0)) return bad("ink_delta_ratio", "must be in (0, 1)");
  if (!(row_ink_fraction > 0.0f && row_ink_fraction < 1.0f)) {
    return bad("row_ink_fraction", "must be in (0, 1)");
  }
  if (!(min_band_height >= 0.0f && min_band_height <= max_band_height && max_band_height <= 1.0f)) {
    return bad("min_band_height/max_band_height", "must satisfy 0 <= min <= max <= 1");
  }
  if (!(min_band_width >= 0.0f && min_band_width <= 1.0f)) return bad("min_band_width", "must be in [0, 1]");
  if (!(min_column_coverage >= 0.0f && min_column_coverage <= 1.0f)) {
    return bad("min_column_coverage", "must be in [0, 1]");
  }
  if (!(pad_ratio >= 0.0f && pad_ratio <= 1.0f)) return bad("pad_ratio", "must be in [0, 1]");
  if (max_lines <= 0) return bad("max_lines", "must be > 0");
  if (!(row_peak_fraction >= 0.0f && row_peak_fraction < 1.0f)) {
    return bad("row_peak_fraction", "must be in [0, 1)");
  }
  return absl::OkStatus();
}

absl::Status LightPlateOptions::Validate() const {
  auto bad = [](absl::string_view field, absl::string_view what) {
    return absl::InvalidArgumentError(absl::StrCat("light_plate.", field, " ", what));
  };
  if (background_block_px < 3 || background_block_px % 2 == 0) {
    return bad("background_block_px", "must be odd and >= 3");
  }
  if (!(min_contrast > 0.0) || !std::isfinite(min_contrast)) return bad("min_contrast", "must be > 0");
  if (bridge_px < 1 || bridge_px > 64) return bad("bridge_px", "must be in [1, 64]");
  if (spur_px < 1 || spur_px > 64) return bad("spur_px", "must be in [1, 64]");
  if (!(trim_fraction >= 0.0f && trim_fraction < 1.0f)) {
    return bad("trim_fraction", "must be in [0, 1)");
  }
  if (!(max_chroma >= 0.0 && max_chroma <= 255.0)) return bad("max_chroma", "must be in [0, 255]");
  if (!(min_area_px > 0.0 && max_area_px >= min_area_px)) {
    return bad("min_area_px/max_area_px", "must satisfy 0 < min <= max");
  }
  if (!(min_aspect > 0.0 && max_aspect >= min_aspect)) {
    return bad("min_aspect/max_aspect", "must satisfy 0 < min <= max");
  }
  if (!(min_rectangularity > 0.0 && min_rectangularity <= 1.0)) {
    return bad("min_rectangularity", "must be in (0, 1]");
  }
  return ink.Validate();
}

namespace {

// The grey level below which `fraction` of the pixels of `grey` lie.
int Percentile(const cv::Mat& grey, double fraction) {
  int hist[256] = {0};
  for (int y = 0; y < grey.rows; ++y) {
    const uchar* row = grey.ptr<uchar>(y);
    for (int x = 0; x < grey.cols; ++x) ++hist[row[x]];
  }
  const double target = fraction * static_cast<double>(grey.total());
  double sum = 0;
  for (int v = 0; v < 256; ++v) {
    sum += hist[v];
    if (sum >= target) return v;
  }
  return 255;
}

}  // namespace

absl::StatusOr<std::vector<TextRegion>> PlateInkLines(const cv::Mat& grey,
                                                      const std::array<cv::Point2f, 4>& plate,
                                                      const PlateInkOptions& o) {
  RETURN_IF_ERROR(o.Validate());
  if (grey.empty() || grey.type() != CV_8UC1 || grey.dims != 2) {
    return absl::InvalidArgumentError("PlateInkLines: grey must be a non-empty CV_8UC1 image");
  }
  for (const cv::Point2f& p : plate) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::fabs(p.x) > 1e6f ||
        std::fabs(p.y) > 1e6f) {
      return absl::InvalidArgumentError("PlateInkLines: plate has a non-finite corner");
    }
  }
  std::vector<TextRegion> lines;
  const double w = 0.5 * (cv::norm(plate[1] - plate[0]) + cv::norm(plate[2] - plate[3]));
  const double h = 0.5 * (cv::norm(plate[3] - plate[0]) + cv::norm(plate[2] - plate[1]));
  if (w < 12.0 || h < 8.0) return lines;  // too small to hold a readable line
  // Warp the plate to a canonical rectangle (cw x ch px).
  const int cw = o.canonical_width_px;
  const int ch = std::clamp(static_cast<int>(std::lround(cw * h / w)), 16, 4 * cw);
  const cv::Point2f dst[4] = {{0, 0}, {static_cast<float>(cw), 0},
                              {static_cast<float>(cw), static_cast<float>(ch)},
                              {0, static_cast<float>(ch)}};
  const cv::Mat homography = cv::getPerspectiveTransform(plate.data(), dst);
  cv::Mat canon;
  cv::warpPerspective(grey, canon, homography, cv::Size(cw, ch), cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  const int mx = static_cast<int>(std::lround(o.border_margin * cw));
  const int my = static_cast<int>(std::lround(o.border_margin * ch));
  const cv::Rect interior_rect(mx, my, cw - 2 * mx, ch - 2 * my);
  if (interior_rect.width < 8 || interior_rect.height < 8) return lines;
  const cv::Mat interior = canon(interior_rect);
  const int background = Percentile(interior, 0.8);
  const int darkest = Percentile(interior, 0.03);
  const double contrast = background - darkest;
  if (contrast < o.min_contrast) return lines;
  const double delta = std::max(o.min_ink_delta, o.ink_delta_ratio * contrast);
  const cv::Mat ink = interior < (background - delta);  // 0 / 255
  cv::Mat row_fraction;
  cv::reduce(ink, row_fraction, 1, cv::REDUCE_AVG, CV_32F);  // [0, 255] per row
  const int rows = interior.rows, cols = interior.cols;
  // Dense bands of rows (gaps of one row are bridged).
  std::vector<std::pair<int, int>> bands;  // [first, last] rows
  double peak = 0;
  cv::minMaxLoc(row_fraction, nullptr, &peak);
  const float row_threshold = std::max<float>(255.0f * o.row_ink_fraction,
                                              o.row_peak_fraction * static_cast<float>(peak));
  for (int y = 0; y < rows; ++y) {
    if (row_fraction.at<float>(y) < row_threshold) continue;
    if (!bands.empty() && y - bands.back().second <= 1) {
      bands.back().second = y;
    } else {
      bands.push_back({y, y});
    }
  }
  const cv::Mat inverse = homography.inv();
  for (const auto& [r0, r1] : bands) {
    if (static_cast<int>(lines.size()) >= o.max_lines) break;
    const int band_h = r1 - r0 + 1;
    if (band_h < o.min_band_height * rows || band_h > o.max_band_height * rows) continue;
    cv::Mat columns;
    cv::reduce(ink.rowRange(r0, r1 + 1), columns, 0, cv::REDUCE_MAX, -1);  // CV_8U
    int c0 = -1, c1 = -1, inked = 0;
    for (int x = 0; x < cols; ++x) {
      if (columns.at<uchar>(x) == 0) continue;
      if (c0 < 0) c0 = x;
      c1 = x;
      ++inked;
    }
    if (c0 < 0) continue;
    const int band_w = c1 - c0 + 1;
    if (band_w < o.min_band_width * cols) continue;
    if (inked < o.min_column_coverage * band_w) continue;
    const float pad = o.pad_ratio * band_h;
    const float x0 = std::max(0.0f, mx + c0 - pad), x1 = std::min<float>(cw, mx + c1 + 1 + pad);
    const float y0 = std::max(0.0f, my + r0 - pad), y1 = std::min<float>(ch, my + r1 + 1 + pad);
    std::vector<cv::Point2f> box = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, mapped;
    cv::perspectiveTransform(box, mapped, inverse);
    TextRegion line;
    for (int k = 0; k < 4; ++k) line.quad_px[k] = mapped[k];
    line.score = static_cast<float>(cv::mean(row_fraction.rowRange(r0, r1 + 1))[0] / 255.0);
    lines.push_back(line);
  }
  return lines;
}

double QuadChroma(const cv::Mat& bgr, const std::array<cv::Point2f, 4>& quad) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return 0.0;
  for (const cv::Point2f& p : quad) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return 0.0;
  }
  const cv::Rect box =
      cv::boundingRect(std::vector<cv::Point2f>(quad.begin(), quad.end())) &
      cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (box.empty()) return 0.0;
  cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
  std::vector<cv::Point> poly;
  for (const cv::Point2f& p : quad) poly.emplace_back(cvRound(p.x) - box.x, cvRound(p.y) - box.y);
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  cv::Mat ycrcb;
  cv::cvtColor(bgr(box), ycrcb, cv::COLOR_BGR2YCrCb);
  ycrcb.convertTo(ycrcb, CV_32F);
  cv::Mat channels[3], chroma;
  cv::split(ycrcb, channels);
  cv::magnitude(channels[1] - 128.0f, channels[2] - 128.0f, chroma);
  return cv::countNonZero(mask) > 0 ? cv::mean(chroma, mask)[0] : 0.0;
}

namespace {

// The blob of `contour` without its protrusions above and below: rows at
// its top and bottom end that hold less than `fraction` of its widest row
// are cut off; the outer contour of the largest remaining part. Empty when
// nothing is left.
std::vector<cv::Point> TrimProtrusions(const std::vector<cv::Point>& contour, float fraction) {
  const cv::Rect box = cv::boundingRect(contour);
  cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
  cv::drawContours(mask, std::vector<std::vector<cv::Point>>{contour}, 0, cv::Scalar(255),
                   cv::FILLED, cv::LINE_8, cv::noArray(), 0, -box.tl());
  cv::Mat rows;
  cv::reduce(mask, rows, 1, cv::REDUCE_SUM, CV_32S);  // 255 x pixels per row
  double row_max = 0;
  cv::minMaxLoc(rows, nullptr, &row_max);
  int y0 = 0, y1 = mask.rows - 1;
  while (y0 < y1 && rows.at<int>(y0) < fraction * row_max) ++y0;
  while (y1 > y0 && rows.at<int>(y1) < fraction * row_max) --y1;
  const cv::Mat kept = mask.rowRange(y0, y1 + 1).clone();
  std::vector<std::vector<cv::Point>> parts;
  cv::findContours(kept, parts, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  std::vector<cv::Point> best;
  double best_area = 0;
  for (std::vector<cv::Point>& part : parts) {
    const double a = cv::contourArea(part);
    if (a <= best_area) continue;
    best_area = a;
    best = std::move(part);
  }
  for (cv::Point& p : best) p += box.tl() + cv::Point(0, y0);
  return best;
}

}  // namespace

absl::StatusOr<std::vector<TextRegion>> FindLightPlates(const cv::Mat& image,
                                                        const LightPlateOptions& o) {
  RETURN_IF_ERROR(o.Validate());
  ASSIGN_OR_RETURN(const cv::Mat grey, PrepareGrey(image, "light_plate", 16, 8192));
  // Chroma per pixel (OpenCV 8-bit YCrCb, neutral at 128) when the frame
  // has colour; a grey frame has none.
  cv::Mat chroma;
  if (o.max_chroma < 255.0 && image.channels() >= 3) {
    ASSIGN_OR_RETURN(const cv::Mat bgr, PrepareBgr(image, "light_plate", 16, 8192));
    cv::Mat ycrcb, cr_cb[3];
    cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
    ycrcb.convertTo(ycrcb, CV_32F);
    cv::split(ycrcb, cr_cb);
    cv::magnitude(cr_cb[1] - 128.0f, cr_cb[2] - 128.0f, chroma);
  }
  cv::Mat background, diff;
  cv::blur(grey, background, cv::Size(o.background_block_px, o.background_block_px),
           cv::Point(-1, -1), cv::BORDER_REPLICATE);
  cv::subtract(grey, background, diff, cv::noArray(), CV_16S);
  cv::Mat light = diff > o.min_contrast;  // 0 / 255
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::morphologyEx(light, light, cv::MORPH_OPEN, k3);
  cv::morphologyEx(light, light, cv::MORPH_CLOSE, k3);
  if (o.bridge_px > 1) {
    // Rejoin the light strips above and below a line of text that blur has
    // spread over the plate's whole width.
    cv::morphologyEx(light, light, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, o.bridge_px)));
  }
  if (o.spur_px > 1) {
    cv::morphologyEx(light, light, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.spur_px, 1)));
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(light, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  std::vector<TextRegion> plates;
  for (std::vector<cv::Point> contour : contours) {
    double area = cv::contourArea(contour);
    if (area < o.min_area_px || area > o.max_area_px) continue;
    cv::RotatedRect rect = cv::minAreaRect(contour);
    double rectangularity = area / std::max(1.0f, rect.size.area());
    if (rectangularity < o.min_rectangularity && o.trim_fraction > 0.0f) {
      // Protrusions wider than spur_px (light wall reaching through gaps
      // in a blurred border): cut them off, then judge the blob again.
      std::vector<cv::Point> trimmed = TrimProtrusions(contour, o.trim_fraction);
      if (trimmed.size() >= 4) {
        contour = std::move(trimmed);
        area = cv::contourArea(contour);
        if (area < o.min_area_px) continue;
        rect = cv::minAreaRect(contour);
        rectangularity = area / std::max(1.0f, rect.size.area());
      }
    }
    const std::array<cv::Point2f, 4> quad = RotatedRectToQuad(rect);
    const double w = cv::norm(quad[1] - quad[0]);
    const double h = cv::norm(quad[3] - quad[0]);
    if (h <= 0 || w / h < o.min_aspect || w / h > o.max_aspect) continue;
    if (rectangularity < o.min_rectangularity) continue;
    if (!chroma.empty()) {
      // Mean chroma of the blob's light pixels (text and border excluded).
      const cv::Rect box = cv::boundingRect(contour);
      cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
      cv::drawContours(mask, std::vector<std::vector<cv::Point>>{contour}, 0, cv::Scalar(255),
                       cv::FILLED, cv::LINE_8, cv::noArray(), 0, -box.tl());
      mask &= light(box);
      if (cv::mean(chroma(box), mask)[0] > o.max_chroma) continue;
    }
    ASSIGN_OR_RETURN(const std::vector<TextRegion> ink, PlateInkLines(grey, quad, o.ink));
    if (ink.empty()) continue;
    TextRegion plate;
    plate.quad_px = quad;
    plate.score = static_cast<float>(std::min(1.0, rectangularity));
    plates.push_back(plate);
  }
  SortReadingOrder(&plates);
  return plates;
}

}  // namespace signmap::ocr
