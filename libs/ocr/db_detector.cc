#include "libs/ocr/db_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/common/thread_cpu_time.h"
#include "libs/ocr/detector_util.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/rectify.h"

namespace signmap::ocr {
namespace {

// PP-OCR detector normalisation, BGR order. The converter folded 1/std into
// the first Conv, so the input blob is only (pixel/255 - mean).
const cv::Scalar kMeanBgr255(0.485 * 255.0, 0.456 * 255.0, 0.406 * 255.0);

int RoundToMultipleOf32(int v) {
  return std::max(32, static_cast<int>(std::lround(v / 32.0)) * 32);
}

// Mean of `prob` inside the polygon `contour` (PaddleOCR's "slow" box score,
// which follows curved and touching text better than the rectangle).
float MeanInside(const cv::Mat& prob, const std::vector<cv::Point>& contour) {
  const cv::Rect box = cv::boundingRect(contour) & cv::Rect(0, 0, prob.cols, prob.rows);
  if (box.empty()) return 0.0f;
  cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
  std::vector<std::vector<cv::Point>> shifted(1);
  shifted[0].reserve(contour.size());
  for (const cv::Point& p : contour) shifted[0].push_back(p - box.tl());
  cv::fillPoly(mask, shifted, cv::Scalar(1));
  return static_cast<float>(cv::mean(prob(box), mask)[0]);
}

}  // namespace

absl::Status DbPostProcessOptions::Validate() const {
  if (!(binary_threshold > 0.0f && binary_threshold < 1.0f)) {
    return absl::InvalidArgumentError(
        absl::StrCat("binary_threshold must be in (0, 1), got ", binary_threshold));
  }
  if (!(box_score_threshold >= 0.0f && box_score_threshold <= 1.0f)) {
    return absl::InvalidArgumentError(
        absl::StrCat("box_score_threshold must be in [0, 1], got ", box_score_threshold));
  }
  if (!(unclip_ratio > 0.0f) || !std::isfinite(unclip_ratio)) {
    return absl::InvalidArgumentError(absl::StrCat("unclip_ratio must be > 0, got ", unclip_ratio));
  }
  if (!(min_side_px >= 0.0f) || !std::isfinite(min_side_px)) {
    return absl::InvalidArgumentError(absl::StrCat("min_side_px must be >= 0, got ", min_side_px));
  }
  if (max_candidates <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_candidates must be > 0, got ", max_candidates));
  }
  return absl::OkStatus();
}

absl::Status DbDetectorOptions::Validate() const {
  if (input_width_px < 16 || input_height_px < 16 || input_width_px > 4096 ||
      input_height_px > 4096) {
    return absl::InvalidArgumentError(absl::StrCat("input size must be in [16, 4096] px, got ",
                                                   input_width_px, "x", input_height_px));
  }
  if (max_frame_side_px <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_frame_side_px must be > 0, got ", max_frame_side_px));
  }
  RETURN_IF_ERROR(second_look.Validate());
  return post_process.Validate();
}

absl::StatusOr<std::vector<TextRegion>> DbPostProcess(const cv::Mat& probability_map,
                                                      const DbPostProcessOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  if (probability_map.empty() || probability_map.type() != CV_32FC1 || probability_map.dims != 2) {
    return absl::InvalidArgumentError(
        "DbPostProcess: probability_map must be a non-empty CV_32FC1");
  }
  const cv::Mat& prob = probability_map;
  cv::Mat bitmap = prob > options.binary_threshold;  // CV_8U, 0 / 255
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(bitmap, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  if (static_cast<int>(contours.size()) > options.max_candidates) {
    std::partial_sort(
        contours.begin(), contours.begin() + options.max_candidates, contours.end(),
        [](const auto& a, const auto& b) { return cv::contourArea(a) > cv::contourArea(b); });
    contours.resize(options.max_candidates);
  }

  const float max_x = static_cast<float>(prob.cols);
  const float max_y = static_cast<float>(prob.rows);
  std::vector<TextRegion> regions;
  for (const std::vector<cv::Point>& contour : contours) {
    const cv::RotatedRect rect = cv::minAreaRect(contour);
    const float w = rect.size.width;
    const float h = rect.size.height;
    if (std::min(w, h) < options.min_side_px) continue;
    const float score = MeanInside(prob, contour);
    if (score < options.box_score_threshold) continue;
    // Unclip: offsetting a rectangle's sides by d gives a (w+2d) x (h+2d)
    // rectangle (pyclipper's round joins only round the corners, which the
    // minimum-area rectangle PaddleOCR takes afterwards removes again).
    const float d = (w * h) * options.unclip_ratio / (2.0f * (w + h));
    const cv::RotatedRect grown(rect.center, cv::Size2f(w + 2 * d, h + 2 * d), rect.angle);
    if (std::min(grown.size.width, grown.size.height) < options.min_side_px + 2) continue;
    TextRegion region;
    region.quad_px = RotatedRectToQuad(grown);
    for (cv::Point2f& p : region.quad_px) {
      p.x = std::clamp(p.x, 0.0f, max_x);
      p.y = std::clamp(p.y, 0.0f, max_y);
    }
    region.score = std::clamp(score, 0.0f, 1.0f);
    regions.push_back(region);
  }
  std::sort(regions.begin(), regions.end(), [](const TextRegion& a, const TextRegion& b) {
    const float ay = std::min(a.quad_px[0].y, a.quad_px[1].y);
    const float by = std::min(b.quad_px[0].y, b.quad_px[1].y);
    if (ay != by) return ay < by;
    return a.quad_px[0].x < b.quad_px[0].x;
  });
  return regions;
}

DbDetector::DbDetector(cv::dnn::Net net, cv::dnn::Net second_net,
                       std::vector<std::unique_ptr<DoorplateDetector>> doorplates,
                       const DbDetectorOptions& options, cv::Size input_size,
                       cv::Size second_size)
    : options_(options),
      input_size_(input_size),
      second_size_(second_size),
      doorplates_(std::move(doorplates)),
      net_(std::move(net)),
      second_net_(std::move(second_net)) {}

namespace {

absl::StatusOr<cv::dnn::Net> LoadNet(const std::string& model_path) {
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(model_path);
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    return absl::FailedPreconditionError(
        absl::StrCat("OpenCV dnn cannot load the text detector model ", model_path, " (", e.what(),
                     "); it must be the converted ppocr_det_v4.onnx: re-run scripts/setup.sh"));
  }
  if (net.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("OpenCV dnn loaded an empty network from ", model_path));
  }
  return net;
}

}  // namespace

