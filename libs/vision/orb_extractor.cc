#include "libs/vision/orb_extractor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace signmap::vision {
namespace {

constexpr int kPatchSize = 31;
constexpr int kHalfPatch = kPatchSize / 2;  // 15: radius of the orientation patch
// Distance [px, on each level] kept from the level border. cv::ORB pads its
// levels by edgeThreshold and samples the rotated 31-px pattern up to ~15·√2
// px from the centre; 19 (ORB-SLAM's EDGE_THRESHOLD) keeps every sample
// inside the padded level image.
constexpr int kEdge = 19;

absl::Status OutOfRange(const char* field, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat("OrbExtractorOptions.", field, ": ", why));
}

// Half-widths of the circular patch per row: u in [-umax[|v|], umax[|v|]]
// (the construction of cv::ORB / ORB-SLAM, symmetric in u and v).
std::vector<int> CircleHalfWidths() {
  std::vector<int> umax(kHalfPatch + 1);
  const int vmax = static_cast<int>(std::floor(kHalfPatch * std::sqrt(2.0) / 2 + 1));
  const int vmin = static_cast<int>(std::ceil(kHalfPatch * std::sqrt(2.0) / 2));
  const double hp2 = kHalfPatch * kHalfPatch;
  for (int v = 0; v <= vmax; ++v) umax[v] = static_cast<int>(std::round(std::sqrt(hp2 - v * v)));
  for (int v = kHalfPatch, v0 = 0; v >= vmin; --v) {
    while (umax[v0] == umax[v0 + 1]) ++v0;
    umax[v] = v0;
    ++v0;
  }
  return umax;
}

// Orientation by the intensity centroid (paper 000 eqs 17–20): the moments
// m_pq = Σ x^p y^q I(x, y) over the circular patch give the centroid
// C = (m10/m00, m01/m00) and θ = atan2(m01, m10). Returns degrees [0, 360).
float IntensityCentroidAngle(const cv::Mat& level, cv::Point2f pt, const std::vector<int>& umax) {
  const int cx = cvRound(pt.x), cy = cvRound(pt.y);
  const int step = static_cast<int>(level.step1());
  const uchar* center = level.ptr<uchar>(cy, cx);
  int m01 = 0, m10 = 0;
  for (int u = -kHalfPatch; u <= kHalfPatch; ++u) m10 += u * center[u];
  for (int v = 1; v <= kHalfPatch; ++v) {
    int v_sum = 0;
    const int d = umax[v];
    for (int u = -d; u <= d; ++u) {
      const int plus = center[u + v * step], minus = center[u - v * step];
      v_sum += plus - minus;
      m10 += u * (plus + minus);
    }
    m01 += v * v_sum;
  }
  return cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
}

// Keypoints wanted per level: a geometric series with ratio 1/scale (the
// number of points scales with the level's side, as in cv::ORB / ORB-SLAM);
// the last level gets the remainder.
std::vector<int> FeaturesPerLevel(const OrbExtractorOptions& o) {
  std::vector<int> n(o.num_levels, 0);
  const double factor = 1.0 / o.scale_factor;
  double desired = o.num_features * (1 - factor) / (1 - std::pow(factor, o.num_levels));
  if (o.num_levels == 1) desired = o.num_features;
  int sum = 0;
  for (int l = 0; l + 1 < o.num_levels; ++l) {
    n[l] = static_cast<int>(std::round(desired));
    sum += n[l];
    desired *= factor;
  }
  n[o.num_levels - 1] = std::max(o.num_features - sum, 0);
  return n;
}

