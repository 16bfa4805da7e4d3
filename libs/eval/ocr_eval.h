// `signmap eval ocr`: the OCR tables of papers 000, 001 and 003 reproduced in
// one run on simulator door-area frames (door_frames.h) and, when present,
// on the shared real data (IIIT 5K-Word, mmocr word crops, ICDAR 2015 toy),
// with the plain `tesseract` command-line tool as the baseline on the same
// images (issue 3, "Evaluation"). Writes <out_dir>/report.md, example
// overlays <out_dir>/overlay_*.png and the per-frame reads
// <out_dir>/frames.tsv.
//
// What is measured (the report repeats it):
//   Detection     every detector of the registry on every frame: boxes per
//                 frame (paper 000 Table 1), precision / recall / F1 at
//                 IoU >= 0.5 against the true text lines (the doorplate
//                 detector, which finds plates, against the true plates),
//                 median ms per frame. Baseline: the text lines of
//                 `tesseract frame.png - --psm 3` (TSV).
//   Engines       the service's configuration (services/ocr/main.cc
//                 defaults): DB at 480x352, the pipeline's default
//                 rectification; DB at 640x480 (the evaluation's former
//                 size) as an extra detector row and room-number row.
//   Room numbers  hotel5 frames, digits-only: DB detector -> rectify ->
//                 Tesseract (signmap's, paper 001 binarizations) or PP-OCR;
//                 the frame's reading is its most confident non-empty line
//                 and is right when it equals the plate's number (paper 000
//                 Table 2). Also both recognizers on the true plate crop, and
//                 the baselines `tesseract frame - --psm 3` (right when a
//                 token's digits equal the number) and `tesseract crop -
//                 --psm 7` on the true crop padded by half its height.
//   Lines         office target plates, every line (number, name): accuracy
//                 within edit distance 0/1/2 (paper 001 Table II), case and
//                 whitespace layout ignored; on true line crops and end to
//                 end (the DB line with the highest IoU >= 0.3 with the true
//                 line; none = empty read).
//   Plates        office target plates: paper 003's token-level character
//                 accuracy of the whole plate text, end to end (the reads
//                 whose centre lies in the plate, top to bottom) and for the
//                 baselines `--psm 6` on the rectified true plate (paper
//                 003's protocol) and `--psm 3` on the frame.
//   Latency       per stage on one thread (cv::setNumThreads(1),
//                 OMP_THREAD_LIMIT=1): detect, recognize, total per frame,
//                 as wall time and as the thread's CPU time (the cost on
//                 one core when the machine is shared).
//
// Thread safety: RunOcrEvaluation uses the process-wide OpenCV thread count;
// run one at a time.
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace signmap::eval {

struct OcrEvalOptions {
  std::string out_dir;  // created; report.md, overlay_*.png, frames.tsv
  int frames = 348;     // door-area frames (>= 1); 348 = 58 plated doors x 6 views
  uint64_t seed = 1;
  // IIIT 5K-Word crops to read (the first N of test.tags); 0 skips IIIT5K.
  int limit_iiit5k = 3000;
  // Folder with iiit5k/, word_crops_mmocr/, icdar2015_toy_mmocr/; empty =
  // $SIGNMAP_SHARED_DATA_DIR, else the build's SIGNMAP_SHARED_DATA_DIR.
  // Missing folders are skipped with a note in the report.
  std::string data_dir;
  bool real_data = true;
  std::string model_dir;  // PP-OCR models; empty = ResolveModelDir()
  // DB network input of the evaluated pipeline [px, multiples of 32]: the
  // service's defaults (services/ocr/main.cc --db_input_width_px /
  // --db_input_height_px), so the figures are what a user of the service gets.
  int db_input_width_px = 480;
  int db_input_height_px = 352;
  // The DB detector's second look at plates the first pass missed
  // (ocr::DbSecondLookOptions; on in the service, --db_second_look).
  bool db_second_look = true;
  // Also run DB at 640x480 (detection row, DB 640x480 -> PP-OCR room-number
  // row; ~+190 ms CPU per frame). Ignored when the pipeline already uses 640x480.
  bool db_compare_640x480 = true;
  // Write <out_dir>/misses/miss_*.png: every hotel5 room-number miss of
  // DB -> PP-OCR with its cause.
  bool miss_overlays = true;
  // Detectors for the detection table (registry names).
  std::vector<std::string> detectors = {"morph", "mser", "mser_nms", "patch_lr", "doorplate", "db"};
  // Optional second patch_lr weights file, compared with the shipped ones
  // ("patch_lr before/after" table, paper 001 retrained on simulator frames).
  std::string patch_lr_candidate;
  bool tesseract_cli = true;  // the CLI baselines (skipped with a note if not installed)
  int overlays = 6;           // example overlay PNGs (0..8)
  std::ostream* log = nullptr;  // progress; null = quiet
  // The command line to print in the report.
  std::string command_line;
};

// Headline figures (also in the report), for tests and the CLI's summary.
struct OcrEvalSummary {
  std::string report_path;
  int frames = 0;
  int hotel5_frames = 0;
  int office_frames = 0;
  double seconds = 0.0;
  // Detector name -> average boxes per frame / F1 (all frames).
  std::map<std::string, double> boxes_per_frame;
  std::map<std::string, double> detection_f1;
  // Detector -> world ("hotel5", "office") -> detector boxes (lines) / boxes
  // grouped into plate-level blocks, per frame.
  std::map<std::string, std::map<std::string, double>> boxes_per_frame_world;
  std::map<std::string, std::map<std::string, double>> blocks_per_frame_world;
  // Method -> room-number exact accuracy on hotel5 in [0, 1].
  std::map<std::string, double> room_number_accuracy;
  // Method -> difficulty ("easy", "medium", "hard") -> accuracy in [0, 1].
  std::map<std::string, std::map<std::string, double>> room_number_accuracy_by_difficulty;
  double median_frame_ms_ppocr = 0.0;      // DB + PP-OCR per door-area frame
  double median_frame_ms_tesseract = 0.0;  // DB + Tesseract
  double median_frame_cpu_ms_ppocr = 0.0;      // the same in thread CPU time
  double median_frame_cpu_ms_tesseract = 0.0;
  // The service's read alone (decode a JPEG + ReadSigns with DB + PP-OCR,
  // one frame after another, nothing else in between): the latency goal's
  // measure. Thread CPU / wall time per door-area frame [ms], all frames.
  double median_service_read_cpu_ms = 0.0;
  double median_service_read_ms = 0.0;
  std::vector<std::string> overlay_paths;
  std::vector<std::string> notes;  // skipped parts, warnings
};

// Runs everything and writes the report. Errors: INVALID_ARGUMENT for bad
// options; NOT_FOUND (with the scripts/setup.sh hint) when the PP-OCR
// models are missing; INTERNAL when the output cannot be written.
absl::StatusOr<OcrEvalSummary> RunOcrEvaluation(const OcrEvalOptions& options);

// The shared data folder RunOcrEvaluation uses for `flag_value`.
std::string ResolveSharedDataDir(const std::string& flag_value);

}  // namespace signmap::eval