absl::StatusOr<std::unique_ptr<DbDetector>> DbDetector::Create(const std::string& model_path,
                                                               const DbDetectorOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  RETURN_IF_ERROR(CheckModelFile(model_path));
  const cv::Size input_size(RoundToMultipleOf32(options.input_width_px),
                            RoundToMultipleOf32(options.input_height_px));
  ASSIGN_OR_RETURN(cv::dnn::Net net, LoadNet(model_path));
  // The second look needs a net of its own: an OpenCV 4.6 net that has run
  // at one input size gives empty output at another.
  cv::dnn::Net second_net;
  cv::Size second_size;
  std::vector<std::unique_ptr<DoorplateDetector>> doorplates;
  const DbSecondLookOptions& look = options.second_look;
  if (look.enabled && look.max_windows > 0) {
    second_size = cv::Size(RoundToMultipleOf32(look.input_width_px),
                           RoundToMultipleOf32(look.input_height_px));
    ASSIGN_OR_RETURN(second_net, LoadNet(model_path));
    if (look.plate_cues) {
      std::vector<double> constants = look.plate_adaptive_c;
      if (constants.empty()) constants.push_back(look.doorplate.adaptive_c);
      for (const double c : constants) {
        DoorplateDetectorOptions o = look.doorplate;
        o.adaptive_c = c;
        ASSIGN_OR_RETURN(std::unique_ptr<DoorplateDetector> d, DoorplateDetector::Create(o));
        doorplates.push_back(std::move(d));
      }
    }
  }
  std::unique_ptr<DbDetector> detector(new DbDetector(std::move(net), std::move(second_net),
                                                      std::move(doorplates), options, input_size,
                                                      second_size));
  if (options.warm_up) {
    for (const bool second : {false, true}) {
      const cv::Size size = second ? second_size : input_size;
      if (size.empty()) continue;
      const cv::Mat blank(size, CV_8UC3, kMeanBgr255);
      if (absl::StatusOr<cv::Mat> warm = detector->RunNet(second, blank); !warm.ok()) {
        return absl::FailedPreconditionError(absl::StrCat(
            "text detector model ", model_path, " does not run: ", warm.status().message()));
      }
    }
  }
  return detector;
}

