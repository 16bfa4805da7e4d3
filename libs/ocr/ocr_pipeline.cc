#include "libs/ocr/ocr_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace signmap::ocr {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

absl::Status CheckStop(const StopCheck& stop) { return stop ? stop() : absl::OkStatus(); }

std::string Names(const std::vector<std::string>& names) { return absl::StrJoin(names, ", "); }

cv::Rect2f BoundingBox(const Quad& q) {
  float x0 = q[0].x, x1 = q[0].x, y0 = q[0].y, y1 = q[0].y;
  for (const cv::Point2f& p : q) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

absl::Status CheckImage(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("image: empty or not an 8-bit 3-channel image");
  }
  return absl::OkStatus();
}

// Number of UTF-8 code points (continuation bytes not counted).
int CodePoints(std::string_view s) {
  int n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

}  // namespace

absl::Status PipelineOptions::Validate() const {
  if (default_detector.empty()) return absl::InvalidArgumentError("default_detector is empty");
  if (default_recognizer.empty()) return absl::InvalidArgumentError("default_recognizer is empty");
  if (absl::Status s = rectify.Validate(); !s.ok()) return s;
  if (max_regions <= 0) return absl::InvalidArgumentError("max_regions must be > 0");
  if (max_given_regions <= 0) return absl::InvalidArgumentError("max_given_regions must be > 0");
  if (!(block_gap_ratio >= 0.0f)) return absl::InvalidArgumentError("block_gap_ratio must be >= 0");
  if (!(reread_below_confidence >= 0.0f && reread_below_confidence <= 1.0f)) {
    return absl::InvalidArgumentError("reread_below_confidence must be in [0, 1]");
  }
  for (float m : reread_margin_ratios) {
    if (!(m >= 0.0f) || !std::isfinite(m)) {
      return absl::InvalidArgumentError("reread_margin_ratios: each must be >= 0");
    }
  }
  if (reread_agreeing_reads != 0 && !(reread_agreeing_reads >= 2 && reread_agreeing_reads <= 16)) {
    return absl::InvalidArgumentError("reread_agreeing_reads must be 0 or in [2, 16]");
  }
  if (!(reread_agreeing_min_confidence >= 0.0f && reread_agreeing_min_confidence <= 1.0f)) {
    return absl::InvalidArgumentError("reread_agreeing_min_confidence must be in [0, 1]");
  }
  for (float f : reread_horizontal_stretches) {
    if (!(f > 0.0f && f <= 8.0f)) {
      return absl::InvalidArgumentError("reread_horizontal_stretches: each must be in (0, 8]");
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<OcrPipeline>> OcrPipeline::Create(OcrEngines engines,
                                                                 const PipelineOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (engines.detectors.find(options.default_detector) == engines.detectors.end()) {
    return absl::InvalidArgumentError(
        absl::StrCat("default detector \"", options.default_detector, "\" is not loaded"));
  }
  if (engines.recognizers.find(options.default_recognizer) == engines.recognizers.end()) {
    return absl::InvalidArgumentError(
        absl::StrCat("default recognizer \"", options.default_recognizer, "\" is not loaded"));
  }
  return std::unique_ptr<OcrPipeline>(new OcrPipeline(std::move(engines), options));
}

OcrPipeline::OcrPipeline(OcrEngines engines, const PipelineOptions& options)
    : engines_(std::move(engines)), options_(options) {}

std::vector<std::string> OcrPipeline::detector_names() const {
  std::vector<std::string> names;
  for (const auto& [name, engine] : engines_.detectors) names.push_back(name);
  return names;
}

std::vector<std::string> OcrPipeline::recognizer_names() const {
  std::vector<std::string> names;
  for (const auto& [name, engine] : engines_.recognizers) names.push_back(name);
  return names;
}

absl::StatusOr<const TextDetector*> OcrPipeline::FindDetector(const std::string& name) const {
  const std::string& key = name.empty() ? options_.default_detector : name;
  const auto it = engines_.detectors.find(key);
  if (it == engines_.detectors.end()) {
    return absl::InvalidArgumentError(absl::StrCat("options.detector: unknown detector \"", key,
                                                   "\"; available: ", Names(detector_names())));
  }
  return it->second.get();
}

absl::StatusOr<const TextRecognizer*> OcrPipeline::FindRecognizer(const std::string& name) const {
  const std::string& key = name.empty() ? options_.default_recognizer : name;
  const auto it = engines_.recognizers.find(key);
  if (it == engines_.recognizers.end()) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.recognizer: unknown recognizer \"", key,
                     "\"; available: ", Names(recognizer_names())));
  }
  return it->second.get();
}

