#include "libs/eval/ocr_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "libs/datasets/text_datasets.h"
#include "libs/eval/door_frames.h"
#include "libs/eval/eval_metrics.h"
#include "libs/eval/tesseract_cli.h"
#include "libs/ocr/detector_registry.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_engines.h"
#include "libs/ocr/ocr_pipeline.h"
#include "libs/ocr/patch_lr_detector.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/rectify.h"
#include "libs/ocr/tesseract_recognizer.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/text/metrics.h"
#include "libs/text/unicode.h"

#ifndef SIGNMAP_EVAL_DEFAULT_DATA_DIR
#define SIGNMAP_EVAL_DEFAULT_DATA_DIR ""
#endif

namespace signmap::eval {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using ocr::Quad;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// CPU time of the calling thread [ms]: with one OpenCV thread and
// OMP_THREAD_LIMIT=1 all OCR work runs on it, so this is the cost on one
// core even when the machine is shared (wall time then is not).
double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

std::string Pct(double x) { return absl::StrFormat("%.1f %%", 100.0 * x); }
std::string F1d(double x) { return absl::StrFormat("%.1f", x); }
std::string F2d(double x) { return absl::StrFormat("%.2f", x); }
std::string F3d(double x) { return absl::StrFormat("%.3f", x); }

// Markdown-safe cell text.
std::string Cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r' || c == '\t' || c == '\f') {
      out += ' ';
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::string TsvCell(const std::string& s) {
  std::string out;
  for (char c : s) out.push_back(c == '\t' || c == '\n' || c == '\r' || c == '\f' ? ' ' : c);
  return out;
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string Render() const {
    std::string s = absl::StrCat("| ", absl::StrJoin(header, " | "), " |\n|");
    for (size_t i = 0; i < header.size(); ++i) s += " --- |";
    s += "\n";
    for (const auto& r : rows) s += absl::StrCat("| ", absl::StrJoin(r, " | "), " |\n");
    return s;
  }
};

EvalQuad ToEval(const Quad& q) { return {q[0], q[1], q[2], q[3]}; }

cv::Point2f Centre(const Quad& q) { return 0.25f * (q[0] + q[1] + q[2] + q[3]); }

bool InsideQuad(const Quad& q, cv::Point2f p) {
  const std::vector<cv::Point2f> poly(q.begin(), q.end());
  return cv::pointPolygonTest(poly, p, false) >= 0;
}

// Word-crop normalisation (IIIT5K protocol: case-insensitive, letters and
// digits only).
std::string AlnumFold(const std::string& s) {
  std::string n = text::NormalizeUtf8(s, {/*fold_case=*/true, /*remove_punctuation=*/true,
                                          /*collapse_whitespace=*/true});
  n.erase(std::remove(n.begin(), n.end(), ' '), n.end());
  return n;
}

// True when some whitespace token of `output` has exactly the digits `number`.
bool TokenDigitsEqual(const std::string& output, const std::string& number) {
  for (absl::string_view tok : absl::StrSplit(output, absl::ByAnyChar(" \t\n\r\f"), absl::SkipEmpty())) {
    if (DigitsOf(std::string(tok)) == number) return true;
  }
  return false;
}

class Logger {
 public:
  explicit Logger(std::ostream* os) : os_(os) {}
  template <typename... T>
  void operator()(const T&... parts) const {
    if (os_ != nullptr) (*os_) << absl::StrCat(parts...) << std::endl;
  }