absl::StatusOr<cv::Mat> DbDetector::RunNet(bool second_look, const cv::Mat& padded_bgr) const {
  const cv::Size size = second_look ? second_size_ : input_size_;
  const cv::Mat blob = cv::dnn::blobFromImage(padded_bgr, 1.0 / 255.0, cv::Size(), kMeanBgr255,
                                              /*swapRB=*/false, /*crop=*/false, CV_32F);
  cv::Mat out;
  {
    absl::MutexLock lock(&mutex_);
    cv::dnn::Net& net = second_look ? second_net_ : net_;
    try {
      net.setInput(blob);
      // forward() returns a view of the net's own buffer, which the next
      // call overwrites: copy it while holding the lock.
      out = net.forward().clone();
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("DB detector inference failed: ", e.what()));
    }
  }
  if (out.dims != 4 || out.size[0] != 1 || out.size[1] != 1 || out.size[2] != size.height ||
      out.size[3] != size.width || out.type() != CV_32F) {
    return absl::InternalError("DB detector: unexpected output shape (is this ppocr_det_v4.onnx?)");
  }
  return out.reshape(1, std::vector<int>{size.height, size.width});
}

absl::StatusOr<std::vector<TextRegion>> DbDetector::DetectScaled(bool second_look,
                                                                 const cv::Mat& image,
                                                                 double max_scale,
                                                                 cv::Mat* prob_out,
                                                                 cv::Point2f* scale_out,
                                                                 DbDetectStats* stats) const {
  const double cpu0 = stats != nullptr ? ThreadCpuMs() : 0.0;
  const cv::Size size = second_look ? second_size_ : input_size_;
  // Fit the image into the network input, keeping its aspect ratio; pad with
  // the mean colour, which normalises to 0 like the network's own padding.
  const double scale = std::min({static_cast<double>(size.width) / image.cols,
                                 static_cast<double>(size.height) / image.rows, max_scale});
  const int rw = std::clamp(static_cast<int>(std::lround(image.cols * scale)), 1, size.width);
  const int rh = std::clamp(static_cast<int>(std::lround(image.rows * scale)), 1, size.height);
  cv::Mat padded(size, CV_8UC3, kMeanBgr255);
  cv::resize(image, padded(cv::Rect(0, 0, rw, rh)), cv::Size(rw, rh), 0, 0,
             scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  const double cpu1 = stats != nullptr ? ThreadCpuMs() : 0.0;
  ASSIGN_OR_RETURN(const cv::Mat prob, RunNet(second_look, padded));
  const double cpu2 = stats != nullptr ? ThreadCpuMs() : 0.0;
  const cv::Mat map = prob(cv::Rect(0, 0, rw, rh));
  ASSIGN_OR_RETURN(std::vector<TextRegion> regions, DbPostProcess(map, options_.post_process));
  const float sx = static_cast<float>(image.cols) / rw;
  const float sy = static_cast<float>(image.rows) / rh;
  for (TextRegion& region : regions) {
    for (cv::Point2f& p : region.quad_px) {
      p.x = std::clamp(p.x * sx, 0.0f, static_cast<float>(image.cols));
      p.y = std::clamp(p.y * sy, 0.0f, static_cast<float>(image.rows));
    }
  }
  if (prob_out != nullptr) *prob_out = map;
  if (scale_out != nullptr) *scale_out = cv::Point2f(1.0f / sx, 1.0f / sy);
  if (stats != nullptr) {
    if (second_look) {
      ++stats->second_look_inferences;
    } else {
      ++stats->first_pass_inferences;
      stats->first_pass_input_px = size;
      stats->first_pass_net_ms += cpu2 - cpu1;
      stats->first_pass_post_ms += (cpu1 - cpu0) + (ThreadCpuMs() - cpu2);
    }
  }
  return regions;
}

absl::StatusOr<std::vector<TextRegion>> DbDetector::Detect(const cv::Mat& bgr) const {
  return DetectWithStats(bgr, nullptr);
}

absl::StatusOr<std::vector<TextRegion>> DbDetector::DetectWithStats(const cv::Mat& bgr,
                                                                    DbDetectStats* stats) const {
  const double cpu0 = stats != nullptr ? ThreadCpuMs() : 0.0;
  if (stats != nullptr) *stats = DbDetectStats();
  ASSIGN_OR_RETURN(const cv::Mat frame, ToBgr8(bgr, options_.max_frame_side_px));
  cv::Mat prob;
  cv::Point2f scale;
  ASSIGN_OR_RETURN(std::vector<TextRegion> regions,
                   DetectScaled(/*second_look=*/false, frame,
                                std::numeric_limits<double>::infinity(), &prob, &scale, stats));
  if (!second_size_.empty()) RETURN_IF_ERROR(SecondLook(frame, prob, scale, &regions, stats));
  if (stats != nullptr) stats->total_ms = ThreadCpuMs() - cpu0;
  return regions;
}

}  // namespace signmap::ocr