absl::Status OcrPipeline::ValidateReadOptions(const ReadOptions& options, cv::Size image_size,
                                              bool check_detector, bool check_recognizer) const {
  if (check_detector) {
    if (auto d = FindDetector(options.detector); !d.ok()) return d.status();
    if (options.roi.has_value()) {
      const cv::Rect& r = *options.roi;
      if (r.width <= 0 || r.height <= 0 || r.x < 0 || r.y < 0 ||
          r.x > image_size.width - r.width || r.y > image_size.height - r.height) {
        return absl::InvalidArgumentError(absl::StrCat(
            "options.roi: x=", r.x, " y=", r.y, " width=", r.width, " height=", r.height,
            " is empty or not inside the ", image_size.width, "x", image_size.height, " image"));
      }
    }
  }
  if (check_recognizer) {
    if (auto r = FindRecognizer(options.recognizer); !r.ok()) return r.status();
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<TextRegion>> OcrPipeline::RunDetector(
    const cv::Mat& bgr, const ReadOptions& options, const TextDetector& detector) const {
  if (absl::Status s = ValidateReadOptions(options, bgr.size(), true, false); !s.ok()) return s;
  const cv::Rect roi = options.roi.value_or(cv::Rect(0, 0, bgr.cols, bgr.rows));
  absl::StatusOr<std::vector<TextRegion>> regions;
  try {
    regions = detector.Detect(bgr(roi));
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("detector ", std::string(detector.name()), " failed: ",
                                            e.what()));
  }
  if (!regions.ok()) return regions.status();
  for (TextRegion& r : *regions) {
    for (cv::Point2f& p : r.quad_px) p += cv::Point2f(roi.x, roi.y);
  }
  return regions;
}

absl::StatusOr<OcrPipeline::PendingLine> OcrPipeline::FirstRead(
    const cv::Mat& bgr, const Quad& quad, const TextRecognizer& recognizer,
    bool digits_only) const {
  PendingLine line;
  line.quad = quad;
  auto crop = RectifyQuad(bgr, quad, options_.rectify);
  if (!crop.ok()) return crop.status();
  line.crop = std::move(*crop);
  absl::StatusOr<RecognizedText> read = ReadCrop(line.crop, recognizer, digits_only);
  if (!read.ok()) return read.status();
  line.read = std::move(*read);
  line.read_rectify = options_.rectify;
  return line;
}

bool OcrPipeline::WantsReread(const PendingLine& line, bool digits_only) const {
  return (line.read.text.empty() || line.read.confidence < options_.reread_below_confidence) &&
         options_.reread_below_confidence > 0.0f && (digits_only || !options_.reread_digits_only);
}

absl::Status OcrPipeline::Reread(const cv::Mat& bgr, const TextRecognizer& recognizer,
                                 bool digits_only, PendingLine* line) const {
  const auto uncertain = [this](const RecognizedText& r) {
    return r.text.empty() || r.confidence < options_.reread_below_confidence;
  };
  RecognizedText& read = line->read;
  const cv::Mat& crop = line->crop;
  // Alternative crops of the same quad; the most confident read wins.
  // Each with the rectification it was cut with (the contrast-stretched
  // crop has the first crop's geometry).
  // A horizontally stretched alternative has `x_scale` > 1 (crop columns
  // per unstretched column).
  struct Alternative {
    cv::Mat crop;
    RectifyOptions rectify;
    float x_scale = 1.0f;
  };
  std::vector<Alternative> alternatives;
  if (options_.reread_contrast_stretch) {
    alternatives.push_back({StretchContrast(crop), options_.rectify});
  }
  std::vector<Alternative> bases = {{crop, options_.rectify}};
  for (float margin : options_.reread_margin_ratios) {
    if (margin == options_.rectify.margin_ratio) continue;
    RectifyOptions r = options_.rectify;
    r.margin_ratio = margin;
    if (auto alt = RectifyQuad(bgr, line->quad, r); alt.ok()) {
      alternatives.push_back({*alt, r});
      bases.push_back({*alt, r});
    }
  }
  for (float stretch : options_.reread_horizontal_stretches) {
    if (stretch == 1.0f) continue;
    for (const Alternative& base : bases) {
      const int width = std::max(1, static_cast<int>(std::lround(base.crop.cols * stretch)));
      if (width > options_.rectify.max_side_px) continue;
      cv::Mat wide;
      cv::resize(base.crop, wide, cv::Size(width, base.crop.rows), 0, 0, cv::INTER_LINEAR);
      alternatives.push_back(
          {wide, base.rectify, static_cast<float>(width) / std::max(1, base.crop.cols)});
    }
  }
  // Reads per text, for reread_agreeing_reads.
  std::map<std::string, int> agreeing;
  if (!read.text.empty()) agreeing[read.text] = 1;
  for (const Alternative& alt : alternatives) {
    absl::StatusOr<RecognizedText> again = ReadCrop(alt.crop, recognizer, digits_only);
    if (!again.ok()) return again.status();
    if (!again->text.empty()) ++agreeing[again->text];
    if (!again->text.empty() && (read.text.empty() || again->confidence > read.confidence)) {
      for (RecognizedWord& w : again->words) {  // back to unstretched crop columns
        w.x_begin_px /= alt.x_scale;
        w.x_end_px /= alt.x_scale;
      }
      read = std::move(*again);
      line->read_rectify = alt.rectify;
    }
    if (!uncertain(read)) break;
    if (options_.reread_agreeing_reads > 0 && !read.text.empty() &&
        agreeing[read.text] >= options_.reread_agreeing_reads &&
        read.confidence >= options_.reread_agreeing_min_confidence) {
      break;
    }
  }
  return absl::OkStatus();
}

Line OcrPipeline::FinishLine(PendingLine pending) const {
  Line line;
  line.quad_px = pending.quad;
  RecognizedText& read = pending.read;
  line.confidence = std::clamp(read.confidence, 0.0f, 1.0f);
  if (absl::StatusOr<RectifyGeometry> geometry =
          ComputeRectifyGeometry(pending.quad, pending.read_rectify);
      geometry.ok()) {
    line.words = WordsFromPositions(read, *geometry);
  }
  line.text = std::move(read.text);
  // No positions from the engine (or none that fit the text): estimate.
  if (line.words.empty()) line.words = SplitWords(line.text, pending.quad, line.confidence);
  return line;
}

absl::StatusOr<Line> OcrPipeline::ReadLine(const cv::Mat& bgr, const Quad& quad,
                                           const TextRecognizer& recognizer,
                                           bool digits_only) const {
  absl::StatusOr<PendingLine> line = FirstRead(bgr, quad, recognizer, digits_only);
  if (!line.ok()) return line.status();
  if (WantsReread(*line, digits_only)) {
    if (absl::Status s = Reread(bgr, recognizer, digits_only, &*line); !s.ok()) return s;
  }
  return FinishLine(std::move(*line));
}

absl::StatusOr<std::vector<std::optional<Line>>> OcrPipeline::ReadLines(
    const cv::Mat& bgr, const std::vector<Quad>& quads, const TextRecognizer& recognizer,
    bool digits_only, const StopCheck& stop, bool fail_on_bad, size_t* bad_index) const {
  std::vector<std::optional<Line>> lines(quads.size());
  // A line that fails with INVALID_ARGUMENT (a degenerate quad or crop) is
  // skipped, not fatal for the frame, unless fail_on_bad (then its index goes
  // to *bad_index); any other error fails the call. Sets *skip for a skipped
  // line and returns the error to fail with, else OK.
  const auto triage = [&](const absl::Status& s, size_t i, bool* skip) {
    *skip = false;
    if (s.ok() || s.code() != absl::StatusCode::kInvalidArgument) return s;
    if (!fail_on_bad) {
      *skip = true;
      return absl::OkStatus();
    }
    if (bad_index != nullptr) *bad_index = i;
    return s;
  };
  bool skip = false;
  const bool gate = digits_only && options_.reread_only_without_confident_line;
  if (!gate) {
    for (size_t i = 0; i < quads.size(); ++i) {
      if (absl::Status s = CheckStop(stop); !s.ok()) return s;
      absl::StatusOr<Line> line = ReadLine(bgr, quads[i], recognizer, digits_only);
      if (absl::Status s = triage(line.status(), i, &skip); !s.ok()) return s;
      if (skip) continue;
      lines[i] = std::move(*line);
    }
    return lines;
  }
  // First reads of every line, then re-reads only when none is confident.
  std::vector<std::optional<PendingLine>> pending(quads.size());
  bool any_confident = false;
  for (size_t i = 0; i < quads.size(); ++i) {
    if (absl::Status s = CheckStop(stop); !s.ok()) return s;
    absl::StatusOr<PendingLine> line = FirstRead(bgr, quads[i], recognizer, digits_only);
    if (absl::Status s = triage(line.status(), i, &skip); !s.ok()) return s;
    if (skip) continue;
    any_confident |= !line->read.text.empty() &&
                     line->read.confidence >= options_.reread_below_confidence;
    pending[i] = std::move(*line);
  }
  for (size_t i = 0; i < quads.size(); ++i) {
    if (!pending[i].has_value()) continue;
    if (!any_confident && WantsReread(*pending[i], digits_only)) {
      if (absl::Status s = CheckStop(stop); !s.ok()) return s;
      if (absl::Status s = Reread(bgr, recognizer, digits_only, &*pending[i]); !s.ok()) return s;
    }
    lines[i] = FinishLine(std::move(*pending[i]));
  }
  return lines;
}

absl::StatusOr<RecognizedText> OcrPipeline::ReadCrop(const cv::Mat& crop,
                                                    const TextRecognizer& recognizer,
                                                    bool digits_only) const {
  RecognizeOptions rec_options;
  rec_options.digits_only = digits_only;
  try {
    return recognizer.Recognize(crop, rec_options);
  } catch (const cv::Exception& e) {
    return absl::InternalError(
        absl::StrCat("recognizer ", std::string(recognizer.name()), " failed: ", e.what()));
  }
}

absl::StatusOr<DetectResult> OcrPipeline::Detect(const cv::Mat& bgr, const ReadOptions& options,
                                                 const StopCheck& stop) const {
  const auto t0 = Clock::now();
  if (absl::Status s = CheckImage(bgr); !s.ok()) return s;
  auto detector = FindDetector(options.detector);
  if (!detector.ok()) return detector.status();
  if (absl::Status s = CheckStop(stop); !s.ok()) return s;
  DetectResult result;
  auto regions = RunDetector(bgr, options, **detector);
  if (!regions.ok()) return regions.status();
  result.regions = std::move(*regions);
  result.detector_engine = std::string((*detector)->name());
  result.timings.detect_ms = MsSince(t0);
  result.timings.total_ms = result.timings.detect_ms;
  return result;
}

absl::StatusOr<ReadResult> OcrPipeline::ReadSigns(const cv::Mat& bgr, const ReadOptions& options,
                                                  const StopCheck& stop) const {
  const auto t0 = Clock::now();
  if (absl::Status s = CheckImage(bgr); !s.ok()) return s;
  // Resolve both engines first: an unknown recognizer must fail before the
  // expensive detection runs.
  auto detector = FindDetector(options.detector);
  if (!detector.ok()) return detector.status();
  auto recognizer = FindRecognizer(options.recognizer);
  if (!recognizer.ok()) return recognizer.status();
  if (absl::Status s = CheckStop(stop); !s.ok()) return s;

  ReadResult result;
  result.detector_engine = std::string((*detector)->name());
  result.recognizer_engine = std::string((*recognizer)->name());
  auto regions = RunDetector(bgr, options, **detector);
  if (!regions.ok()) return regions.status();
  result.timings.detect_ms = MsSince(t0);
  if (static_cast<int>(regions->size()) > options_.max_regions) {
    std::stable_sort(regions->begin(), regions->end(),
                     [](const TextRegion& a, const TextRegion& b) { return a.score > b.score; });
    regions->resize(options_.max_regions);
  }

  const auto t1 = Clock::now();
  std::vector<Quad> quads;
  quads.reserve(regions->size());
  for (const TextRegion& region : *regions) quads.push_back(region.quad_px);
  // A degenerate detection is skipped, not fatal for the frame.
  auto read = ReadLines(bgr, quads, **recognizer, options.digits_only, stop,
                        /*fail_on_bad=*/false, nullptr);
  if (!read.ok()) return read.status();
  std::vector<Line> lines;
  for (size_t i = 0; i < read->size(); ++i) {
    std::optional<Line>& line = (*read)[i];
    if (!line.has_value() || line->text.empty()) continue;
    line->detection_score = (*regions)[i].score;
    lines.push_back(std::move(*line));
  }
  result.timings.recognize_ms = MsSince(t1);
  result.blocks = GroupIntoBlocks(std::move(lines), options_.block_gap_ratio);
  result.timings.total_ms = MsSince(t0);
  return result;
}

absl::StatusOr<RecognizeResult> OcrPipeline::RecognizeRegions(const cv::Mat& bgr,
                                                              const std::vector<Quad>& regions,
                                                              const ReadOptions& options,
                                                              const StopCheck& stop) const {
  const auto t0 = Clock::now();
  if (absl::Status s = CheckImage(bgr); !s.ok()) return s;
  auto recognizer = FindRecognizer(options.recognizer);
  if (!recognizer.ok()) return recognizer.status();
  if (regions.empty()) return absl::InvalidArgumentError("regions: at least one region is needed");
  if (static_cast<int>(regions.size()) > options_.max_given_regions) {
    return absl::InvalidArgumentError(absl::StrCat("regions: ", regions.size(),
                                                   " regions exceed the limit of ",
                                                   options_.max_given_regions));
  }
  // Validate every quad before any recognition runs.
  for (size_t i = 0; i < regions.size(); ++i) {
    for (const cv::Point2f& p : regions[i]) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::fabs(p.x) > 1e6f ||
          std::fabs(p.y) > 1e6f) {
        return absl::InvalidArgumentError(absl::StrCat("regions[", i, "]: non-finite corner"));
      }
    }
    const cv::Rect2f box = BoundingBox(regions[i]);
    const cv::Rect2f image(0, 0, bgr.cols, bgr.rows);
    if ((box & image).area() <= 0.0f) {
      return absl::InvalidArgumentError(
          absl::StrCat("regions[", i, "]: does not overlap the ", bgr.cols, "x", bgr.rows,
                       " image"));
    }
  }
  RecognizeResult result;
  result.recognizer_engine = std::string((*recognizer)->name());
  size_t bad = 0;
  auto read = ReadLines(bgr, regions, **recognizer, options.digits_only, stop,
                        /*fail_on_bad=*/true, &bad);
  if (!read.ok() && read.status().code() == absl::StatusCode::kInvalidArgument) {
    return absl::InvalidArgumentError(
        absl::StrCat("regions[", bad, "]: ", read.status().message()));
  }
  if (!read.ok()) return read.status();
  for (std::optional<Line>& line : *read) result.lines.push_back(std::move(*line));
  result.timings.recognize_ms = MsSince(t0);
  result.timings.total_ms = result.timings.recognize_ms;
  return result;
}

