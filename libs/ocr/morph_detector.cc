#include "libs/ocr/morph_detector.h"

#include <algorithm>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/ocr/detector_util.h"

namespace signmap::ocr {

absl::Status MorphDetectorOptions::Validate() const {
  auto bad = [](absl::string_view field, auto value, absl::string_view range) {
    return absl::InvalidArgumentError(
        absl::StrCat("morph.", field, " must be ", range, ", got ", value));
  };
  if (close_width_px < 1) return bad("close_width_px", close_width_px, ">= 1");
  if (close_height_px < 1) return bad("close_height_px", close_height_px, ">= 1");
  if (min_height_px < 1) return bad("min_height_px", min_height_px, ">= 1");
  if (min_area_px < 1) return bad("min_area_px", min_area_px, ">= 1");
  if (!(min_aspect > 0)) return bad("min_aspect", min_aspect, "> 0");
  if (!(min_fill >= 0 && min_fill <= 1)) return bad("min_fill", min_fill, "in [0, 1]");
  if (!(max_area_fraction > 0 && max_area_fraction <= 1)) {
    return bad("max_area_fraction", max_area_fraction, "in (0, 1]");
  }
  if (max_frame_side_px < 16) return bad("max_frame_side_px", max_frame_side_px, ">= 16");
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<MorphDetector>> MorphDetector::Create(
    const MorphDetectorOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<MorphDetector>(new MorphDetector(options));
}

absl::StatusOr<std::vector<TextRegion>> MorphDetector::Detect(const cv::Mat& bgr) const {
  ASSIGN_OR_RETURN(const cv::Mat grey, PrepareGrey(bgr, name(), 16, options_.max_frame_side_px));
  cv::Mat gradient;
  if (options_.gradient == MorphDetectorOptions::Gradient::kMorphological) {
    cv::morphologyEx(grey, gradient, cv::MORPH_GRADIENT,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  } else {
    cv::Mat dx;
    cv::Sobel(grey, dx, CV_16S, 1, 0, 3);
    cv::convertScaleAbs(dx, gradient);
  }
  cv::Mat binary;
  cv::threshold(gradient, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  cv::Mat closed;
  cv::morphologyEx(binary, closed, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(options_.close_width_px,
                                                                      options_.close_height_px)));
  // Outer boundaries of all blobs, also those inside holes of others: with
  // RETR_EXTERNAL a plate's border ring would hide the text inside it.
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(closed, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);

  const double max_area = options_.max_area_fraction * grey.total();
  std::vector<TextRegion> regions;
  for (size_t c = 0; c < contours.size(); ++c) {
    if (hierarchy[c][3] >= 0) continue;  // a hole
    const std::vector<cv::Point>& contour = contours[c];
    const cv::RotatedRect rect = cv::minAreaRect(contour);
    const float w = std::max(rect.size.width, rect.size.height);
    const float h = std::min(rect.size.width, rect.size.height);
    if (h < options_.min_height_px || w * h < options_.min_area_px || w * h > max_area) continue;
    if (w / h < options_.min_aspect) continue;
    // Fill ratio: gradient pixels inside the contour over its area (measured
    // on the un-closed binary image so closing does not inflate it).
    const cv::Rect box = cv::boundingRect(contour) & cv::Rect(0, 0, grey.cols, grey.rows);
    if (box.empty()) continue;
    cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
    std::vector<std::vector<cv::Point>> shifted(1);
    for (const cv::Point& p : contour) shifted[0].push_back(p - box.tl());
    cv::fillPoly(mask, shifted, cv::Scalar(255));
    const int inside = cv::countNonZero(mask);
    if (inside == 0) continue;
    cv::Mat on;
    cv::bitwise_and(binary(box), mask, on);
    const float fill = static_cast<float>(cv::countNonZero(on)) / inside;
    if (fill < options_.min_fill) continue;
    TextRegion region;
    region.quad_px = RotatedRectToQuad(rect);
    region.score = std::clamp(fill, 0.0f, 1.0f);
    regions.push_back(region);
  }
  SortReadingOrder(&regions);
  return regions;
}

}  // namespace signmap::ocr
