// DbDetector's second look (DbSecondLookOptions, db_detector.h): where a
// plate may be that the first pass gave no box for — doorplate-filter
// candidates, weak first-pass evidence, small first-pass boxes — the windows
// around them, the same network on each upscaled window, and the ink
// fallback for a plate left without a box.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/common/thread_cpu_time.h"
#include "libs/ocr/db_detector.h"
#include "libs/ocr/detector_util.h"
#include "libs/ocr/rectify.h"

namespace signmap::ocr {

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
      const cv::Rect2f box = RegionBounds(p);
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
        cues.push_back({RegionBounds((*found)[i]), true});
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
      const cv::Rect2f box = RegionBounds(b);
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
      const cv::Rect2f box = RegionBounds(r);
      bool duplicate = false;
      for (size_t i = 0; i < found->size(); ++i) {
        const cv::Rect2f fb = RegionBounds((*found)[i]);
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
      const cv::Rect2f b = RegionBounds(r);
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
      const cv::Rect2f box = RegionBounds(p);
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

}  // namespace signmap::ocr
