#include "libs/ocr/patch_features.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"

namespace signmap::ocr {

const std::array<const char*, kNumPatchFeatures>& PatchFeatureNames() {
  static const std::array<const char*, kNumPatchFeatures> kNames = {
      "variance_max",    "variance_min", "variance_mean",  "edge_max",
      "edge_min",        "edge_mean",    "horizontal_max", "horizontal_min",
      "horizontal_mean", "vertical_max", "vertical_min",   "vertical_mean"};
  return kNames;
}

absl::Status PatchFeatureOptions::Validate() const {
  auto bad = [](absl::string_view field, auto value, absl::string_view range) {
    return absl::InvalidArgumentError(
        absl::StrCat("patch_features.", field, " must be ", range, ", got ", value));
  };
  if (window_px < 2 || window_px > 256) return bad("window_px", window_px, "in [2, 256]");
  if (stride_px < 1 || stride_px > 256) return bad("stride_px", stride_px, "in [1, 256]");
  if (disk_radius_px < 1 || disk_radius_px > 64) {
    return bad("disk_radius_px", disk_radius_px, "in [1, 64]");
  }
  if (!(canny_low >= 0) || !std::isfinite(canny_low)) return bad("canny_low", canny_low, ">= 0");
  if (!(canny_high >= canny_low) || !std::isfinite(canny_high)) {
    return bad("canny_high", canny_high, ">= canny_low");
  }
  if (max_edge_length_px < 1) return bad("max_edge_length_px", max_edge_length_px, ">= 1");
  return absl::OkStatus();
}

absl::Status PatchSamplingOptions::Validate() const {
  if (!(min_text_coverage > 0 && min_text_coverage <= 1)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "patch_sampling.min_text_coverage must be in (0, 1], got ", min_text_coverage));
  }
  if (max_text_per_image < 0 || max_background_per_image < 0) {
    return absl::InvalidArgumentError("patch_sampling.max_*_per_image must be >= 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<PatchFeatureMaps> ComputePatchFeatureMaps(const cv::Mat& grey,
                                                         const PatchFeatureOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  if (grey.empty() || grey.type() != CV_8UC1 || grey.dims != 2) {
    return absl::InvalidArgumentError("image: patch features need a non-empty CV_8UC1 frame");
  }
  if (grey.cols < options.window_px || grey.rows < options.window_px) {
    return absl::InvalidArgumentError(absl::StrCat("image: ", grey.cols, "x", grey.rows,
                                                   " px is smaller than one ", options.window_px,
                                                   " px feature window"));
  }
  const int r = options.disk_radius_px;
  cv::Mat disk;
  cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1))
      .convertTo(disk, CV_32F);
  disk /= cv::sum(disk)[0];

  cv::Mat image;
  grey.convertTo(image, CV_32F, 1.0 / 255.0);
  PatchFeatureMaps maps;
  cv::Mat smooth;
  cv::filter2D(image, smooth, CV_32F, disk, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
  cv::Mat residual = image - smooth;
  cv::filter2D(residual.mul(residual), maps.variance, CV_32F, disk, cv::Point(-1, -1), 0,
               cv::BORDER_REFLECT_101);

  cv::Mat dx, dy, magnitude;
  cv::Sobel(image, dx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REFLECT_101);
  cv::Sobel(image, dy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REFLECT_101);
  cv::magnitude(dx, dy, magnitude);
  cv::filter2D(magnitude, maps.edge_strength, CV_32F, disk, cv::Point(-1, -1), 0,
               cv::BORDER_REFLECT_101);

  // Short Canny edges, split by orientation.
  cv::Mat edges;
  cv::Canny(grey, edges, options.canny_low, options.canny_high, 3, false);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(edges, labels, stats, centroids, 8, CV_32S);
  std::vector<uint8_t> is_short(n, 0);
  for (int i = 1; i < n; ++i) {
    is_short[i] = std::max(stats.at<int>(i, cv::CC_STAT_WIDTH),
                           stats.at<int>(i, cv::CC_STAT_HEIGHT)) <= options.max_edge_length_px;
  }
  maps.horizontal_edges = cv::Mat::zeros(grey.size(), CV_32F);
  maps.vertical_edges = cv::Mat::zeros(grey.size(), CV_32F);
  for (int y = 0; y < grey.rows; ++y) {
    const int* label = labels.ptr<int>(y);
    const float* gx = dx.ptr<float>(y);
    const float* gy = dy.ptr<float>(y);
    float* h = maps.horizontal_edges.ptr<float>(y);
    float* v = maps.vertical_edges.ptr<float>(y);
    for (int x = 0; x < grey.cols; ++x) {
      if (label[x] == 0 || !is_short[label[x]]) continue;
      const float ax = std::fabs(gx[x]), ay = std::fabs(gy[x]);
      if (ay >= ax) {
        h[x] = ay;
      } else {
        v[x] = ax;
      }
    }
  }
  return maps;
}