// FAST corners of one level, spread over the grid: within each cell corners
// are ranked by FAST score; the quota is filled by rank (every cell's best,
// then every cell's second best, ...), ties in rank broken by score.
// fallback_threshold in (0, threshold): a cell without a corner at
// `threshold` is searched again at it (ORB-SLAM's minThFAST); *fallback
// counts the corners so found that are in the output.
std::vector<cv::KeyPoint> DetectOnLevel(const cv::Mat& level, int threshold,
                                        int fallback_threshold, int quota, int cell_size,
                                        int* fallback) {
  std::vector<cv::KeyPoint> out;
  if (quota <= 0 || level.cols <= 2 * kEdge + 6 || level.rows <= 2 * kEdge + 6) return out;
  const cv::Rect roi(kEdge, kEdge, level.cols - 2 * kEdge, level.rows - 2 * kEdge);
  std::vector<cv::KeyPoint> corners;
  cv::FAST(level(roi), corners, threshold, /*nonmaxSuppression=*/true,
           cv::FastFeatureDetector::TYPE_9_16);
  const int cells_x = (roi.width + cell_size - 1) / cell_size;
  const int cells_y = (roi.height + cell_size - 1) / cell_size;
  std::vector<std::vector<int>> cells(cells_x * cells_y);
  for (int i = 0; i < static_cast<int>(corners.size()); ++i) {
    const int c = static_cast<int>(corners[i].pt.x) / cell_size +
                  cells_x * (static_cast<int>(corners[i].pt.y) / cell_size);
    cells[c].push_back(i);
  }
  const int first_fallback = static_cast<int>(corners.size());
  if (fallback_threshold > 0 && fallback_threshold < threshold) {
    // FAST needs 3 px of ring around a candidate: the window is the cell grown
    // by 3 px (the level keeps kEdge px beyond the ROI), so the corners found
    // inside the cell are exactly the cell's.
    constexpr int kRing = 3;
    std::vector<cv::KeyPoint> found;
    for (int cy = 0; cy < cells_y; ++cy) {
      for (int cx = 0; cx < cells_x; ++cx) {
        std::vector<int>& cell = cells[cx + cells_x * cy];
        if (!cell.empty()) continue;
        const cv::Rect in_roi(cx * cell_size, cy * cell_size,
                              std::min(cell_size, roi.width - cx * cell_size),
                              std::min(cell_size, roi.height - cy * cell_size));
        const cv::Rect window(roi.x + in_roi.x - kRing, roi.y + in_roi.y - kRing,
                              in_roi.width + 2 * kRing, in_roi.height + 2 * kRing);
        found.clear();
        cv::FAST(level(window), found, fallback_threshold, /*nonmaxSuppression=*/true,
                 cv::FastFeatureDetector::TYPE_9_16);
        for (cv::KeyPoint kp : found) {
          kp.pt += cv::Point2f(window.x - roi.x, window.y - roi.y);  // ROI coordinates
          if (!in_roi.contains(cv::Point(static_cast<int>(kp.pt.x), static_cast<int>(kp.pt.y))))
            continue;
          cell.push_back(static_cast<int>(corners.size()));
          corners.push_back(kp);
        }
      }
    }
  }
  if (corners.empty()) return out;
  struct Ranked {
    int rank;
    float response;
    int index;
  };
  std::vector<Ranked> ranked;
  ranked.reserve(corners.size());
  for (std::vector<int>& cell : cells) {
    std::sort(cell.begin(), cell.end(),
              [&](int a, int b) { return corners[a].response > corners[b].response; });
    for (int r = 0; r < static_cast<int>(cell.size()); ++r)
      ranked.push_back({r, corners[cell[r]].response, cell[r]});
  }
  const size_t n = std::min<size_t>(quota, ranked.size());
  std::partial_sort(ranked.begin(), ranked.begin() + n, ranked.end(),
                    [](const Ranked& a, const Ranked& b) {
                      return a.rank != b.rank ? a.rank < b.rank : a.response > b.response;
                    });
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (ranked[i].index >= first_fallback) ++*fallback;
    cv::KeyPoint kp = corners[ranked[i].index];
    kp.pt += cv::Point2f(kEdge, kEdge);
    out.push_back(kp);
  }
  return out;
}

class GridOrbExtractor final : public OrbExtractor {
 public:
  explicit GridOrbExtractor(const OrbExtractorOptions& options)
      : options_(options), per_level_(FeaturesPerLevel(options)), umax_(CircleHalfWidths()) {}

