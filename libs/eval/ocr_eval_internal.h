// Internal to `signmap eval ocr` (ocr_eval.h): the stages of
// RunOcrEvaluation and the state they share. Not a public API.
//
//   ocr_eval.cc              options, engines, the stage sequence
//   ocr_eval_common.cc       formatting, quads, accumulators (this header)
//   ocr_eval_detection.cc    engines and every detector on one image
//   ocr_eval_recognition.cc  both recognizers on one frame (end to end, true crops)
//   ocr_eval_frames.cc       the simulator frame loop and the tesseract CLI baselines
//   ocr_eval_real.cc         IIIT5K, mmocr word crops, ICDAR 2015 toy
//   ocr_eval_overlays.cc     overlay pictures and frames.tsv
//   ocr_eval_report.cc       report.md: data, Table 1, Table 2, latency
//   ocr_eval_report_tables.cc  report.md: Table II, paper 003, ICDAR
//
// Thread safety: one evaluation at a time (process-wide OpenCV threads).
#pragma once

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "libs/common/thread_cpu_time.h"
#include "libs/eval/door_frames.h"
#include "libs/eval/eval_metrics.h"
#include "libs/eval/ocr_eval.h"
#include "libs/eval/tesseract_cli.h"
#include "libs/ocr/ocr_pipeline.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/tesseract_recognizer.h"
#include "libs/text/metrics.h"

namespace signmap::eval::internal {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using ocr::Quad;

// ---- Formatting and small helpers (ocr_eval_common.cc) -------------------
double MsSince(Clock::time_point t0);
// ThreadCpuMs() (libs/common/thread_cpu_time.h): with one OpenCV thread and
// OMP_THREAD_LIMIT=1 all OCR work runs on the calling thread, so its CPU
// time is the cost on one core even when the machine is shared.
std::string Pct(double x);  // "12.3 %"
std::string F1d(double x);
std::string F2d(double x);
std::string F3d(double x);
std::string Cell(const std::string& s);     // Markdown-safe table cell
std::string TsvCell(const std::string& s);  // no tabs or line breaks

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string Render() const;  // Markdown
};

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

absl::Status WriteFile(const std::string& path, const std::string& content);

EvalQuad ToEval(const Quad& q);
std::vector<EvalQuad> ToEval(const std::vector<Quad>& quads);
std::vector<Quad> ToQuads(const std::vector<ocr::TextRegion>& regions);
cv::Point2f Centre(const Quad& q);
bool InsideQuad(const Quad& q, cv::Point2f p);
// Word-crop normalisation (IIIT5K protocol: case-insensitive, letters and
// digits only).
std::string AlnumFold(const std::string& s);
// True when some whitespace token of `output` has exactly the digits `number`.
bool TokenDigitsEqual(const std::string& output, const std::string& number);
// A room-number plate: one line of digits only (hotel5).
bool IsRoomNumberTarget(const TextTruth& target);

// The recognizers compared, and their report labels.
const std::vector<std::string>& Recognizers();  // {"tesseract", "ppocr"}
std::string RecognizerLabel(const std::string& r);
// Table name of the optional second patch_lr weights.
inline constexpr char kCandidate[] = "patch_lr (retrained)";
// Table name of the extra DB detector at the evaluation's old 640x480 input.
inline constexpr char kDbLarge[] = "db_640x480";

// ---- Accumulators ----------------------------------------------------------
// Room-number reading of one method.
struct RoomAcc {
  int n = 0, correct = 0, any = 0;
  std::map<std::string, std::pair<int, int>> by_difficulty;  // name -> (n, correct)
  std::vector<double> ms;
  void Add(bool ok, bool any_ok, const std::string& difficulty, double m);
  double Accuracy() const { return n ? double(correct) / n : 0.0; }
  std::string ByDiff(const std::string& d) const;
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
  int db_blocks = 0;                                      // db_quads grouped into blocks
  std::vector<std::string> ppocr_reads, tesseract_reads;  // per DB quad
  std::string ppocr_frame_read, tesseract_frame_read;     // room-number frames
  bool ppocr_ok = false, tesseract_ok = false;
  std::string cli_frame_read, cli_crop_read;
  int target_lines = 0;
  // Room-number frames: why the PP-OCR reading failed (ClassifyMiss), "" if right.
  std::string ppocr_miss;
};

