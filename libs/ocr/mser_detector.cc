#include "libs/ocr/mser_detector.h"

#include <algorithm>
#include <numeric>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/ocr/detector_util.h"

namespace signmap::ocr {
namespace {

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Whether two character boxes are neighbours on one text line.
bool SameLine(const cv::Rect& a, const cv::Rect& b, const MserDetectorOptions& o) {
  const float ha = a.height, hb = b.height;
  if (std::max(ha, hb) > o.max_height_ratio * std::min(ha, hb)) return false;
  const float overlap = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  if (overlap < o.min_vertical_overlap * std::min(ha, hb)) return false;
  const float gap = std::max(a.x, b.x) - std::min(a.x + a.width, b.x + b.width);
  return gap <= o.max_gap_per_height * std::max(ha, hb);
}

}  // namespace

absl::Status MserDetectorOptions::Validate() const {
  auto bad = [](absl::string_view field, auto value, absl::string_view range) {
    return absl::InvalidArgumentError(
        absl::StrCat("mser.", field, " must be ", range, ", got ", value));
  };
  if (delta < 1) return bad("delta", delta, ">= 1");
  if (min_area_px < 1) return bad("min_area_px", min_area_px, ">= 1");
  if (max_area_px <= min_area_px) return bad("max_area_px", max_area_px, "> min_area_px");
  if (!(max_variation > 0)) return bad("max_variation", max_variation, "> 0");
  if (!(min_diversity >= 0 && min_diversity < 1)) {
    return bad("min_diversity", min_diversity, "in [0, 1)");
  }
  if (min_char_height_px < 1) return bad("min_char_height_px", min_char_height_px, ">= 1");
  if (max_char_height_px < min_char_height_px) {
    return bad("max_char_height_px", max_char_height_px, ">= min_char_height_px");
  }
  if (!(min_char_aspect > 0)) return bad("min_char_aspect", min_char_aspect, "> 0");
  if (!(max_char_aspect > min_char_aspect)) {
    return bad("max_char_aspect", max_char_aspect, "> min_char_aspect");
  }
  if (!(min_char_fill >= 0 && min_char_fill <= 1)) {
    return bad("min_char_fill", min_char_fill, "in [0, 1]");
  }
  if (!(max_height_ratio >= 1)) return bad("max_height_ratio", max_height_ratio, ">= 1");
  if (!(min_vertical_overlap > 0 && min_vertical_overlap <= 1)) {
    return bad("min_vertical_overlap", min_vertical_overlap, "in (0, 1]");
  }
  if (!(max_gap_per_height >= 0)) return bad("max_gap_per_height", max_gap_per_height, ">= 0");
  if (min_chars_per_line < 1) return bad("min_chars_per_line", min_chars_per_line, ">= 1");
  if (!(char_nms_overlap > 0 && char_nms_overlap <= 1)) {
    return bad("char_nms_overlap", char_nms_overlap, "in (0, 1]");
  }
  if (!(line_nms_overlap > 0 && line_nms_overlap <= 1)) {
    return bad("line_nms_overlap", line_nms_overlap, "in (0, 1]");
  }
  if (max_frame_side_px < 16) return bad("max_frame_side_px", max_frame_side_px, ">= 16");
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<MserDetector>> MserDetector::Create(
    const MserDetectorOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<MserDetector>(new MserDetector(options));
}

absl::StatusOr<std::vector<TextRegion>> MserDetector::Detect(const cv::Mat& bgr) const {
  ASSIGN_OR_RETURN(const cv::Mat grey, PrepareGrey(bgr, name(), 16, options_.max_frame_side_px));
  const MserDetectorOptions& o = options_;
  std::vector<std::vector<cv::Point>> msers;
  std::vector<cv::Rect> mser_boxes;
  try {
    cv::Ptr<cv::MSER> mser =
        cv::MSER::create(o.delta, o.min_area_px, o.max_area_px, o.max_variation, o.min_diversity);
    mser->detectRegions(grey, msers, mser_boxes);
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("MSER failed: ", e.what()));
  }

  // Character candidates.
  std::vector<cv::Rect> chars;
  for (size_t i = 0; i < msers.size(); ++i) {
    const cv::Rect& b = mser_boxes[i];
    if (b.height < o.min_char_height_px || b.height > o.max_char_height_px) continue;
    const float aspect = static_cast<float>(b.width) / b.height;
    if (aspect < o.min_char_aspect || aspect > o.max_char_aspect) continue;
    if (static_cast<float>(msers[i].size()) < o.min_char_fill * b.area()) continue;
    chars.push_back(b);
  }
  if (o.nms) {
    // The same glyph is found at several thresholds with nearly the same
    // box: keep the largest of each cluster. Plain IoU, so that glyphs
    // nested in a larger region (a word blob, the plate) survive.
    std::vector<cv::Rect2f> boxes(chars.begin(), chars.end());
    std::vector<float> areas;
    for (const cv::Rect& b : chars) areas.push_back(static_cast<float>(b.area()));
    std::vector<cv::Rect> kept;
    for (int i : NonMaxSuppression(boxes, areas, o.char_nms_overlap, /*over_smaller=*/false)) {
      kept.push_back(chars[i]);
    }
    chars = std::move(kept);
  }

  // Chain neighbours into lines (quadratic; a frame has a few hundred
  // candidates at most).
  std::vector<int> parent(chars.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (size_t i = 0; i < chars.size(); ++i) {
    for (size_t j = i + 1; j < chars.size(); ++j) {
      if (SameLine(chars[i], chars[j], o)) parent[Find(parent, i)] = Find(parent, j);
    }
  }
  std::vector<cv::Rect2f> lines;
  std::vector<float> scores;
  std::vector<int> root_to_line(chars.size(), -1);
  std::vector<std::vector<cv::Rect2f>> distinct;  // per line: characters counted so far
  for (size_t i = 0; i < chars.size(); ++i) {
    const int r = Find(parent, i);
    if (root_to_line[r] < 0) {
      root_to_line[r] = static_cast<int>(lines.size());
      lines.push_back(cv::Rect2f(chars[i]));
      distinct.emplace_back();
    }
    const int l = root_to_line[r];
    const cv::Rect2f box(chars[i]);
    lines[l] |= box;
    // The same glyph at several thresholds (and as MSER+ and MSER-) counts once.
    if (std::none_of(distinct[l].begin(), distinct[l].end(),
                     [&box](const cv::Rect2f& d) { return BoxIoU(d, box) > 0.5f; })) {
      distinct[l].push_back(box);
    }
  }
  std::vector<int> counts;
  for (const auto& d : distinct) counts.push_back(static_cast<int>(d.size()));
  std::vector<int> keep;
  for (size_t l = 0; l < lines.size(); ++l) {
    if (counts[l] < o.min_chars_per_line) continue;
    const float n = static_cast<float>(counts[l]);
    scores.push_back(n / (n + 2.0f));
    keep.push_back(static_cast<int>(l));
  }
  std::vector<cv::Rect2f> kept_lines;
  for (int l : keep) kept_lines.push_back(lines[l]);
  std::vector<int> order(kept_lines.size());
  std::iota(order.begin(), order.end(), 0);
  if (o.nms) order = NonMaxSuppression(kept_lines, scores, o.line_nms_overlap, true);

  std::vector<TextRegion> regions;
  for (int i : order) {
    TextRegion region;
    region.quad_px = RectToQuad(kept_lines[i]);
    region.score = scores[i];
    regions.push_back(region);
  }
  SortReadingOrder(&regions);
  return regions;
}

}  // namespace signmap::ocr