std::vector<Word> WordsFromPositions(const RecognizedText& read, const RectifyGeometry& geometry) {
  std::vector<Word> words;
  std::vector<std::string> texts;
  for (const RecognizedWord& w : read.words) texts.push_back(w.text);
  if (read.words.empty() || absl::StrJoin(texts, " ") != read.text) return words;
  const cv::Matx33d crop_to_image = geometry.image_to_crop.inv();
  const auto to_image = [&](float x, float y) {
    const cv::Vec3d p = crop_to_image * cv::Vec3d(x, y, 1.0);
    return cv::Point2f(static_cast<float>(p[0] / p[2]), static_cast<float>(p[1] / p[2]));
  };
  const cv::Rect2f& r = geometry.text_rect;
  const float top = r.y, bottom = r.y + r.height;
  for (const RecognizedWord& w : read.words) {
    // Ink in the quiet zone (a tight quad) belongs to the quad's end.
    const float x0 = std::clamp(w.x_begin_px, r.x, r.x + r.width);
    const float x1 = std::clamp(w.x_end_px, r.x, r.x + r.width);
    if (!(x1 > x0) || w.text.empty()) return {};  // unusable: let the caller estimate
    Word word;
    word.text = w.text;
    word.quad_px = {to_image(x0, top), to_image(x1, top), to_image(x1, bottom),
                    to_image(x0, bottom)};
    word.confidence = std::clamp(w.confidence, 0.0f, 1.0f);
    words.push_back(std::move(word));
  }
  return words;
}