struct FrameTruth {
  std::vector<EvalQuad> lines, line_dc, plates, plate_dc;
};
FrameTruth TruthOf(const DoorFrame& f);

std::vector<EvalQuad> CliBoxes(const std::vector<CliLine>& lines);

// Reads of the regions whose centre lies in `plate`, top to bottom.
std::string ReadsInside(const Quad& plate, const std::vector<Quad>& quads,
                        const std::vector<std::string>& reads);

// Everything measured on the simulator frames.
struct SimTallies {
  std::map<std::string, DetectionTally> det_all, det_all30;  // IoU >= 0.5 / >= 0.3
  std::map<std::string, std::map<std::string, DetectionTally>> det_world;
  // Detector boxes grouped into plate-level blocks (GroupIntoBlocks with the
  // pipeline's block_gap_ratio): detector -> world -> (frames, blocks).
  std::map<std::string, std::map<std::string, std::pair<int, long long>>> blocks_world;
  DetectionTally cli_det_all;
  std::map<std::string, DetectionTally> cli_det_world;
  std::map<std::string, RoomAcc> room;  // method -> accuracy on hotel5
  std::map<std::string, std::vector<text::RecognitionSample>> line_samples;  // office lines
  std::map<std::string, TokenAcc> token;                                     // office plates
  std::map<std::string, std::vector<double>> stage_ms, stage_cpu, det_cpu;
  std::map<std::string, int> frames_per_cell;  // "world/difficulty"
  // Room-number misses of e2e_ppocr: "difficulty/cause" -> count.
  std::map<std::string, int> misses;
  std::vector<FrameRecord> records;
  std::map<std::string, double> cli_ms_per_image;
  // The service's read alone (ocr_eval_latency.cc): hotel5 room-number
  // frames (n, read exactly).
  std::pair<int, int> service_read_hotel5{0, 0};
};

// Inputs of the tesseract CLI baselines, written during the frame loop.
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
struct CliInputs {
  std::vector<CliJobLine> lines;
  std::vector<std::string> line_paths, frame_paths, plate_paths, plate_big_paths;
  std::vector<CliJobPlate> plates;
};

// ---- Engines and detection (ocr_eval_detection.cc) ---------------------------
struct NamedDetector {
  std::string name;
  // Null = the pipeline's "db" detector (the service's configuration).
  std::unique_ptr<ocr::TextDetector> detector;
};

struct EvalEngines {
  std::string model_dir;
  // DB at the service's input size + both recognizers, the service's rectification.
  std::unique_ptr<ocr::OcrPipeline> pipeline;
  // Stand-alone recognizers for word crops (no rectification margin).
  std::unique_ptr<ocr::TesseractRecognizer> tesseract;
  std::unique_ptr<ocr::PpocrRecognizer> ppocr;
  std::vector<NamedDetector> detectors;  // the detection table, in order
  cv::Size db_input_size;                // of the pipeline's DB detector [px]
  std::string db_config;                 // e.g. "480x352 + second look 224x160"
  bool cli = false;                      // the tesseract CLI baselines run
};

absl::StatusOr<EvalEngines> CreateEvalEngines(const OcrEvalOptions& options,
                                              std::vector<std::string>* notes);

struct DetectorOutput {
  std::vector<Quad> quads;
  double ms = 0.0;      // wall
  double cpu_ms = 0.0;  // thread CPU
};

// Every detector of `engines` on `bgr`, in order. A failing detector gives
// no boxes and, when `notes` is set, a note starting with `where`.
std::vector<DetectorOutput> RunDetectors(const EvalEngines& engines, const cv::Mat& bgr,
                                         const std::string& where,
                                         std::vector<std::string>* notes);

// Detection tallies of one simulator frame (Table 1 and the block counts).
void TallyDetections(const EvalEngines& engines, const std::vector<DetectorOutput>& outputs,
                     const FrameTruth& truth, const std::string& world, SimTallies* tallies);

