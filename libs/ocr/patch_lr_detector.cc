#include "libs/ocr/patch_lr_detector.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/ocr/detector_util.h"

namespace signmap::ocr {

absl::Status PatchLrDetectorOptions::Validate() const {
  if (!(threshold <= 0 || threshold < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("patch_lr.threshold must be <= 0 (model's) or in (0, 1), got ", threshold));
  }
  if (!(min_area_fraction >= 0 && min_area_fraction < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("patch_lr.min_area_fraction must be in [0, 1), got ", min_area_fraction));
  }
  if (close_cells < 0 || close_cells > 32) {
    return absl::InvalidArgumentError(
        absl::StrCat("patch_lr.close_cells must be in [0, 32], got ", close_cells));
  }
  if (max_frame_side_px < 16) {
    return absl::InvalidArgumentError(
        absl::StrCat("patch_lr.max_frame_side_px must be >= 16, got ", max_frame_side_px));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<PatchLrDetector>> PatchLrDetector::Create(
    const PatchLrModel& model, const PatchLrDetectorOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  RETURN_IF_ERROR(model.Validate());
  return std::unique_ptr<PatchLrDetector>(new PatchLrDetector(model, options));
}

absl::StatusOr<std::unique_ptr<PatchLrDetector>> PatchLrDetector::CreateFromFile(
    const std::string& weights_path, const PatchLrDetectorOptions& options) {
  ASSIGN_OR_RETURN(const PatchLrModel model,
                   weights_path.empty() ? DefaultPatchLrModel() : LoadPatchLrModel(weights_path));
  return Create(model, options);
}

absl::StatusOr<cv::Mat> PatchLrDetector::ProbabilityMap(const cv::Mat& bgr) const {
  const int min_side = std::max(16, model_.features.window_px);
  ASSIGN_OR_RETURN(const cv::Mat grey,
                   PrepareGrey(bgr, name(), min_side, options_.max_frame_side_px));
  ASSIGN_OR_RETURN(const PatchGrid grid, ComputePatchGrid(grey, model_.features));
  cv::Mat prob(grid.rows, grid.cols, CV_32F);
  for (int r = 0; r < grid.rows; ++r) {
    float* row = prob.ptr<float>(r);
    for (int c = 0; c < grid.cols; ++c) row[c] = model_.Probability(grid.at(c, r));
  }
  return prob;
}

absl::StatusOr<std::vector<TextRegion>> PatchLrDetector::Detect(const cv::Mat& bgr) const {
  ASSIGN_OR_RETURN(const cv::Mat prob, ProbabilityMap(bgr));
  const float threshold = options_.threshold > 0 ? options_.threshold : model_.threshold;
  cv::Mat binary = prob >= threshold;
  if (options_.close_cells > 0) {
    cv::morphologyEx(
        binary, binary, cv::MORPH_CLOSE,
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * options_.close_cells + 1, 1)));
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  const float stride = static_cast<float>(model_.features.stride_px);
  const float half_window = 0.5f * model_.features.window_px;
  const double frame_area = static_cast<double>(bgr.cols) * bgr.rows;
  // Mean probability per component.
  std::vector<double> sum(n, 0.0);
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    const float* p = prob.ptr<float>(r);
    for (int c = 0; c < labels.cols; ++c) sum[l[c]] += p[c];
  }
  std::vector<TextRegion> regions;
  for (int i = 1; i < n; ++i) {
    const int c0 = stats.at<int>(i, cv::CC_STAT_LEFT), r0 = stats.at<int>(i, cv::CC_STAT_TOP);
    const int nc = stats.at<int>(i, cv::CC_STAT_WIDTH), nr = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    // Cell c covers [c·s + w/2 - s/2, c·s + w/2 + s/2) in pixels.
    const float x0 = std::max(0.0f, c0 * stride + half_window - 0.5f * stride);
    const float y0 = std::max(0.0f, r0 * stride + half_window - 0.5f * stride);
    const float x1 =
        std::min<float>(bgr.cols, (c0 + nc - 1) * stride + half_window + 0.5f * stride);
    const float y1 =
        std::min<float>(bgr.rows, (r0 + nr - 1) * stride + half_window + 0.5f * stride);
    const cv::Rect2f box(x0, y0, x1 - x0, y1 - y0);
    if (box.area() < options_.min_area_fraction * frame_area) continue;
    if (options_.reject_taller_than_wide && box.height > box.width) continue;
    TextRegion region;
    region.quad_px = RectToQuad(box);
    region.score = static_cast<float>(
        std::clamp(sum[i] / std::max(1, stats.at<int>(i, cv::CC_STAT_AREA)), 0.0, 1.0));
    regions.push_back(region);
  }
  SortReadingOrder(&regions);
  return regions;
}

}  // namespace signmap::ocr