std::vector<Word> SplitWords(const std::string& text, const Quad& q, float confidence) {
  std::vector<Word> words;
  const int total = CodePoints(text);
  if (total == 0) return words;
  const auto lerp = [](const cv::Point2f& a, const cv::Point2f& b, float t) {
    return a + (b - a) * t;
  };
  int offset = 0;  // code points before the current word
  for (absl::string_view w : absl::StrSplit(text, ' ')) {
    const int n = CodePoints(std::string_view(w.data(), w.size()));
    if (n > 0) {
      const float t0 = static_cast<float>(offset) / total;
      const float t1 = static_cast<float>(offset + n) / total;
      Word word;
      word.text = std::string(w);
      word.quad_px = {lerp(q[0], q[1], t0), lerp(q[0], q[1], t1), lerp(q[3], q[2], t1),
                      lerp(q[3], q[2], t0)};
      word.confidence = confidence;
      words.push_back(std::move(word));
    }
    offset += n + 1;
  }
  return words;
}

std::vector<Block> GroupIntoBlocks(std::vector<Line> lines, float block_gap_ratio) {
  const size_t n = lines.size();
  std::vector<cv::Rect2f> boxes(n);
  for (size_t i = 0; i < n; ++i) boxes[i] = BoundingBox(lines[i].quad_px);
  // Union-find over "close enough" pairs.
  std::vector<size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const std::function<size_t(size_t)> find = [&](size_t i) {
    return parent[i] == i ? i : parent[i] = find(parent[i]);
  };
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const cv::Rect2f& a = boxes[i];
      const cv::Rect2f& b = boxes[j];
      const float overlap_x = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
      const float gap_y = std::max(a.y, b.y) - std::min(a.y + a.height, b.y + b.height);
      if (overlap_x > 0 && gap_y <= block_gap_ratio * std::max(a.height, b.height)) {
        parent[find(i)] = find(j);
      }
    }
  }
  std::map<size_t, std::vector<size_t>> groups;
  for (size_t i = 0; i < n; ++i) groups[find(i)].push_back(i);
  std::vector<Block> blocks;
  for (auto& [root, members] : groups) {
    std::sort(members.begin(), members.end(),
              [&](size_t a, size_t b) { return boxes[a].y < boxes[b].y; });
    Block block;
    cv::Rect2f box = boxes[members[0]];
    float conf_sum = 0.0f;
    for (size_t m : members) {
      box |= boxes[m];
      conf_sum += lines[m].confidence;
      block.lines.push_back(std::move(lines[m]));
    }
    block.confidence = conf_sum / members.size();
    block.quad_px = {cv::Point2f(box.x, box.y), cv::Point2f(box.x + box.width, box.y),
                     cv::Point2f(box.x + box.width, box.y + box.height),
                     cv::Point2f(box.x, box.y + box.height)};
    blocks.push_back(std::move(block));
  }
  std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) {
    return a.quad_px[0].y != b.quad_px[0].y ? a.quad_px[0].y < b.quad_px[0].y
                                            : a.quad_px[0].x < b.quad_px[0].x;
  });
  return blocks;
}

}  // namespace signmap::ocr
