#include "libs/ocr/db_detector.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/ocr/detector_util.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/rectify.h"

namespace signmap::ocr {
namespace {

// PP-OCR detector normalisation, BGR order. The converter folded 1/std into
// the first Conv, so the input blob is only (pixel/255 - mean).
const cv::Scalar kMeanBgr255(0.485 * 255.0, 0.456 * 255.0, 0.406 * 255.0);

// CPU time of the calling thread [ms].
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

int RoundToMultipleOf32(int v) {
  return std::max(32, static_cast<int>(std::lround(v / 32.0)) * 32);
}

// Corners of a rotated rectangle in TextRegion order. As in PaddleOCR's
// get_mini_boxes: the two leftmost corners are the left edge, and the upper
// one of each pair is on top. Right for text rotated by less than 45°.
std::array<cv::Point2f, 4> OrderedCorners(const cv::RotatedRect& rect) {
  cv::Point2f p[4];
  rect.points(p);
  std::sort(p, p + 4, [](const cv::Point2f& a, const cv::Point2f& b) { return a.x < b.x; });
  const auto [tl, bl] = p[0].y <= p[1].y ? std::pair(p[0], p[1]) : std::pair(p[1], p[0]);
  const auto [tr, br] = p[2].y <= p[3].y ? std::pair(p[2], p[3]) : std::pair(p[3], p[2]);
  return {tl, tr, br, bl};
}

// Axis-aligned bounds of a region's quad [px].
cv::Rect2f BoundingBox(const TextRegion& r) {
  float x0 = r.quad_px[0].x, x1 = x0, y0 = r.quad_px[0].y, y1 = y0;
  for (const cv::Point2f& p : r.quad_px) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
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

absl::Status DbSecondLookOptions::Validate() const {
  if (!enabled) return absl::OkStatus();
  const auto bad = [](absl::string_view field, absl::string_view what) {
    return absl::InvalidArgumentError(absl::StrCat("second_look.", field, " ", what));
  };
  if (!(weak_binary_threshold > 0.0f && weak_binary_threshold < 1.0f)) {
    return bad("weak_binary_threshold", "must be in (0, 1)");
  }
  if (!(weak_min_score >= 0.0f && weak_min_score <= 1.0f)) {
    return bad("weak_min_score", "must be in [0, 1]");
  }
  if (!(window_scale >= 1.0f) || !std::isfinite(window_scale)) {
    return bad("window_scale", "must be >= 1");
  }
  if (min_window_width_px <= 0 || min_window_height_px <= 0) {
    return bad("min_window_width_px/min_window_height_px", "must be > 0");
  }
  if (input_width_px < 16 || input_height_px < 16 || input_width_px > 4096 ||
      input_height_px > 4096) {
    return bad("input_width_px/input_height_px", "must be in [16, 4096]");
  }
  if (!(max_upscale >= 1.0f) || !std::isfinite(max_upscale)) {
    return bad("max_upscale", "must be >= 1");
  }
  if (max_windows < 0) return bad("max_windows", "must be >= 0");
  if (!(small_text_map_px >= 0.0f) || !std::isfinite(small_text_map_px)) {
    return bad("small_text_map_px", "must be >= 0");
  }
  if (!(plate_min_text_width_fraction >= 0.0f && plate_min_text_width_fraction <= 1.0f)) {
    return bad("plate_min_text_width_fraction", "must be in [0, 1]");
  }
  for (const double c : plate_adaptive_c) {
    if (!std::isfinite(c)) return bad("plate_adaptive_c", "must be finite");
  }
  if (!(ink_fallback_max_plate_height_px >= 0.0f) ||
      !std::isfinite(ink_fallback_max_plate_height_px)) {
    return bad("ink_fallback_max_plate_height_px", "must be >= 0");
  }
  if (light_plate_cues) {
    if (absl::Status s = light_plate.Validate(); !s.ok()) return bad("light_plate:", s.message());
  }
  if (ink_fallback_max_plate_height_px > 0.0f) {
    if (absl::Status s = plate_ink.Validate(); !s.ok()) return bad("plate_ink:", s.message());
  }
  if (!(ink_fallback_min_rectangularity >= 0.0f && ink_fallback_min_rectangularity <= 1.0f)) {
    return bad("ink_fallback_min_rectangularity", "must be in [0, 1]");
  }
  if (!(ink_fallback_max_chroma >= 0.0 && ink_fallback_max_chroma <= 255.0)) {
    return bad("ink_fallback_max_chroma", "must be in [0, 255]");
  }
  if (plate_cues) {
    if (absl::Status s = doorplate.Validate(); !s.ok()) {
      return bad("doorplate:", s.message());
    }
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

std::vector<cv::Rect> SecondLookWindows(const std::vector<SecondLookCue>& cues,
                                        const std::vector<TextRegion>& found,
                                        cv::Size frame_size, const DbSecondLookOptions& options) {
  const cv::Rect frame(0, 0, frame_size.width, frame_size.height);
  std::vector<cv::Rect> windows;
  for (const SecondLookCue& c : cues) {
    if (static_cast<int>(windows.size()) >= options.max_windows) break;
    const cv::Rect2f& cue = c.box_px;
    if (cue.width <= 0 || cue.height <= 0) continue;
    bool covered = false;
    float text_x0 = std::numeric_limits<float>::max(), text_x1 = -text_x0;
    for (const TextRegion& r : found) {
      if (c.refines_found) break;
      const cv::Point2f centre = 0.25f * (r.quad_px[0] + r.quad_px[1] + r.quad_px[2] + r.quad_px[3]);
      if (!cue.contains(centre)) continue;
      covered = true;
      for (const cv::Point2f& p : r.quad_px) {
        text_x0 = std::min(text_x0, p.x);
        text_x1 = std::max(text_x1, p.x);
      }
    }
    if (covered && c.min_text_width_fraction > 0.0f &&
        text_x1 - text_x0 < c.min_text_width_fraction * cue.width) {
      covered = false;  // text cut short inside a plate: look again
    }
    if (covered) continue;
    const float w = std::max<float>(cue.width * options.window_scale, options.min_window_width_px);
    const float h =
        std::max<float>(cue.height * options.window_scale, options.min_window_height_px);
    const cv::Point2f centre(cue.x + cue.width / 2, cue.y + cue.height / 2);
    cv::Rect window(cvRound(centre.x - w / 2), cvRound(centre.y - h / 2), cvRound(w), cvRound(h));
    window &= frame;
    if (window.width < 8 || window.height < 8) continue;
    // Merge with an overlapping window (the union still fits the budget).
    bool merged = false;
    for (cv::Rect& other : windows) {
      if ((other & window).area() > 0) {
        other |= window;
        merged = true;
        break;
      }
    }
    if (!merged) windows.push_back(window);
  }
  return windows;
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
    region.quad_px = OrderedCorners(grown);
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

absl::Status DbDetector::SecondLook(const cv::Mat& frame, const cv::Mat& prob, cv::Point2f scale,
                                    std::vector<TextRegion>* found, DbDetectStats* stats) const {
  const DbSecondLookOptions& look = options_.second_look;
  const double cues_cpu0 = stats != nullptr ? ThreadCpuMs() : 0.0;
  std::vector<SecondLookCue> cues;
  // Plate cues of every doorplate filter run; a plate found by an earlier
  // run again (overlap > 0.8 of the smaller box) is not repeated.
  size_t plate_cues_end = 0;
  for (const std::unique_ptr<DoorplateDetector>& doorplate : doorplates_) {
    // A frame the filter cannot take (sides under 16 px) has no plate cues.
    absl::StatusOr<std::vector<TextRegion>> plates = doorplate->Detect(frame);
    if (!plates.ok()) break;
    for (const TextRegion& p : *plates) {
      const cv::Rect2f box = BoundingBox(p);
      bool repeated = false;
      for (size_t k = 0; k < plate_cues_end; ++k) {
        const cv::Rect2f& other = cues[k].box_px;
        repeated |= (other & box).area() > 0.8f * std::min(other.area(), box.area());
      }
      if (repeated) continue;
      cues.push_back({box, false, look.plate_min_text_width_fraction, true, p.quad_px, p.score});
      plate_cues_end = cues.size();
    }
  }
  // Small first-pass boxes [index into *found].
  std::vector<size_t> small;
  if (look.small_text_map_px > 0.0f) {
    for (size_t i = 0; i < found->size(); ++i) {
      const std::array<cv::Point2f, 4>& q = (*found)[i].quad_px;
      const double side_map =
          std::min(cv::norm(q[3] - q[0]) * scale.y, cv::norm(q[1] - q[0]) * scale.x);
      if (side_map < look.small_text_map_px) {
        small.push_back(i);
        cues.push_back({BoundingBox((*found)[i]), true});
      }
    }
  }
  if (look.weak_cues) {
    DbPostProcessOptions weak = options_.post_process;
    weak.binary_threshold = look.weak_binary_threshold;
    weak.box_score_threshold = look.weak_min_score;
    weak.min_side_px = 1.0f;
    ASSIGN_OR_RETURN(std::vector<TextRegion> blobs, DbPostProcess(prob, weak));
    std::stable_sort(blobs.begin(), blobs.end(),
                     [](const TextRegion& a, const TextRegion& b) { return a.score > b.score; });
    for (const TextRegion& b : blobs) {
      const cv::Rect2f box = BoundingBox(b);
      cues.push_back({cv::Rect2f(box.x / scale.x, box.y / scale.y, box.width / scale.x,
                                 box.height / scale.y),
                      false});
    }
  }
  const std::vector<cv::Rect> windows = SecondLookWindows(cues, *found, frame.size(), look);
  if (stats != nullptr) {
    stats->plate_cues = static_cast<int>(plate_cues_end);
    stats->small_box_cues = static_cast<int>(small.size());
    stats->weak_cues = static_cast<int>(cues.size() - plate_cues_end - small.size());
    stats->window_sizes_px.clear();
    for (const cv::Rect& w : windows) stats->window_sizes_px.push_back(w.size());
    stats->cues_ms += ThreadCpuMs() - cues_cpu0;
  }
  if (windows.empty()) {
    // No doorplate cue was looked at: only light plates remain, on a frame
    // without boxes.
    if (found->empty() && look.ink_fallback_max_plate_height_px > 0.0f) {
      RETURN_IF_ERROR(PlateInkFallback(frame, cues, windows, found, stats));
      SortReadingOrder(found);
    }
    return absl::OkStatus();
  }
  const double look_cpu0 = stats != nullptr ? ThreadCpuMs() : 0.0;
  std::vector<TextRegion> added;
  std::vector<bool> replaced(found->size(), false);
  for (const cv::Rect& window : windows) {
    ASSIGN_OR_RETURN(std::vector<TextRegion> regions,
                     DetectScaled(/*second_look=*/true, frame(window), look.max_upscale, nullptr,
                                  nullptr, stats));
    for (TextRegion& r : regions) {
      for (cv::Point2f& p : r.quad_px) p += cv::Point2f(window.x, window.y);
      // A line the first pass found already is not added twice, unless the
      // first-pass box was small text or the closer look sees more of the
      // line (at least kLongerLine times as wide, holding the first-pass
      // box): then the closer look replaces it.
      constexpr float kLongerLine = 1.25f;
      const cv::Rect2f box = BoundingBox(r);
      bool duplicate = false;
      for (size_t i = 0; i < found->size(); ++i) {
        const cv::Rect2f fb = BoundingBox((*found)[i]);
        const float overlap = (fb & box).area();
        if (overlap <= 0.5f * std::min(fb.area(), box.area())) continue;
        const bool longer = box.width >= kLongerLine * fb.width && overlap >= 0.8f * fb.area();
        if (longer || std::find(small.begin(), small.end(), i) != small.end()) {
          replaced[i] = true;
        } else {
          duplicate = true;
        }
      }
      if (!duplicate) added.push_back(r);
    }
  }
  std::vector<TextRegion> merged;
  for (size_t i = 0; i < found->size(); ++i) {
    if (!replaced[i]) merged.push_back((*found)[i]);
  }
  merged.insert(merged.end(), added.begin(), added.end());
  if (stats != nullptr) stats->second_look_ms += ThreadCpuMs() - look_cpu0;
  if (look.ink_fallback_max_plate_height_px > 0.0f &&
      (merged.empty() || look.ink_fallback_beside_boxes)) {
    RETURN_IF_ERROR(PlateInkFallback(frame, cues, windows, &merged, stats));
  }
  SortReadingOrder(&merged);
  *found = std::move(merged);
  return absl::OkStatus();
}

absl::Status DbDetector::PlateInkFallback(const cv::Mat& frame,
                                          const std::vector<SecondLookCue>& cues,
                                          const std::vector<cv::Rect>& windows,
                                          std::vector<TextRegion>* found,
                                          DbDetectStats* stats) const {
  const DbSecondLookOptions& look = options_.second_look;
  const double cpu0 = stats != nullptr ? ThreadCpuMs() : 0.0;
  const size_t found_before = found->size();
  if (stats != nullptr) stats->ink_fallback_ran = true;
  const bool has_boxes = !found->empty();
  // A box of `found` on the plate (overlap over the smaller box).
  const auto overlapped = [&](const cv::Rect2f& plate) {
    return std::any_of(found->begin(), found->end(), [&](const TextRegion& r) {
      const cv::Rect2f b = BoundingBox(r);
      return (b & plate).area() > 0.2f * std::min(b.area(), plate.area());
    });
  };
  // Candidate plates in order: doorplate cues DB looked at in a window,
  // then light plates (FindLightPlates) that are no doorplate cue.
  std::vector<std::array<cv::Point2f, 4>> plates;
  std::vector<cv::Rect2f> doorplate_boxes;
  for (const SecondLookCue& c : cues) {
    if (!c.is_plate) continue;
    doorplate_boxes.push_back(c.box_px);
    if (c.plate_rectangularity < look.ink_fallback_min_rectangularity) continue;
    const cv::Point2f centre(c.box_px.x + c.box_px.width / 2, c.box_px.y + c.box_px.height / 2);
    const bool looked = std::any_of(windows.begin(), windows.end(), [&](const cv::Rect& w) {
      return cv::Rect2f(w).contains(centre);
    });
    if (!looked || overlapped(c.box_px)) continue;
    if (look.ink_fallback_max_chroma < 255.0 &&
        QuadChroma(frame, c.plate_quad) > look.ink_fallback_max_chroma) {
      continue;  // a coloured quad: no white doorplate
    }
    plates.push_back(c.plate_quad);
  }
  // A frame with a side under 16 px (FindLightPlates' minimum) has no light plates.
  if (!has_boxes && look.light_plate_cues && std::min(frame.rows, frame.cols) >= 16) {
    ASSIGN_OR_RETURN(std::vector<TextRegion> lights, FindLightPlates(frame, look.light_plate));
    std::stable_sort(lights.begin(), lights.end(),
                     [](const TextRegion& a, const TextRegion& b) { return a.score > b.score; });
    for (const TextRegion& p : lights) {
      const cv::Rect2f box = BoundingBox(p);
      const bool repeated =
          std::any_of(doorplate_boxes.begin(), doorplate_boxes.end(), [&](const cv::Rect2f& o) {
            return (o & box).area() > 0.5f * std::min(o.area(), box.area());
          });
      if (!repeated) plates.push_back(p.quad_px);
    }
  }
  cv::Mat grey;
  for (const std::array<cv::Point2f, 4>& plate : plates) {
    const float height = cv::boundingRect(std::vector<cv::Point2f>(plate.begin(), plate.end()))
                             .height;
    if (height > look.ink_fallback_max_plate_height_px) continue;
    if (grey.empty()) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    ASSIGN_OR_RETURN(const std::vector<TextRegion> lines,
                     PlateInkLines(grey, plate, look.plate_ink));
    if (lines.empty()) continue;
    found->insert(found->end(), lines.begin(), lines.end());
    break;  // one plate at most: the fallback is a last resort
  }
  if (stats != nullptr) {
    stats->ink_fallback_lines += static_cast<int>(found->size() - found_before);
    stats->ink_fallback_ms += ThreadCpuMs() - cpu0;
  }
  return absl::OkStatus();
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