 private:
  std::ostream* os_;
};

// Room-number reading of one method.
struct RoomAcc {
  int n = 0, correct = 0, any = 0;
  std::map<std::string, std::pair<int, int>> by_difficulty;  // name -> (n, correct)
  std::vector<double> ms;
  void Add(bool ok, bool any_ok, const std::string& difficulty, double m) {
    ++n;
    correct += ok;
    any += any_ok;
    auto& d = by_difficulty[difficulty];
    ++d.first;
    d.second += ok;
    if (m >= 0) ms.push_back(m);
  }
  double Accuracy() const { return n ? double(correct) / n : 0.0; }
  std::string ByDiff(const std::string& d) const {
    auto it = by_difficulty.find(d);
    if (it == by_difficulty.end() || it->second.first == 0) return "—";
    return Pct(double(it->second.second) / it->second.first);
  }
};

// Token accuracy of one method.
struct TokenAcc {
  text::TokenCharacterAccuracy total;
  int plates = 0;
  std::vector<double> ms;
};

// What we keep per frame (for frames.tsv and overlays).
struct FrameRecord {
  DoorFrameSpec spec;
  std::string truth;
  std::vector<Quad> db_quads;
  std::vector<std::string> ppocr_reads, tesseract_reads;  // per DB quad
  std::string ppocr_frame_read, tesseract_frame_read;     // room-number frames
  bool ppocr_ok = false, tesseract_ok = false;
  std::string cli_frame_read, cli_crop_read;
  int target_lines = 0;
};

struct CliJobLine {  // a true line crop for the psm 7 baseline
  int frame = 0;
  std::string truth;
  bool room_number = false;
  std::string difficulty;
};

struct CliJobPlate {  // a true plate crop for the psm 6 baseline (office)
  int frame = 0;
  std::string reference;
};

absl::Status WriteFile(const std::string& path, const std::string& content) {
  std::ofstream f(path, std::ios::binary);
  f << content;
  f.close();
  if (!f) return absl::InternalError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

void DrawLabel(cv::Mat* img, const std::string& text, cv::Point org, cv::Scalar colour) {
  const double scale = 0.5;
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  org.x = std::clamp(org.x, 0, std::max(0, img->cols - sz.width - 2));
  org.y = std::clamp(org.y, sz.height + 2, img->rows - baseline - 2);
  cv::rectangle(*img, cv::Rect(org.x - 1, org.y - sz.height - 2, sz.width + 2, sz.height + baseline + 3),
                cv::Scalar(255, 255, 255), cv::FILLED);
  cv::putText(*img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

void DrawQuad(cv::Mat* img, const Quad& q, cv::Scalar colour, int thickness) {
  std::vector<cv::Point> pts;
  for (const cv::Point2f& p : q) pts.push_back(cv::Point(cvRound(p.x), cvRound(p.y)));
  cv::polylines(*img, std::vector<std::vector<cv::Point>>{pts}, true, colour, thickness, cv::LINE_AA);
}

// An overlay: truth green, DB boxes red with their PP-OCR read, a banner
// with the truth and both recognizers' reads.
// `zoom` (optional): a region shown magnified in the top-left corner.
cv::Mat DrawOverlay(const cv::Mat& bgr, const std::vector<Quad>& truth_quads,
                    const std::vector<Quad>& det_quads, const std::vector<std::string>& reads,
                    const std::string& banner1, const std::string& banner2,
                    const std::optional<Quad>& zoom = std::nullopt) {
  cv::Mat img = bgr.clone();
  for (const Quad& q : truth_quads) DrawQuad(&img, q, cv::Scalar(0, 200, 0), 1);
  for (size_t i = 0; i < det_quads.size(); ++i) DrawQuad(&img, det_quads[i], cv::Scalar(0, 0, 255), 1);
  if (zoom) {
    std::vector<cv::Point2f> pts(zoom->begin(), zoom->end());
    cv::Rect r = cv::boundingRect(pts);
    const int grow = std::max(r.width, r.height) / 3 + 4;
    r = cv::Rect(r.x - grow, r.y - grow, r.width + 2 * grow, r.height + 2 * grow) &
        cv::Rect(0, 0, img.cols, img.rows);
    if (r.area() > 0) {
      const double s = std::min({4.0, 280.0 / r.width, 200.0 / r.height});
      cv::Mat inset;
      cv::resize(img(r).clone(), inset, cv::Size(), s, s, cv::INTER_CUBIC);
      const cv::Rect dst(2, 2, std::min(inset.cols, img.cols - 4), std::min(inset.rows, img.rows - 4));
      inset(cv::Rect(0, 0, dst.width, dst.height)).copyTo(img(dst));
      cv::rectangle(img, dst, cv::Scalar(255, 255, 255), 1);
      cv::rectangle(img, r, cv::Scalar(255, 255, 255), 1);
    }
  }
  for (size_t i = 0; i < det_quads.size() && i < reads.size(); ++i) {
    if (reads[i].empty()) continue;
    // To the right of the box, so the text it covers stays visible.
    const float x1 = std::max(det_quads[i][1].x, det_quads[i][2].x);
    const float yc = 0.5f * (det_quads[i][1].y + det_quads[i][2].y);
    DrawLabel(&img, reads[i], cv::Point(cvRound(x1) + 6, cvRound(yc) + 5), cv::Scalar(0, 0, 200));
  }
  DrawLabel(&img, banner1, cv::Point(4, img.rows - 26), cv::Scalar(0, 120, 0));
  DrawLabel(&img, banner2, cv::Point(4, img.rows - 6), cv::Scalar(0, 0, 160));
  return img;
}

std::vector<Quad> ToQuads(const std::vector<ocr::TextRegion>& regions) {
  std::vector<Quad> q;
  for (const ocr::TextRegion& r : regions) q.push_back(r.quad_px);
  return q;
}

std::vector<EvalQuad> ToEval(const std::vector<Quad>& quads) {
  std::vector<EvalQuad> e;
  for (const Quad& q : quads) e.push_back(ToEval(q));
  return e;
}

struct FrameTruth {
  std::vector<EvalQuad> lines, line_dc, plates, plate_dc;
};

FrameTruth TruthOf(const DoorFrame& f) {
  FrameTruth t;
  for (const TextTruth& x : f.texts) {
    if (x.care) {
      t.plates.push_back(ToEval(x.plate_quad));
      if (x.line_quads.empty()) {
        t.lines.push_back(ToEval(x.plate_quad));
      } else {
        for (const Quad& q : x.line_quads) t.lines.push_back(ToEval(q));
      }
    } else {
      t.line_dc.push_back(ToEval(x.plate_quad));
      t.plate_dc.push_back(ToEval(x.plate_quad));
    }
  }
  return t;
}

std::vector<EvalQuad> CliBoxes(const std::vector<CliLine>& lines) {
  std::vector<EvalQuad> out;
  for (const CliLine& l : lines) {
    const cv::Rect& r = l.box;
    out.push_back({cv::Point2f(r.x, r.y), cv::Point2f(r.x + r.width, r.y),
                   cv::Point2f(r.x + r.width, r.y + r.height), cv::Point2f(r.x, r.y + r.height)});
  }
  return out;
}

// Reads of the regions whose centre lies in `plate`, top to bottom.
std::string ReadsInside(const Quad& plate, const std::vector<Quad>& quads,
                        const std::vector<std::string>& reads) {
  std::vector<std::pair<float, std::string>> in;
  for (size_t i = 0; i < quads.size() && i < reads.size(); ++i) {
    if (!reads[i].empty() && InsideQuad(plate, Centre(quads[i]))) in.push_back({Centre(quads[i]).y, reads[i]});
  }
  std::sort(in.begin(), in.end());
  std::vector<std::string> parts;
  for (auto& p : in) parts.push_back(p.second);
  return absl::StrJoin(parts, " ");
}

}  // namespace

std::string ResolveSharedDataDir(const std::string& flag_value) {
  if (!flag_value.empty()) return flag_value;
  if (const char* env = std::getenv("SIGNMAP_SHARED_DATA_DIR"); env != nullptr && *env) return env;
  return SIGNMAP_EVAL_DEFAULT_DATA_DIR;
}

absl::StatusOr<OcrEvalSummary> RunOcrEvaluation(const OcrEvalOptions& options) {
  const auto t_start = Clock::now();
  const Logger log(options.log);
  if (options.out_dir.empty()) return absl::InvalidArgumentError("out_dir: must be set");
  if (options.frames < 1) return absl::InvalidArgumentError("frames: must be >= 1");
  if (options.limit_iiit5k < 0) return absl::InvalidArgumentError("limit_iiit5k: must be >= 0");
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", options.out_dir, ": ", ec.message()));
  const fs::path out_dir(options.out_dir);
  const fs::path scratch = out_dir / "scratch";
  fs::remove_all(scratch, ec);
  fs::create_directories(scratch / "frames", ec);
  fs::create_directories(scratch / "lines", ec);
  fs::create_directories(scratch / "plates", ec);

  // One thread: the figures are per core (issue 3's latency goal).
  const int saved_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  struct RestoreThreads {
    int n;
    ~RestoreThreads() { cv::setNumThreads(n); }
  } restore{saved_threads};

  OcrEvalSummary summary;
  std::vector<std::string>& notes = summary.notes;
  const char* omp = std::getenv("OMP_THREAD_LIMIT");
  if (omp == nullptr) notes.push_back("OMP_THREAD_LIMIT was not set: Tesseract timings may be inflated");

  // ---- Engines -----------------------------------------------------------
  const std::string model_dir = ocr::ResolveModelDir(options.model_dir);
  log("models: ", model_dir);
  ocr::EngineSetOptions engine_options;
  engine_options.model_dir = model_dir;
  engine_options.detectors = {"db"};
  engine_options.recognizers = {"tesseract", "ppocr"};
  absl::StatusOr<ocr::OcrEngines> engines = ocr::CreateEngines(engine_options);
  if (!engines.ok()) return engines.status();
  absl::StatusOr<std::unique_ptr<ocr::OcrPipeline>> pipeline_or =
      ocr::OcrPipeline::Create(std::move(*engines));
  if (!pipeline_or.ok()) return pipeline_or.status();
  const ocr::OcrPipeline& pipeline = **pipeline_or;
  // Stand-alone recognizers for word crops (no rectification margin).
  absl::StatusOr<std::unique_ptr<ocr::TesseractRecognizer>> tess = ocr::TesseractRecognizer::Create();
  if (!tess.ok()) return tess.status();
  absl::StatusOr<std::unique_ptr<ocr::PpocrRecognizer>> ppocr = ocr::PpocrRecognizer::Create(model_dir);
  if (!ppocr.ok()) return ppocr.status();

  ocr::DetectorRegistryOptions registry;
  registry.model_dir = model_dir;
  std::vector<std::pair<std::string, std::unique_ptr<ocr::TextDetector>>> detectors;
  for (const std::string& name : options.detectors) {
    if (name == "db") {
      detectors.push_back({name, nullptr});  // the pipeline's DB detector
      continue;
    }
    absl::StatusOr<std::unique_ptr<ocr::TextDetector>> d = ocr::CreateDetector(name, registry);
    if (!d.ok()) return d.status();
    detectors.push_back({name, std::move(*d)});
  }
  const std::string kCandidate = "patch_lr (retrained)";
  if (!options.patch_lr_candidate.empty()) {
    absl::StatusOr<std::unique_ptr<ocr::PatchLrDetector>> d =
        ocr::PatchLrDetector::CreateFromFile(options.patch_lr_candidate);
    if (!d.ok()) return d.status();
    detectors.push_back({kCandidate, std::move(*d)});
  }
  const bool cli = options.tesseract_cli && TesseractCliAvailable();
  if (options.tesseract_cli && !cli) notes.push_back("the tesseract command is not installed: CLI baselines skipped");

  // ---- Frames ------------------------------------------------------------
  DoorFrameOptions frame_options;
  frame_options.seed = options.seed;
  int plated = 0;
  for (const std::string& w : frame_options.worlds) {
    absl::StatusOr<sim::World> world = sim::LoadWorld(w);
    if (!world.ok()) return world.status();
    for (const sim::Door& d : world->doors) plated += d.plate.has_value();
  }
  frame_options.views_per_door = std::max(1, (options.frames + plated - 1) / plated);
  frame_options.max_frames = options.frames;
  log("generating ", options.frames, " door-area frames (", plated, " plated doors, ",
      frame_options.views_per_door, " views each at most)");
  absl::StatusOr<std::unique_ptr<DoorFrameGenerator>> gen_or = DoorFrameGenerator::Create(frame_options);
  if (!gen_or.ok()) return gen_or.status();
  const DoorFrameGenerator& gen = **gen_or;
  summary.frames = gen.size();

  std::map<std::string, DetectionTally> det_all, det_all30;  // IoU >= 0.5 / >= 0.3
  std::map<std::string, std::map<std::string, DetectionTally>> det_world;
  DetectionTally cli_det_all;
  std::map<std::string, DetectionTally> cli_det_world;
  std::map<std::string, RoomAcc> room;  // method -> accuracy on hotel5
  std::map<std::string, std::vector<text::RecognitionSample>> line_samples;  // office lines
  std::map<std::string, TokenAcc> token;                                     // office plates
  std::map<std::string, std::vector<double>> stage_ms, stage_cpu, det_cpu;
  std::vector<FrameRecord> records;
  std::vector<CliJobLine> cli_lines;
  std::vector<std::string> cli_line_paths, cli_frame_paths, cli_plate_paths, cli_plate_big_paths;
  std::vector<CliJobPlate> cli_plates;
  std::map<std::string, int> frames_per_cell;  // "world/difficulty"
  const std::vector<std::string> kRecs = {"tesseract", "ppocr"};
  const std::map<std::string, std::string> kRecLabel = {{"tesseract", "Tesseract"},
                                                        {"ppocr", "PP-OCRv4"}};

  for (int i = 0; i < gen.size(); ++i) {
    const auto t_render = Clock::now();
    absl::StatusOr<DoorFrame> frame = gen.Render(i);
    if (!frame.ok()) return frame.status();
    stage_ms["render"].push_back(MsSince(t_render));
    const DoorFrame& f = *frame;
    const TextTruth& target = f.Target();
    const std::string diff = DifficultyName(f.spec.difficulty);
    const bool hotel = f.spec.world == "hotel5";
    const bool room_mode = target.lines.size() == 1 && DigitsOf(target.lines[0]) == target.lines[0];
    ++frames_per_cell[absl::StrCat(f.spec.world, "/", diff)];
    (hotel ? summary.hotel5_frames : summary.office_frames)++;
    const FrameTruth truth = TruthOf(f);
    FrameRecord rec;
    rec.spec = f.spec;
    rec.truth = absl::StrJoin(target.lines, " / ");
    rec.target_lines = static_cast<int>(target.lines.size());

    // Detection: every detector.
    std::vector<Quad> db_quads;
    double db_ms = 0, db_cpu = 0;
    for (auto& [name, det] : detectors) {
      std::vector<Quad> quads;
      double ms = 0;
      const double cpu0 = ThreadCpuMs();
      if (det == nullptr) {
        ocr::ReadOptions ro;
        ro.detector = "db";
        absl::StatusOr<ocr::DetectResult> r = pipeline.Detect(f.bgr, ro);
        if (!r.ok()) {
          notes.push_back(absl::StrCat("frame ", i, ": db: ", r.status().ToString()));
        } else {
          quads = ToQuads(r->regions);
          ms = r->timings.detect_ms;
        }
        db_quads = quads;
        db_ms = ms;
      } else {
        const auto t0 = Clock::now();
        absl::StatusOr<std::vector<ocr::TextRegion>> r;
        try {
          r = det->Detect(f.bgr);
        } catch (const cv::Exception& e) {
          r = absl::InternalError(e.what());
        }
        ms = MsSince(t0);
        if (!r.ok()) {
          notes.push_back(absl::StrCat("frame ", i, ": ", name, ": ", r.status().ToString()));
        } else {
          quads = ToQuads(*r);
        }
      }
      const double cpu = ThreadCpuMs() - cpu0;
      det_cpu[name].push_back(cpu);
      if (det == nullptr) db_cpu = cpu;
      const bool plates = name == "doorplate";
      const MatchResult m = MatchDetections(ToEval(quads), plates ? truth.plates : truth.lines,
                                            plates ? truth.plate_dc : truth.line_dc, 0.5);
      det_all[name].Add(m, ms);
      det_world[name][f.spec.world].Add(m, ms);
      det_all30[name].Add(MatchDetections(ToEval(quads), plates ? truth.plates : truth.lines,
                                          plates ? truth.plate_dc : truth.line_dc, 0.3),
                          ms);
    }
    stage_ms["detect_db"].push_back(db_ms);
    stage_cpu["detect_db"].push_back(db_cpu);
    rec.db_quads = db_quads;

    // Recognition end to end on the DB boxes, and on the true crops.
    std::vector<Quad> true_line_quads = target.line_quads;
    if (true_line_quads.size() != target.lines.size()) true_line_quads = {target.plate_quad};
    for (const std::string& r : kRecs) {
      ocr::ReadOptions ro;
      ro.recognizer = r;
      ro.digits_only = room_mode;
      std::vector<ocr::Line> lines;
      double rec_ms = 0;
      const double rec_cpu0 = ThreadCpuMs();
      if (!db_quads.empty()) {
        absl::StatusOr<ocr::RecognizeResult> rr = pipeline.RecognizeRegions(f.bgr, db_quads, ro);
        if (!rr.ok()) {
          notes.push_back(absl::StrCat("frame ", i, ": ", r, ": ", rr.status().ToString()));
        } else {
          lines = rr->lines;
          rec_ms = rr->timings.recognize_ms;
        }
      }
      const double rec_cpu = ThreadCpuMs() - rec_cpu0;
      stage_ms["recognize_" + r].push_back(rec_ms);
      stage_ms["frame_" + r].push_back(db_ms + rec_ms);
      stage_cpu["recognize_" + r].push_back(rec_cpu);
      stage_cpu["frame_" + r].push_back(db_cpu + rec_cpu);
      std::vector<std::string> reads;
      for (const ocr::Line& l : lines) reads.push_back(CollapseWhitespace(l.text));
      (r == "ppocr" ? rec.ppocr_reads : rec.tesseract_reads) = reads;
      if (room_mode) {
        int best = -1;
        bool any = false;
        for (size_t k = 0; k < lines.size(); ++k) {
          if (reads[k].empty()) continue;
          any |= reads[k] == target.lines[0];
          if (best < 0 || lines[k].confidence > lines[best].confidence) best = static_cast<int>(k);
        }
        const std::string read = best >= 0 ? reads[best] : "";
        const bool ok = read == target.lines[0];
        if (hotel) room["e2e_" + r].Add(ok, any, diff, db_cpu + rec_cpu);
        (r == "ppocr" ? rec.ppocr_frame_read : rec.tesseract_frame_read) = read;
        (r == "ppocr" ? rec.ppocr_ok : rec.tesseract_ok) = ok;
      } else {
        for (size_t j = 0; j < target.lines.size(); ++j) {
          std::string pred;
          if (j < target.line_quads.size()) {
            double best_iou = 0.3;
            for (size_t k = 0; k < db_quads.size() && k < reads.size(); ++k) {
              const double iou = QuadIoU(ToEval(db_quads[k]), ToEval(target.line_quads[j]));
              if (iou >= best_iou) {
                best_iou = iou;
                pred = reads[k];
              }
            }
          }
          line_samples["e2e_" + r].push_back({target.lines[j], pred});
        }
        const std::string plate_read = ReadsInside(target.plate_quad, db_quads, reads);
        TokenAcc& ta = token["e2e_" + r];
        ta.total += text::ComputeTokenCharacterAccuracy(absl::StrJoin(target.lines, " "), plate_read);
        ++ta.plates;
        ta.ms.push_back(db_cpu + rec_cpu);
        (r == "ppocr" ? rec.ppocr_frame_read : rec.tesseract_frame_read) = plate_read;
      }

      // True crops through the same rectification and recognizer.
      const double crop_cpu0 = ThreadCpuMs();
      absl::StatusOr<ocr::RecognizeResult> tr = pipeline.RecognizeRegions(f.bgr, true_line_quads, ro);
      const double crop_cpu = (ThreadCpuMs() - crop_cpu0) / std::max<size_t>(1, true_line_quads.size());
      stage_cpu["crop_" + r].push_back(crop_cpu);
      if (!tr.ok()) {
        notes.push_back(absl::StrCat("frame ", i, ": true crop ", r, ": ", tr.status().ToString()));
        continue;
      }
      const double crop_ms = tr->timings.recognize_ms / std::max<size_t>(1, true_line_quads.size());
      stage_ms["crop_" + r].push_back(crop_ms);
      if (room_mode) {
        const std::string read = CollapseWhitespace(tr->lines[0].text);
        if (hotel) room["crop_" + r].Add(read == target.lines[0], read == target.lines[0], diff, crop_cpu);
      } else {
        for (size_t j = 0; j < target.lines.size() && j < tr->lines.size(); ++j) {
          line_samples["crop_" + r].push_back({target.lines[j], CollapseWhitespace(tr->lines[j].text)});
        }
      }
    }

    // Inputs of the CLI baselines.
    if (cli) {
      const std::string fp = (scratch / "frames" / absl::StrFormat("frame_%04d.png", i)).string();
      if (!cv::imwrite(fp, f.bgr)) return absl::InternalError(absl::StrCat("cannot write ", fp));
      cli_frame_paths.push_back(fp);
      for (size_t j = 0; j < true_line_quads.size(); ++j) {
        absl::StatusOr<cv::Mat> crop = ocr::RectifyQuad(f.bgr, true_line_quads[j], {0.5f, 0, 4096});
        if (!crop.ok()) continue;
        const std::string lp =
            (scratch / "lines" / absl::StrFormat("frame_%04d_line%d.png", i, int(j))).string();
        if (!cv::imwrite(lp, *crop)) return absl::InternalError(absl::StrCat("cannot write ", lp));
        cli_line_paths.push_back(lp);
        cli_lines.push_back({i, j < target.lines.size() ? target.lines[j] : target.lines[0], room_mode, diff});
      }
      if (!room_mode) {
        absl::StatusOr<cv::Mat> crop = ocr::RectifyQuad(f.bgr, target.plate_quad, {0.1f, 0, 4096});
        // The same plate resampled to 240 px height (lines ~40-70 px, what
        // Tesseract reads best): paper 003's plates came from close-up photos.
        absl::StatusOr<cv::Mat> big = ocr::RectifyQuad(f.bgr, target.plate_quad, {0.1f, 240, 4096});
        if (crop.ok() && big.ok()) {
          const std::string pp = (scratch / "plates" / absl::StrFormat("frame_%04d.png", i)).string();
          const std::string pb = (scratch / "plates" / absl::StrFormat("frame_%04d_x.png", i)).string();
          if (!cv::imwrite(pp, *crop) || !cv::imwrite(pb, *big)) {
            return absl::InternalError(absl::StrCat("cannot write ", pp));
          }
          cli_plate_paths.push_back(pp);
          cli_plate_big_paths.push_back(pb);
          cli_plates.push_back({i, absl::StrJoin(target.lines, " ")});
        }
      }
    }
    records.push_back(std::move(rec));
    if ((i + 1) % 25 == 0 || i + 1 == gen.size()) {
      log("frame ", i + 1, "/", gen.size(), " (", absl::StrFormat("%.0f", MsSince(t_start) / 1000.0),
          " s)");
    }
  }

  // ---- CLI baselines on the same frames ----------------------------------
  std::map<std::string, double> cli_ms_per_image;
  if (cli) {
    log("tesseract CLI: --psm 3 on ", cli_frame_paths.size(), " frames");
    TesseractCliOptions o;
    o.psm = 3;
    o.tsv = true;
    absl::StatusOr<TesseractCliResult> r = RunTesseractCliOnFiles(cli_frame_paths, (scratch / "cli3").string(), o);
    if (!r.ok()) {
      notes.push_back(absl::StrCat("tesseract --psm 3: ", r.status().ToString()));
    } else {
      cli_ms_per_image["psm3_frame"] = r->MsPerImage();
      for (size_t i = 0; i < records.size(); ++i) {
        absl::StatusOr<DoorFrame> f = gen.Render(static_cast<int>(i));
        if (!f.ok()) return f.status();
        const FrameTruth truth = TruthOf(*f);
        const MatchResult m = MatchDetections(CliBoxes(r->lines[i]), truth.lines, truth.line_dc, 0.5);
        cli_det_all.Add(m, r->MsPerImage());
        cli_det_world[f->spec.world].Add(m, r->MsPerImage());
        const TextTruth& target = f->Target();
        const std::string out = CollapseWhitespace(r->texts[i]);
        records[i].cli_frame_read = out;
        const bool room_mode = target.lines.size() == 1 && DigitsOf(target.lines[0]) == target.lines[0];
        if (room_mode) {
          if (f->spec.world == "hotel5") {
            const bool ok = TokenDigitsEqual(out, target.lines[0]);
            room["cli_psm3"].Add(ok, ok, DifficultyName(f->spec.difficulty), r->MsPerImage());
          }
        } else {
          TokenAcc& ta = token["cli_psm3"];
          ta.total += text::ComputeTokenCharacterAccuracy(absl::StrJoin(target.lines, " "), out);
          ++ta.plates;
          ta.ms.push_back(r->MsPerImage());
        }
      }
    }
    log("tesseract CLI: --psm 7 on ", cli_line_paths.size(), " true line crops");
    o.psm = 7;
    o.tsv = false;
    r = RunTesseractCliOnFiles(cli_line_paths, (scratch / "cli7").string(), o);
    if (!r.ok()) {
      notes.push_back(absl::StrCat("tesseract --psm 7: ", r.status().ToString()));
    } else {
      cli_ms_per_image["psm7_crop"] = r->MsPerImage();
      for (size_t k = 0; k < cli_lines.size(); ++k) {
        const std::string out = CollapseWhitespace(r->texts[k]);
        const CliJobLine& job = cli_lines[k];
        if (job.room_number) {
          records[job.frame].cli_crop_read = out;
          if (records[job.frame].spec.world == "hotel5") {
            const bool ok = DigitsOf(out) == job.truth;
            room["cli_psm7"].Add(ok, ok, job.difficulty, r->MsPerImage());
          }
        } else {
          if (!records[job.frame].cli_crop_read.empty()) records[job.frame].cli_crop_read += " / ";
          records[job.frame].cli_crop_read += out;
          line_samples["cli_psm7"].push_back({job.truth, out});
        }
      }
    }
    if (!cli_plate_paths.empty()) {
      log("tesseract CLI: --psm 6 on ", cli_plate_paths.size(), " rectified office plates");
      o.psm = 6;
      r = RunTesseractCliOnFiles(cli_plate_paths, (scratch / "cli6").string(), o);
      if (!r.ok()) {
        notes.push_back(absl::StrCat("tesseract --psm 6: ", r.status().ToString()));
      } else {
        cli_ms_per_image["psm6_plate"] = r->MsPerImage();
        TokenAcc& ta = token["cli_psm6_plate"];
        for (size_t k = 0; k < cli_plates.size(); ++k) {
          ta.total += text::ComputeTokenCharacterAccuracy(cli_plates[k].reference,
                                                          CollapseWhitespace(r->texts[k]));
          ++ta.plates;
          ta.ms.push_back(r->MsPerImage());
        }
      }
      r = RunTesseractCliOnFiles(cli_plate_big_paths, (scratch / "cli6x").string(), o);
      if (!r.ok()) {
        notes.push_back(absl::StrCat("tesseract --psm 6 (upscaled): ", r.status().ToString()));
      } else {
        cli_ms_per_image["psm6_plate_240px"] = r->MsPerImage();
        TokenAcc& ta = token["cli_psm6_plate_big"];
        for (size_t k = 0; k < cli_plates.size(); ++k) {
          ta.total += text::ComputeTokenCharacterAccuracy(cli_plates[k].reference,
                                                          CollapseWhitespace(r->texts[k]));
          ++ta.plates;
          ta.ms.push_back(r->MsPerImage());
        }
      }
    }
  }

  // ---- Real data ---------------------------------------------------------
  const std::string data_dir = ResolveSharedDataDir(options.data_dir);
  struct CropSet {
    std::string name;
    int n = 0;
    std::map<std::string, std::vector<text::RecognitionSample>> samples;  // method -> samples
    std::map<std::string, double> ms;                                     // method -> ms per crop
  };
  std::vector<CropSet> crop_sets;
  struct IcdarResult {
    int images = 0, words = 0;
    std::map<std::string, DetectionTally> det;
    std::map<std::string, std::pair<int, int>> e2e;  // method -> (correct, counted detections)
    int cli_found = 0;
    DetectionTally cli_det;
  };
  std::optional<IcdarResult> icdar;
  std::string icdar_overlay_image;
  std::vector<Quad> icdar_overlay_truth, icdar_overlay_det;
  std::vector<std::string> icdar_overlay_reads;
  std::string icdar_overlay_banner;
  auto read_crops = [&](const std::string& name, std::vector<datasets::WordLabel> labels) {
    CropSet set;
    set.name = name;
    std::vector<std::string> paths;
    std::map<std::string, double> total_ms;
    for (size_t k = 0; k < labels.size(); ++k) {
      const cv::Mat img = cv::imread(labels[k].image_path, cv::IMREAD_COLOR);
      if (img.empty()) {
        notes.push_back(absl::StrCat(name, ": cannot read ", labels[k].image_path));
        continue;
      }
      ++set.n;
      paths.push_back(labels[k].image_path);
      for (const std::string& r : kRecs) {
        const auto t0 = Clock::now();
        absl::StatusOr<ocr::RecognizedText> t =
            r == "ppocr" ? (*ppocr)->Recognize(img, {}) : (*tess)->Recognize(img, {});
        total_ms[r] += MsSince(t0);
        set.samples[r].push_back({AlnumFold(labels[k].text), t.ok() ? AlnumFold(t->text) : ""});
      }
      if ((k + 1) % 500 == 0) log(name, ": ", k + 1, "/", labels.size());
    }
    for (const std::string& r : kRecs) set.ms[r] = set.n ? total_ms[r] / set.n : 0;
    if (cli && !paths.empty()) {
      TesseractCliOptions o;
      o.psm = 7;
      absl::StatusOr<TesseractCliResult> res = RunTesseractCliOnFiles(paths, (scratch / name).string(), o);
      if (!res.ok()) {
        notes.push_back(absl::StrCat(name, ": tesseract CLI: ", res.status().ToString()));
      } else {
        size_t k = 0;
        for (const text::RecognitionSample& s : set.samples["ppocr"]) {
          set.samples["cli_psm7"].push_back({s.truth, AlnumFold(res->texts[k++])});
        }
        set.ms["cli_psm7"] = res->MsPerImage();
      }
    }
    crop_sets.push_back(std::move(set));
  };
  if (!options.real_data) {
    notes.push_back("real data skipped (--skip_real)");
  } else if (data_dir.empty() || !fs::is_directory(data_dir)) {
    notes.push_back(absl::StrCat("real data folder '", data_dir, "' not found: IIIT5K, word crops and ICDAR 2015 skipped"));
  } else {
    // IIIT 5K-Word.
    const std::string tags = (fs::path(data_dir) / "iiit5k" / "test.tags").string();
    if (options.limit_iiit5k == 0) {
      notes.push_back("IIIT5K skipped (--limit_iiit5k 0)");
    } else if (!fs::exists(tags)) {
      notes.push_back(absl::StrCat("IIIT5K not found (", tags, "): skipped"));
    } else {
      absl::StatusOr<std::vector<datasets::WordLabel>> labels = datasets::ReadIiit5kTags(tags);
      if (!labels.ok()) {
        notes.push_back(absl::StrCat("IIIT5K: ", labels.status().ToString()));
      } else {
        if (static_cast<int>(labels->size()) > options.limit_iiit5k) labels->resize(options.limit_iiit5k);
        log("IIIT5K: ", labels->size(), " crops");
        read_crops("iiit5k", std::move(*labels));
      }
    }
    // mmocr word crops.
    const std::string wl = (fs::path(data_dir) / "word_crops_mmocr" / "old_label.txt").string();
    if (!fs::exists(wl)) {
      notes.push_back(absl::StrCat("word_crops_mmocr not found (", wl, "): skipped"));
    } else {
      absl::StatusOr<std::vector<datasets::WordLabel>> labels = datasets::ReadMmocrWordLabels(wl);
      if (!labels.ok()) {
        notes.push_back(absl::StrCat("word_crops_mmocr: ", labels.status().ToString()));
      } else {
        read_crops("word_crops_mmocr", std::move(*labels));
      }
    }
    // ICDAR 2015 toy.
    const fs::path ic = fs::path(data_dir) / "icdar2015_toy_mmocr";
    if (!fs::is_directory(ic / "annotations" / "test")) {
      notes.push_back(absl::StrCat("icdar2015_toy_mmocr not found (", ic.string(), "): skipped"));
    } else {
      absl::StatusOr<std::vector<datasets::IcdarImage>> images = datasets::ReadIcdar2015Folder(
          (ic / "annotations" / "test").string(), (ic / "imgs" / "test").string());
      if (!images.ok()) {
        notes.push_back(absl::StrCat("icdar2015_toy_mmocr: ", images.status().ToString()));
      } else {
        log("ICDAR 2015 toy: ", images->size(), " images");
        IcdarResult res;
        std::vector<std::string> paths;
        std::vector<std::vector<std::string>> care_words;
        for (const datasets::IcdarImage& im : *images) {
          const cv::Mat bgr = cv::imread(im.image_path, cv::IMREAD_COLOR);
          if (bgr.empty()) {
            notes.push_back(absl::StrCat("cannot read ", im.image_path));
            continue;
          }
          ++res.images;
          paths.push_back(im.image_path);
          std::vector<EvalQuad> care, dc;
          std::vector<std::string> words;
          std::vector<Quad> care_quads;
          for (const datasets::IcdarWord& w : im.words) {
            EvalQuad q;
            for (int k = 0; k < 4; ++k) q[k] = cv::Point2f(w.corners_px[k].x(), w.corners_px[k].y());
            if (w.dont_care) {
              dc.push_back(q);
            } else {
              care.push_back(q);
              care_quads.push_back({q[0], q[1], q[2], q[3]});
              words.push_back(w.transcription);
            }
          }
          res.words += static_cast<int>(care.size());
          care_words.push_back(words);
          std::vector<Quad> db_quads;
          for (auto& [name, det] : detectors) {
            std::vector<Quad> quads;
            double ms = 0;
            if (det == nullptr) {
              ocr::ReadOptions ro;
              ro.detector = "db";
              absl::StatusOr<ocr::DetectResult> r = pipeline.Detect(bgr, ro);
              if (r.ok()) {
                quads = ToQuads(r->regions);
                ms = r->timings.detect_ms;
              }
              db_quads = quads;
            } else {
              const auto t0 = Clock::now();
              absl::StatusOr<std::vector<ocr::TextRegion>> r;
              try {
                r = det->Detect(bgr);
              } catch (const cv::Exception& e) {
                r = absl::InternalError(e.what());
              }
              ms = MsSince(t0);
              if (r.ok()) quads = ToQuads(*r);
            }
            res.det[name].Add(MatchDetections(ToEval(quads), care, dc, 0.5), ms);
          }
          const MatchResult m = MatchDetections(ToEval(db_quads), care, dc, 0.5);
          for (const std::string& r : kRecs) {
            if (db_quads.empty()) continue;
            ocr::ReadOptions ro;
            ro.recognizer = r;
            absl::StatusOr<ocr::RecognizeResult> rr = pipeline.RecognizeRegions(bgr, db_quads, ro);
            if (!rr.ok()) continue;
            auto& [correct, counted] = res.e2e[r];
            std::vector<std::string> reads;
            for (size_t d = 0; d < db_quads.size(); ++d) {
              reads.push_back(CollapseWhitespace(rr->lines[d].text));
              if (m.detection_to_truth[d] == MatchResult::kIgnored) continue;
              ++counted;
              if (m.detection_to_truth[d] >= 0 &&
                  AlnumFold(rr->lines[d].text) == AlnumFold(words[m.detection_to_truth[d]]) &&
                  !AlnumFold(words[m.detection_to_truth[d]]).empty()) {
                ++correct;
              }
            }
            if (r == "ppocr" && icdar_overlay_image.empty() && !care.empty()) {
              icdar_overlay_image = im.image_path;
              icdar_overlay_truth = care_quads;
              icdar_overlay_det = db_quads;
              icdar_overlay_reads = reads;
              icdar_overlay_banner = absl::StrCat("truth: ", absl::StrJoin(words, " "));
            }
          }
        }
        if (cli && !paths.empty()) {
          TesseractCliOptions o;
          o.psm = 3;
          o.tsv = true;
          absl::StatusOr<TesseractCliResult> r = RunTesseractCliOnFiles(paths, (scratch / "icdar").string(), o);
          if (r.ok()) {
            for (size_t k = 0; k < paths.size(); ++k) {
              std::set<std::string> tokens;
              for (absl::string_view t : absl::StrSplit(r->texts[k], absl::ByAnyChar(" \n"), absl::SkipEmpty())) {
                tokens.insert(AlnumFold(std::string(t)));
              }
              for (const std::string& w : care_words[k]) res.cli_found += tokens.count(AlnumFold(w)) > 0;
            }
            res.cli_det.frames = static_cast<int>(paths.size());
            for (size_t k = 0; k < paths.size(); ++k) res.cli_det.boxes += r->lines[k].size();
            res.cli_det.ms.push_back(r->MsPerImage());
          } else {
            notes.push_back(absl::StrCat("icdar tesseract CLI: ", r.status().ToString()));
          }
        }
        icdar = std::move(res);
      }
    }
  }

  // ---- Overlays ----------------------------------------------------------
  {
    std::vector<int> chosen;
    auto first = [&](const std::string& world, sim::Difficulty d, bool want_failure) {
      for (size_t i = 0; i < records.size(); ++i) {
        const FrameRecord& r = records[i];
        if (r.spec.world != world || r.spec.difficulty != d) continue;
        if (want_failure && world == "hotel5" && (r.ppocr_ok && r.tesseract_ok)) continue;
        if (std::find(chosen.begin(), chosen.end(), int(i)) != chosen.end()) continue;
        return static_cast<int>(i);
      }
      return -1;
    };
    const int max_overlays = std::clamp(options.overlays, 0, 8);
    const int sim_overlays = std::max(0, max_overlays - (icdar_overlay_image.empty() ? 0 : 1));
    const std::vector<std::tuple<std::string, sim::Difficulty, bool>> wanted = {
        {"hotel5", sim::Difficulty::kEasy, false},   {"office", sim::Difficulty::kEasy, false},
        {"hotel5", sim::Difficulty::kHard, true},    {"office", sim::Difficulty::kHard, false},
        {"hotel5", sim::Difficulty::kMedium, false}, {"office", sim::Difficulty::kMedium, false},
        {"hotel5", sim::Difficulty::kHard, false},   {"office", sim::Difficulty::kHard, false}};
    for (const auto& [w, d, fail] : wanted) {
      if (static_cast<int>(chosen.size()) >= sim_overlays) break;
      int i = first(w, d, fail);
      if (i < 0 && fail) i = first(w, d, false);
      if (i >= 0) chosen.push_back(i);
    }
    for (int i : chosen) {
      absl::StatusOr<DoorFrame> f = gen.Render(i);
      if (!f.ok()) return f.status();
      const FrameRecord& r = records[i];
      std::vector<Quad> truth_quads;
      for (const TextTruth& t : f->texts) {
        if (!t.care) continue;
        for (const Quad& q : t.line_quads) truth_quads.push_back(q);
        if (t.line_quads.empty()) truth_quads.push_back(t.plate_quad);
      }
      const cv::Mat img = DrawOverlay(
          f->bgr, truth_quads, r.db_quads, r.ppocr_reads, absl::StrCat("truth: ", r.truth),
          absl::StrCat("PP-OCR: ", r.ppocr_frame_read.empty() ? "-" : r.ppocr_frame_read,
                       " | Tesseract: ", r.tesseract_frame_read.empty() ? "-" : r.tesseract_frame_read),
          f->Target().plate_quad);
      const std::string name = absl::StrFormat("overlay_%s_%s_%04d.png", r.spec.world,
                                               DifficultyName(r.spec.difficulty), i);
      if (!cv::imwrite((out_dir / name).string(), img)) {
        return absl::InternalError(absl::StrCat("cannot write ", (out_dir / name).string()));
      }
      summary.overlay_paths.push_back(name);
    }
    if (!icdar_overlay_image.empty() && max_overlays > 0) {
      const cv::Mat bgr = cv::imread(icdar_overlay_image, cv::IMREAD_COLOR);
      const cv::Mat img = DrawOverlay(bgr, icdar_overlay_truth, icdar_overlay_det, icdar_overlay_reads,
                                      icdar_overlay_banner.substr(0, 90), "red: DB boxes with PP-OCR reads");
      const std::string name = "overlay_icdar2015_" + fs::path(icdar_overlay_image).stem().string() + ".png";
      if (cv::imwrite((out_dir / name).string(), img)) summary.overlay_paths.push_back(name);
    }
  }

  // ---- frames.tsv ----------------------------------------------------------
  {
    std::string tsv =
        "frame\tworld\tdoor\tdifficulty\tview\tstandoff_m\tview_angle_deg\ttruth\tdb_boxes\t"
        "ppocr_read\tppocr_ok\ttesseract_read\ttesseract_ok\tcli_psm3_frame\tcli_psm7_crop\n";
    for (size_t i = 0; i < records.size(); ++i) {
      const FrameRecord& r = records[i];
      absl::StrAppend(&tsv, i, "\t", r.spec.world, "\t", r.spec.door_id, "\t",
                      DifficultyName(r.spec.difficulty), "\t", r.spec.view, "\t",
                      F2d(r.spec.standoff_m), "\t", F1d(r.spec.view_angle_deg), "\t", TsvCell(r.truth),
                      "\t", r.db_quads.size(), "\t", TsvCell(r.ppocr_frame_read), "\t", r.ppocr_ok,
                      "\t", TsvCell(r.tesseract_frame_read), "\t", r.tesseract_ok, "\t",
                      TsvCell(r.cli_frame_read.substr(0, 200)), "\t", TsvCell(r.cli_crop_read), "\n");
    }
    if (absl::Status s = WriteFile((out_dir / "frames.tsv").string(), tsv); !s.ok()) return s;
  }

  // ---- Report ------------------------------------------------------------
  summary.seconds = MsSince(t_start) / 1000.0;
  std::string md;
  absl::StrAppend(&md, "# signmap OCR evaluation\n\n");
  absl::StrAppend(&md, "Command: `", options.command_line.empty() ? "signmap eval ocr" : options.command_line,
                  "`  \nRuntime: ", absl::StrFormat("%.0f", summary.seconds), " s on one thread ",
                  "(cv::setNumThreads(1), OMP_THREAD_LIMIT=", omp ? omp : "unset", "); seed ",
                  options.seed, "; models ", model_dir, "\n\n");
  {
    absl::StrAppend(&md, "## Data\n\n", summary.frames,
                    " simulator door-area frames (640x480, fx = fy = 525; paper 000: 150 images from "
                    "30 door areas, five per door from different perspectives). Each plated door is seen "
                    "from up to ", frame_options.views_per_door,
                    " viewpoints: standoff 0.8–1.6 m, view angle ±35° from the plate normal "
                    "(lateral and longitudinal offset), pan jitter ±10°, tilt jitter ±3°, robot heading "
                    "either way along the wall; every target plate is ≥ 90 % visible and inside the "
                    "image. Ground truth: the renderer's plate corners and the true lines; per-line quads "
                    "come from the plate layout (the plate texture drawn as the renderer draws it, ink "
                    "rows per line, padded by 12 % of the line height, mapped through the plate "
                    "homography).\n\n");
    Table t{{"world", "easy", "medium", "hard", "total"}, {}};
    for (const std::string w : {"hotel5", "office"}) {
      int total = 0;
      std::vector<std::string> row = {w};
      for (const std::string d : {"easy", "medium", "hard"}) {
        const int n = frames_per_cell[absl::StrCat(w, "/", d)];
        total += n;
        row.push_back(absl::StrCat(n));
      }
      row.push_back(absl::StrCat(total));
      t.rows.push_back(row);
    }
    absl::StrAppend(&md, t.Render(), "\n");
  }

  // Table 1.
  {
    absl::StrAppend(&md,
                    "## Paper 000 Table 1 — average detected boxes per image\n\n"
                    "Boxes per frame on all door-area frames (hotel5 = the paper's hotel corridor). "
                    "Precision / recall / F1 at IoU ≥ 0.5, one-to-one greedy matching, against the true "
                    "text lines of every plate and sign that is ≥ 50 % visible, inside the image and "
                    "has lines ≥ 6 px tall (the doorplate detector finds plates: against the true "
                    "plates). Detections mostly on a partly visible plate are ignored. Baseline: the "
                    "text lines of `tesseract frame.png - --psm 3` (TSV).\n\n");
    const std::map<std::string, std::string> paper = {{"morph", "7.4"}, {"mser", "9.2"},
                                                      {"mser_nms", "6.9"}, {"db", "1.1 (\"Ours\", cloud deep learning)"}};
    const std::map<std::string, std::string> label = {
        {"morph", "Morphological"}, {"mser", "MSER"}, {"mser_nms", "MSER + NMS"},
        {"patch_lr", "Patch LR (paper 001)"}, {"doorplate", "Doorplate filter (paper 003)"},
        {"db", "PP-OCRv4 DB (deep)"}, {kCandidate, "Patch LR, retrained on sim frames"}};
    Table t{{"method", "paper 000", "signmap hotel5", "signmap office", "signmap all", "precision",
             "recall", "F1", "P / R / F1 at IoU ≥ 0.3", "median ms/frame (wall)", "median CPU ms/frame"},
            {}};
    for (const auto& [name, det] : detectors) {
      const DetectionTally& a = det_all[name];
      auto pit = paper.find(name);
      auto lit = label.find(name);
      t.rows.push_back({lit != label.end() ? lit->second : name, pit != paper.end() ? pit->second : "—",
                        F2d(det_world[name]["hotel5"].BoxesPerFrame()),
                        F2d(det_world[name]["office"].BoxesPerFrame()), F2d(a.BoxesPerFrame()),
                        F3d(a.Precision()), F3d(a.Recall()), F3d(a.F1()),
                        absl::StrCat(F2d(det_all30[name].Precision()), " / ", F2d(det_all30[name].Recall()), " / ",
                                     F2d(det_all30[name].F1())),
                        F1d(Median(a.ms)), F1d(Median(det_cpu[name]))});
      summary.boxes_per_frame[name] = a.BoxesPerFrame();
      summary.detection_f1[name] = a.F1();
    }
    if (cli_det_all.frames > 0) {
      t.rows.push_back({"baseline: tesseract CLI --psm 3 lines", "—",
                        F2d(cli_det_world["hotel5"].BoxesPerFrame()),
                        F2d(cli_det_world["office"].BoxesPerFrame()), F2d(cli_det_all.BoxesPerFrame()),
                        F3d(cli_det_all.Precision()), F3d(cli_det_all.Recall()), F3d(cli_det_all.F1()), "—",
                        F1d(Median(cli_det_all.ms)) + " (batch mean)", "—"});
      summary.boxes_per_frame["tesseract_cli_psm3"] = cli_det_all.BoxesPerFrame();
    }
    absl::StrAppend(&md, t.Render(), "\nGoal (issue 3): ≤ 1.5 boxes per frame with the deployed detector (db): ",
                    det_all.count("db") ? (det_all["db"].BoxesPerFrame() <= 1.5 ? "**met**" : "**not met**") : "n/a",
                    " (", det_all.count("db") ? F2d(det_all["db"].BoxesPerFrame()) : "—", ").\n\n");
    // Paper 001 Table I for reference (patch-level in the paper, box-level here).
    absl::StrAppend(&md, "Paper 001 Table I reports patch-level precision / recall 0.73 / 0.80 (test) for its "
                         "classifier; the patch LR row above is box-level, a stricter measure.\n\n");
  }
  if (!options.patch_lr_candidate.empty()) {
    const DetectionTally& b = det_all["patch_lr"];
    const DetectionTally& a = det_all[kCandidate];
    Table t{{"patch LR weights", "boxes/frame hotel5", "boxes/frame office", "boxes/frame all", "precision", "recall", "F1", "F1 at IoU ≥ 0.3", "median CPU ms/frame"}, {}};
    t.rows.push_back({"shipped (libs/ocr/models/patch_lr_v1.txt)", F2d(det_world["patch_lr"]["hotel5"].BoxesPerFrame()),
                      F2d(det_world["patch_lr"]["office"].BoxesPerFrame()), F2d(b.BoxesPerFrame()), F3d(b.Precision()),
                      F3d(b.Recall()), F3d(b.F1()), F3d(det_all30["patch_lr"].F1()), F1d(Median(det_cpu["patch_lr"]))});
    t.rows.push_back({Cell(absl::StrCat("retrained: ", fs::path(options.patch_lr_candidate).filename().string())),
                      F2d(det_world[kCandidate]["hotel5"].BoxesPerFrame()),
                      F2d(det_world[kCandidate]["office"].BoxesPerFrame()), F2d(a.BoxesPerFrame()),
                      F3d(a.Precision()), F3d(a.Recall()), F3d(a.F1()), F3d(det_all30[kCandidate].F1()),
                      F1d(Median(det_cpu[kCandidate]))});
    absl::StrAppend(&md, "## Patch LR classifier before / after retraining on simulator frames\n\n",
                    "Retrained with `signmap eval textdet-list --out DIR --frames 174 --seed 1001` then "
                    "`signmap-train-textdet train --list=DIR/list.txt --out=WEIGHTS` (text-line quads from "
                    "the plate layout, signs included). Both weights on the same evaluation frames (seed ",
                    options.seed, "; the retraining frames use another seed). The decision uses the "
                    "box-level F1 at IoU ≥ 0.5.\n\n",
                    t.Render(), "\nBox-level F1 ", a.F1() > b.F1() ? "improves" : "does not improve",
                    " (", F3d(b.F1()), " → ", F3d(a.F1()), ")",
                    a.F1() > b.F1() ? ": the retrained weights qualify to replace the shipped ones.\n\n"
                                    : ": keep the shipped weights.\n\n");
  }

  // Table 2.
  {
    absl::StrAppend(&md,
                    "## Paper 000 Table 2 — room numbers read exactly (hotel5)\n\n"
                    "Digits-only reading. End to end: DB detector → rectify (quiet zone 0.15 × height) → "
                    "recognizer on every DB box; the frame's reading is its most confident non-empty "
                    "line and is right when it equals the plate's number (\"any line\" = some line "
                    "equals it). True crop: the same recognizer on the true plate line. Baselines: "
                    "`tesseract frame.png - --psm 3` (right when some token's digits equal the number) "
                    "and `tesseract crop.png - --psm 7` on the true line crop padded by half its height "
                    "(its digits equal the number).\n\n");
    Table t{{"method", "recognitions", "correct", "accuracy", "any line", "easy", "medium", "hard",
             "median CPU ms (CLI: wall)"},
            {}};
    t.rows.push_back({"paper 000: Tesseract", "150", "83", "55.3 %", "—", "—", "—", "—", "—"});
    t.rows.push_back({"paper 000: Ours (cloud deep learning)", "150", "148", "98.7 %", "—", "—", "—", "—", "—"});
    const std::vector<std::pair<std::string, std::string>> methods = {
        {"e2e_tesseract", "signmap: DB → Tesseract (9 binarizations, digits)"},
        {"e2e_ppocr", "signmap: DB → PP-OCRv4 (digits)"},
        {"crop_tesseract", "signmap: true crop → Tesseract (digits)"},
        {"crop_ppocr", "signmap: true crop → PP-OCRv4 (digits)"},
        {"cli_psm3", "baseline: tesseract CLI --psm 3, whole frame"},
        {"cli_psm7", "baseline: tesseract CLI --psm 7, true crop"}};
    for (const auto& [key, lab] : methods) {
      if (!room.count(key)) continue;
      const RoomAcc& a = room[key];
      t.rows.push_back({lab, absl::StrCat(a.n), absl::StrCat(a.correct), Pct(a.Accuracy()),
                        key.rfind("e2e", 0) == 0 ? Pct(a.n ? double(a.any) / a.n : 0) : "—", a.ByDiff("easy"),
                        a.ByDiff("medium"), a.ByDiff("hard"), F1d(Median(a.ms))});
      summary.room_number_accuracy[key] = a.Accuracy();
    }
    const double best = std::max(room["e2e_ppocr"].Accuracy(), room["e2e_tesseract"].Accuracy());
    absl::StrAppend(&md, t.Render(), "\nGoal (issue 3): room numbers read exactly on ≥ 98.7 % of hotel5 door-area frames: ",
                    best >= 0.987 ? "**met**" : "**not met**", " (best end-to-end ", Pct(best), ").\n\n");
  }

  // Latency.
  {
    summary.median_frame_ms_ppocr = Median(stage_ms["frame_ppocr"]);
    summary.median_frame_ms_tesseract = Median(stage_ms["frame_tesseract"]);
    summary.median_frame_cpu_ms_ppocr = Median(stage_cpu["frame_ppocr"]);
    summary.median_frame_cpu_ms_tesseract = Median(stage_cpu["frame_tesseract"]);
    Table t{{"stage (one thread)", "median wall ms", "p90 wall ms", "median CPU ms", "p90 CPU ms", "samples"}, {}};
    const std::vector<std::pair<std::string, std::string>> stages = {
        {"render", "render a frame (simulator, not part of OCR)"},
        {"detect_db", "detect: DB at 640x480"},
        {"recognize_tesseract", "recognize all DB boxes: Tesseract"},
        {"recognize_ppocr", "recognize all DB boxes: PP-OCRv4"},
        {"frame_tesseract", "door-area frame total: DB + Tesseract"},
        {"frame_ppocr", "door-area frame total: DB + PP-OCRv4"},
        {"crop_tesseract", "one true line crop: Tesseract"},
        {"crop_ppocr", "one true line crop: PP-OCRv4"}};
    for (const auto& [key, lab] : stages) {
      const std::vector<double>& v = stage_ms[key];
      const std::vector<double>& c = stage_cpu[key];
      t.rows.push_back({lab, F1d(Median(v)), F1d(Percentile(v, 90)), c.empty() ? "—" : F1d(Median(c)),
                        c.empty() ? "—" : F1d(Percentile(c, 90)), absl::StrCat(v.size())});
    }
    for (const auto& [key, ms] : cli_ms_per_image) {
      t.rows.push_back({absl::StrCat("baseline tesseract CLI ", key, " (batch wall time / images)"), F1d(ms), "—", "—", "—", "—"});
    }
    const double best = std::min(summary.median_frame_ms_ppocr, summary.median_frame_ms_tesseract);
    const double best_cpu = std::min(summary.median_frame_cpu_ms_ppocr, summary.median_frame_cpu_ms_tesseract);
    double load[3] = {0, 0, 0};
    const bool have_load = getloadavg(load, 3) == 3;
    absl::StrAppend(&md, "## Per-stage latency\n\n",
                    "Wall time and CPU time of the evaluation thread (all OCR work runs on it). On a "
                    "shared machine the CPU time is the cost on one core; the wall time includes "
                    "waiting for the CPU", have_load ? absl::StrFormat(" (load average %.1f / %.1f / %.1f on %d cores at the end of the run)", load[0], load[1], load[2], cv::getNumberOfCPUs()) : "", ".\n\n",
                    t.Render(),
                    "\nGoal (issue 3): median ≤ 150 ms per door-area frame on one core: CPU time ",
                    best_cpu <= 150 ? "**met**" : "**not met**", " (DB + Tesseract ",
                    F1d(summary.median_frame_cpu_ms_tesseract), " ms, DB + PP-OCRv4 ",
                    F1d(summary.median_frame_cpu_ms_ppocr), " ms); wall time ",
                    best <= 150 ? "met" : "not met", " (", F1d(summary.median_frame_ms_tesseract), " / ",
                    F1d(summary.median_frame_ms_ppocr), " ms).\n\n");
  }

  // Table II.
  {
    absl::StrAppend(&md,
                    "## Paper 001 Table II — accuracy within edit distance 0 / 1 / 2\n\n"
                    "Office target plates, every line (room number and name), case and whitespace "
                    "layout ignored. Paper 001: Tesseract with nine binarizations on 50 hand-cropped "
                    "nameplates and 896 ICDAR 2003 words. The real word crops (IIIT5K, mmocr) are "
                    "compared case-insensitively on letters and digits only (the IIIT5K convention).\n\n");
    std::vector<std::pair<std::string, std::string>> cols = {
        {"crop_tesseract", "office true crop: Tesseract"}, {"crop_ppocr", "office true crop: PP-OCRv4"},
        {"cli_psm7", "office true crop: CLI --psm 7"},     {"e2e_tesseract", "office DB → Tesseract"},
        {"e2e_ppocr", "office DB → PP-OCRv4"}};
    Table t{{"edit distance", "paper: nameplates", "paper: ICDAR '03"}, {}};
    std::vector<text::EditDistanceAccuracy> accs;
    for (const auto& [key, lab] : cols) {
      if (!line_samples.count(key)) continue;
      t.header.push_back(absl::StrCat(lab, " (n=", line_samples[key].size(), ")"));
      absl::StatusOr<text::EditDistanceAccuracy> a = text::ComputeEditDistanceAccuracy(line_samples[key], 2);
      accs.push_back(a.ok() ? *a : text::EditDistanceAccuracy{});
    }
    for (const CropSet& s : crop_sets) {
      for (const std::string m : {"tesseract", "ppocr", "cli_psm7"}) {
        if (!s.samples.count(m)) continue;
        t.header.push_back(absl::StrCat(s.name, ": ", m == std::string("cli_psm7") ? "CLI --psm 7" : kRecLabel.at(m),
                                        " (n=", s.n, ")"));
        absl::StatusOr<text::EditDistanceAccuracy> a =
            text::ComputeEditDistanceAccuracy(s.samples.at(m), 2, text::NormalizeOptions::Verbatim());
        accs.push_back(a.ok() ? *a : text::EditDistanceAccuracy{});
      }
    }
    const char* paper_np[] = {"66 %", "76 %", "80 %"};
    const char* paper_ic[] = {"59 %", "66 %", "72 %"};
    for (int k = 0; k <= 2; ++k) {
      std::vector<std::string> row = {absl::StrCat(k), paper_np[k], paper_ic[k]};
      for (const auto& a : accs) row.push_back(Pct(a.Accuracy(k)));
      t.rows.push_back(row);
    }
    absl::StrAppend(&md, t.Render(), "\n");
    // Real-crop summary with timings.
    if (!crop_sets.empty()) {
      Table rt{{"data set", "crops", "method", "exact (case-insensitive, alphanumeric)", "mean edit distance", "ms per crop"}, {}};
      for (const CropSet& s : crop_sets) {
        for (const std::string m : {"tesseract", "ppocr", "cli_psm7"}) {
          if (!s.samples.count(m)) continue;
          absl::StatusOr<text::EditDistanceAccuracy> a =
              text::ComputeEditDistanceAccuracy(s.samples.at(m), 2, text::NormalizeOptions::Verbatim());
          rt.rows.push_back({s.name, absl::StrCat(s.n),
                             m == std::string("cli_psm7") ? "baseline: tesseract CLI --psm 7" : absl::StrCat("signmap ", kRecLabel.at(m)),
                             a.ok() ? Pct(a->Accuracy(0)) : "—", a.ok() ? F2d(a->MeanDistance()) : "—",
                             s.ms.count(m) ? F1d(s.ms.at(m)) : "—"});
        }
      }
      absl::StrAppend(&md, "### Real word crops\n\n", rt.Render(), "\n");
    }
  }

  // Paper 003.
  {
    absl::StrAppend(&md,
                    "## Paper 003 Tables 1–2 — token-level character accuracy (office plates)\n\n"
                    "Paper 003 §4.3: the reference is split into tokens at blanks; a reference token "
                    "that equals some output token earns its characters plus one for the blank, "
                    "otherwise nothing. Reference = the target plate's lines joined by blanks. "
                    "signmap: the end-to-end reads whose centre lies in the true plate, top to bottom. "
                    "Baselines: `tesseract plate.png - --psm 6` on the rectified true plate (paper 003's "
                    "protocol: plates cut out and rectified) and `--psm 3` on the whole frame.\n\n");
    const text::TokenCharacterAccuracy example = text::ComputeTokenCharacterAccuracy(
        "P 0.20 Labor Robotik u. Bildverarbeitung Bereich Allgemeine Mikroinformatik Fachbereich Informatik",
        "Labor Robotik u. Bildverarbeitun Bereich Allgemeine Nlikroinformatik Fachbereich Informatik");
    Table t{{"OCR engine", "plates", "correct / total characters", "result", "ms per plate (signmap: CPU, CLI: wall)"}, {}};
    t.rows.push_back({"paper 003 Table 2 worked example (computed now)", "1",
                      absl::StrCat(example.correct_characters, " / ", example.total_characters),
                      Pct(example.Accuracy()) + " (paper: 59.6 %)", "—"});
    t.rows.push_back({"paper 003: Abbyy FineReader 8", "46", "—", "73.81 %", "3430"});
    t.rows.push_back({"paper 003: OCRopus 0.3.1", "46", "—", "45.53 %", "930"});
    t.rows.push_back({"paper 003: Tesseract 2.04 (grey)", "46", "—", "49.41 %", "480"});
    const std::vector<std::pair<std::string, std::string>> methods = {
        {"e2e_tesseract", "signmap: DB → Tesseract"},
        {"e2e_ppocr", "signmap: DB → PP-OCRv4"},
        {"cli_psm6_plate", "baseline: tesseract CLI --psm 6, rectified true plate"},
        {"cli_psm6_plate_big", "baseline: tesseract CLI --psm 6, rectified true plate resampled to 240 px height"},
        {"cli_psm3", "baseline: tesseract CLI --psm 3, whole frame"}};
    for (const auto& [key, lab] : methods) {
      if (!token.count(key)) continue;
      const TokenAcc& a = token[key];
      t.rows.push_back({lab, absl::StrCat(a.plates),
                        absl::StrCat(a.total.correct_characters, " / ", a.total.total_characters),
                        Pct(a.total.Accuracy()), F1d(Median(a.ms))});
    }
    absl::StrAppend(&md, t.Render(), "\n");
  }

  // Real data: ICDAR.
  if (icdar) {
    absl::StrAppend(&md, "## ICDAR 2015 (mmocr toy subset): detection and end to end\n\n", icdar->images,
                    " images, ", icdar->words,
                    " legible words (\"###\" regions are don't-care). IoU ≥ 0.5 against word quads; the "
                    "detectors find lines, so a box spanning two words counts as a false positive and two "
                    "misses.\n\n");
    Table t{{"detector", "boxes/image", "precision", "recall", "F1", "median ms/image"}, {}};
    for (const auto& [name, det] : detectors) {
      const DetectionTally& a = icdar->det[name];
      t.rows.push_back({name, F2d(a.BoxesPerFrame()), F3d(a.Precision()), F3d(a.Recall()), F3d(a.F1()),
                        F1d(Median(a.ms))});
    }
    if (icdar->cli_det.frames > 0) {
      t.rows.push_back({"baseline: tesseract CLI --psm 3 lines", F2d(icdar->cli_det.BoxesPerFrame()), "—", "—", "—",
                        F1d(Mean(icdar->cli_det.ms))});
    }
    absl::StrAppend(&md, t.Render(), "\n");
    Table e{{"end to end", "words read right", "recall", "precision"}, {}};
    for (const std::string& r : kRecs) {
      const auto& [c, n] = icdar->e2e[r];
      e.rows.push_back({absl::StrCat("DB → ", kRecLabel.at(r)), absl::StrCat(c, " / ", icdar->words),
                        Pct(icdar->words ? double(c) / icdar->words : 0), Pct(n ? double(c) / n : 0)});
    }
    if (cli) {
      e.rows.push_back({"baseline: tesseract CLI --psm 3 (word found among output tokens)",
                        absl::StrCat(icdar->cli_found, " / ", icdar->words),
                        Pct(icdar->words ? double(icdar->cli_found) / icdar->words : 0), "—"});
    }
    absl::StrAppend(&md, e.Render(), "\nA word is read right when the matched detection's text equals it "
                                     "(case-insensitive, letters and digits only).\n\n");
  }

  // Overlays.
  if (!summary.overlay_paths.empty()) {
    absl::StrAppend(&md, "## Examples\n\nGreen: true text lines; red: DB boxes, their PP-OCRv4 read to the "
                         "right; top left: the target plate magnified; bottom: the truth and the frame's "
                         "reading by each recognizer.\n\n");
    for (const std::string& p : summary.overlay_paths) absl::StrAppend(&md, "![", p, "](", p, ")\n\n");
  }
  absl::StrAppend(&md, "## Files\n\n- `frames.tsv`: every frame's viewpoint, truth and reads.\n"
                       "- `scratch/`: the PNGs and list files given to the tesseract CLI.\n\n");
  if (!notes.empty()) {
    absl::StrAppend(&md, "## Notes\n\n");
    for (size_t k = 0; k < notes.size() && k < 40; ++k) absl::StrAppend(&md, "- ", Cell(notes[k]), "\n");
    if (notes.size() > 40) absl::StrAppend(&md, "- … ", notes.size() - 40, " more\n");
    absl::StrAppend(&md, "\n");
  }
  summary.report_path = (out_dir / "report.md").string();
  if (absl::Status s = WriteFile(summary.report_path, md); !s.ok()) return s;
  log("wrote ", summary.report_path, " (", absl::StrFormat("%.0f", summary.seconds), " s)");
  return summary;
}

}  // namespace signmap::eval