  absl::StatusOr<OrbFeatures> Extract(const cv::Mat& image) const override {
    if (image.empty()) return absl::InvalidArgumentError("Extract: empty image");
    if (image.type() != CV_8UC1 && image.type() != CV_8UC3)
      return absl::InvalidArgumentError(
          absl::StrCat("Extract: image type must be CV_8UC1 or CV_8UC3, got ", image.type()));
    if (image.cols < 64 || image.rows < 64)
      return absl::InvalidArgumentError(
          absl::StrCat("Extract: image ", image.cols, "x", image.rows, " is smaller than 64x64"));
    cv::Mat grey;
    if (image.channels() == 3) {
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    } else {
      grey = image;
    }

    OrbFeatures f;
    f.image_variance = GreyVariance(grey);
    f.fast_threshold = options_.threshold_mode == FastThresholdMode::kFixed
                           ? options_.fixed_threshold
                           : AdaptiveFastThreshold(f.image_variance, options_);
    if (options_.fallback_ratio > 0.0) {
      const int fallback =
          static_cast<int>(std::lround(options_.fallback_ratio * f.fast_threshold));
      if (fallback >= options_.fallback_floor && fallback < f.fast_threshold)
        f.fallback_threshold = fallback;
    }

    // The pyramid is built like cv::ORB's (each level from the previous one,
    // INTER_LINEAR_EXACT) so that our level coordinates agree with the level
    // images cv::ORB::compute samples the descriptors from.
    cv::Mat level = grey;
    double scale = 1.0;
    for (int l = 0; l < options_.num_levels; ++l) {
      if (l > 0) {
        scale *= options_.scale_factor;
        const cv::Size size(cvRound(grey.cols / scale), cvRound(grey.rows / scale));
        if (size.width <= 2 * kEdge + 6 || size.height <= 2 * kEdge + 6) break;
        cv::Mat next;
        cv::resize(level, next, size, 0, 0, cv::INTER_LINEAR_EXACT);
        level = next;
      }
      std::vector<cv::KeyPoint> kps =
          DetectOnLevel(level, f.fast_threshold, f.fallback_threshold, per_level_[l],
                        options_.cell_size_px, &f.fallback_keypoints);
      for (cv::KeyPoint& kp : kps) {
        kp.angle = IntensityCentroidAngle(level, kp.pt, umax_);
        kp.pt *= static_cast<float>(scale);
        kp.octave = l;
        kp.size = static_cast<float>(kPatchSize * scale);
        f.keypoints.push_back(kp);
      }
    }
    if (f.keypoints.empty()) {
      f.descriptors = cv::Mat(0, 32, CV_8UC1);
      return f;
    }
    // rBRIEF of the given keypoints (their angle and octave are used as they
    // are; cv::ORB groups the keypoints by level, so the order changes).
    try {
      cv::Ptr<cv::ORB> orb = cv::ORB::create(options_.num_features, options_.scale_factor,
                                             options_.num_levels, kEdge, 0, 2,
                                             cv::ORB::HARRIS_SCORE, kPatchSize, f.fast_threshold);
      orb->compute(grey, f.keypoints, f.descriptors);
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("Extract: cv::ORB::compute: ", e.what()));
    }
    return f;
  }

  std::string Name() const override {
    return options_.threshold_mode == FastThresholdMode::kFixed ? "G-ORB" : "I-ORB";
  }
  const OrbExtractorOptions& options() const override { return options_; }

 private:
  const OrbExtractorOptions options_;
  const std::vector<int> per_level_;
  const std::vector<int> umax_;
};

}  // namespace

absl::Status OrbExtractorOptions::Validate() const {
  if (num_features < 1 || num_features > 100000) return OutOfRange("num_features", "not in [1, 100000]");
  if (!(scale_factor > 1.0f && scale_factor <= 4.0f))
    return OutOfRange("scale_factor", "not in (1, 4]");
  if (num_levels < 1 || num_levels > 16) return OutOfRange("num_levels", "not in [1, 16]");
  if (cell_size_px < 8 || cell_size_px > 512) return OutOfRange("cell_size_px", "not in [8, 512]");
  if (fixed_threshold < 1 || fixed_threshold > 254)
    return OutOfRange("fixed_threshold", "not in [1, 254]");
  if (!(std::isfinite(alpha) && alpha > 0)) return OutOfRange("alpha", "must be finite and > 0");
  if (min_threshold < 1 || min_threshold > 254) return OutOfRange("min_threshold", "not in [1, 254]");
  if (max_threshold < min_threshold || max_threshold > 254)
    return OutOfRange("max_threshold", "not in [min_threshold, 254]");
  if (!(fallback_ratio >= 0.0 && fallback_ratio < 1.0))
    return OutOfRange("fallback_ratio", "not in [0, 1)");
  if (fallback_floor < 1 || fallback_floor > 254)
    return OutOfRange("fallback_floor", "not in [1, 254]");
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<OrbExtractor>> CreateOrbExtractor(
    const OrbExtractorOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  return std::unique_ptr<OrbExtractor>(new GridOrbExtractor(options));
}

OrbExtractorOptions GOrbExtractorOptions() {
  OrbExtractorOptions o;
  o.threshold_mode = FastThresholdMode::kFixed;
  return o;
}

OrbExtractorOptions IOrbExtractorOptions() {
  OrbExtractorOptions o;
  o.threshold_mode = FastThresholdMode::kAdaptiveVariance;
  o.fallback_ratio = 0.35;  // ORB-SLAM's minThFAST / iniThFAST = 7 / 20
  return o;
}

double GreyVariance(const cv::Mat& grey) {
  if (grey.empty()) return 0.0;
  cv::Scalar mean, stddev;
  cv::meanStdDev(grey, mean, stddev);  // population (1/n) standard deviation
  return stddev[0] * stddev[0];
}

int AdaptiveFastThreshold(double variance, const OrbExtractorOptions& options) {
  const double t = options.alpha * variance;  // eq 2
  const double clamped = std::clamp(t, static_cast<double>(options.min_threshold),
                                    static_cast<double>(options.max_threshold));
  return static_cast<int>(std::lround(clamped));
}

}  // namespace signmap::vision