// ---- Recognition (ocr_eval_recognition.cc) -----------------------------------
struct FrameDetections {
  std::vector<Quad> db_quads;  // the pipeline's DB (service configuration)
  double db_ms = 0.0, db_cpu_ms = 0.0;
  std::optional<std::vector<Quad>> db_large_quads;  // kDbLarge, when evaluated
  double db_large_cpu_ms = 0.0;
};

// Both recognizers end to end on the DB boxes and on the true crops of
// frame `index`; fills `record` and `tallies`.
void RecognizeFrame(const EvalEngines& engines, const DoorFrame& frame, int index,
                    const FrameDetections& detections, FrameRecord* record,
                    SimTallies* tallies, std::vector<std::string>* notes);

// ---- Frames and CLI baselines (ocr_eval_frames.cc) ---------------------------
absl::Status RunSimFrames(const EvalEngines& engines, const DoorFrameGenerator& gen,
                          const fs::path& scratch, const Logger& log, Clock::time_point t_start,
                          SimTallies* tallies, CliInputs* cli, OcrEvalSummary* summary);
absl::Status RunCliBaselines(const DoorFrameGenerator& gen, const CliInputs& cli,
                             const fs::path& scratch, const Logger& log, SimTallies* tallies,
                             std::vector<std::string>* notes);

// ---- The service's read alone (ocr_eval_latency.cc) ------------------------
// Every frame again: JPEG q85, decoded and read by the pipeline's ReadSigns
// with the service's options, nothing else in between; fills
// stage_ms/stage_cpu "service_read" and "service_read_<world>" and
// service_read_hotel5.
absl::Status RunServiceReadPass(const EvalEngines& engines, const DoorFrameGenerator& gen,
                                const Logger& log, SimTallies* tallies);

// ---- Real data (ocr_eval_real.cc) --------------------------------------------
struct CropSet {
  std::string name;
  int n = 0;
  std::map<std::string, std::vector<text::RecognitionSample>> samples;  // method -> samples
  std::map<std::string, double> ms;                                     // method -> ms per crop
};
struct IcdarResult {
  int images = 0, words = 0;
  std::map<std::string, DetectionTally> det;
  std::map<std::string, std::pair<int, int>> e2e;  // method -> (correct, counted detections)
  int cli_found = 0;
  DetectionTally cli_det;
};
struct RealResults {
  std::vector<CropSet> crop_sets;
  std::optional<IcdarResult> icdar;
  std::string icdar_overlay_image;
  std::vector<Quad> icdar_overlay_truth, icdar_overlay_det;
  std::vector<std::string> icdar_overlay_reads;
  std::string icdar_overlay_banner;
};
RealResults RunRealData(const EvalEngines& engines, const OcrEvalOptions& options,
                        const fs::path& scratch, const Logger& log,
                        std::vector<std::string>* notes);

// ---- Output (ocr_eval_overlays.cc, ocr_eval_report.cc) -----------------------
absl::Status WriteOverlays(const OcrEvalOptions& options, const DoorFrameGenerator& gen,
                           const SimTallies& tallies, const RealResults& real,
                           const fs::path& out_dir, OcrEvalSummary* summary);
absl::Status WriteFramesTsv(const SimTallies& tallies, const fs::path& out_dir);

struct ReportContext {
  const OcrEvalOptions* options = nullptr;
  const EvalEngines* engines = nullptr;
  const DoorFrameGenerator* gen = nullptr;
  std::string omp_thread_limit;  // "unset" when not set
};
// Renders report.md and fills the summary's headline figures.
std::string RenderReport(const ReportContext& context, SimTallies& tallies,
                         const RealResults& real, OcrEvalSummary* summary);
// Sections of RenderReport in ocr_eval_report_tables.cc.
void AppendTableII(SimTallies& tallies, const RealResults& real, std::string* md);
void AppendPaper003(SimTallies& tallies, std::string* md);
void AppendIcdar(const ReportContext& context, const RealResults& real, std::string* md);

}  // namespace signmap::eval::internal