PatchFeatureVector WindowFeatures(const PatchFeatureMaps& maps, cv::Point top_left, int window_px) {
  PatchFeatureVector f{};
  const cv::Mat* planes[4] = {&maps.variance, &maps.edge_strength, &maps.horizontal_edges,
                              &maps.vertical_edges};
  const float inv_n = 1.0f / (window_px * window_px);
  for (int m = 0; m < 4; ++m) {
    float mx = -INFINITY, mn = INFINITY;
    double sum = 0;
    for (int y = top_left.y; y < top_left.y + window_px; ++y) {
      const float* row = planes[m]->ptr<float>(y);
      for (int x = top_left.x; x < top_left.x + window_px; ++x) {
        mx = std::max(mx, row[x]);
        mn = std::min(mn, row[x]);
        sum += row[x];
      }
    }
    f[3 * m] = mx;
    f[3 * m + 1] = mn;
    f[3 * m + 2] = static_cast<float>(sum) * inv_n;
  }
  return f;
}

absl::StatusOr<PatchGrid> ComputePatchGrid(const cv::Mat& grey,
                                           const PatchFeatureOptions& options) {
  ASSIGN_OR_RETURN(const PatchFeatureMaps maps, ComputePatchFeatureMaps(grey, options));
  PatchGrid grid;
  grid.stride_px = options.stride_px;
  grid.window_px = options.window_px;
  grid.cols = (grey.cols - options.window_px) / options.stride_px + 1;
  grid.rows = (grey.rows - options.window_px) / options.stride_px + 1;
  grid.features.resize(static_cast<size_t>(grid.cols) * grid.rows);
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      grid.features[r * grid.cols + c] = WindowFeatures(
          maps, cv::Point(c * options.stride_px, r * options.stride_px), options.window_px);
    }
  }
  return grid;
}

absl::StatusOr<std::vector<PatchSample>> ExtractPatchSamples(
    const cv::Mat& grey, const std::vector<std::array<cv::Point2f, 4>>& text_quads,
    const PatchFeatureOptions& features, const PatchSamplingOptions& sampling) {
  RETURN_IF_ERROR(sampling.Validate());
  ASSIGN_OR_RETURN(const PatchGrid grid, ComputePatchGrid(grey, features));
  // Text mask → integral image → coverage of each window.
  cv::Mat mask = cv::Mat::zeros(grey.size(), CV_8U);
  for (const auto& quad : text_quads) {
    std::vector<cv::Point> poly;
    for (const cv::Point2f& p : quad) poly.emplace_back(cvRound(p.x), cvRound(p.y));
    cv::fillConvexPoly(mask, poly, cv::Scalar(1));
  }
  cv::Mat integral;
  cv::integral(mask, integral, CV_32S);
  const int w = grid.window_px;
  const float area = static_cast<float>(w * w);
  std::vector<PatchSample> text, background;
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const int x = c * grid.stride_px, y = r * grid.stride_px;
      const int inside = integral.at<int>(y + w, x + w) - integral.at<int>(y, x + w) -
                         integral.at<int>(y + w, x) + integral.at<int>(y, x);
      const float coverage = inside / area;
      if (coverage >= sampling.min_text_coverage) {
        text.push_back({grid.at(c, r), true});
      } else if (inside == 0) {
        background.push_back({grid.at(c, r), false});
      }
    }
  }
  cv::RNG rng(sampling.seed);
  auto subsample = [&rng](std::vector<PatchSample>& v, int max_count) {
    if (max_count == 0 || static_cast<int>(v.size()) <= max_count) return;
    for (int i = 0; i < max_count; ++i) {  // partial Fisher-Yates
      std::swap(v[i], v[i + rng.uniform(0, static_cast<int>(v.size()) - i)]);
    }
    v.resize(max_count);
  };
  subsample(text, sampling.max_text_per_image);
  subsample(background, sampling.max_background_per_image);
  text.insert(text.end(), background.begin(), background.end());
  return text;
}

}  // namespace signmap::ocr
