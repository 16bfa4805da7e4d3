// RunOcrEvaluation: checks the options, loads the engines and runs the
// stages in order (ocr_eval_internal.h lists the files of each stage).
#include "libs/eval/ocr_eval.h"

#include <algorithm>
#include <cstdlib>
#include <opencv2/core/utility.hpp>

#include "absl/strings/str_format.h"
#include "libs/eval/ocr_eval_internal.h"
#include "libs/ocr/model_paths.h"
#include "libs/sim/builtin_worlds.h"

#ifndef SIGNMAP_EVAL_DEFAULT_DATA_DIR
#define SIGNMAP_EVAL_DEFAULT_DATA_DIR ""
#endif

namespace signmap::eval {

std::string ResolveSharedDataDir(const std::string& flag_value) {
  if (!flag_value.empty()) return flag_value;
  if (const char* env = std::getenv("SIGNMAP_SHARED_DATA_DIR"); env != nullptr && *env) return env;
  return SIGNMAP_EVAL_DEFAULT_DATA_DIR;
}

absl::StatusOr<OcrEvalSummary> RunOcrEvaluation(const OcrEvalOptions& options) {
  using namespace internal;  // NOLINT: the stages of this function
  const auto t_start = Clock::now();
  const Logger log(options.log);
  if (options.out_dir.empty()) return absl::InvalidArgumentError("out_dir: must be set");
  if (options.frames < 1) return absl::InvalidArgumentError("frames: must be >= 1");
  if (options.limit_iiit5k < 0) return absl::InvalidArgumentError("limit_iiit5k: must be >= 0");
  if (options.db_input_width_px < 32 || options.db_input_height_px < 32 ||
      options.db_input_width_px % 32 != 0 || options.db_input_height_px % 32 != 0) {
    return absl::InvalidArgumentError(absl::StrCat("db_input_width_px/db_input_height_px: must be multiples of 32, got ",
                                                   options.db_input_width_px, "x", options.db_input_height_px));
  }
  if (std::find(options.detectors.begin(), options.detectors.end(), "db") == options.detectors.end()) {
    return absl::InvalidArgumentError("detectors: must include \"db\" (the end-to-end reads use it)");
  }
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", options.out_dir, ": ", ec.message()));
  const fs::path out_dir(options.out_dir);
  const fs::path scratch = out_dir / "scratch";
  fs::remove_all(scratch, ec);
  fs::remove_all(out_dir / "misses", ec);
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

  log("models: ", ocr::ResolveModelDir(options.model_dir));
  absl::StatusOr<EvalEngines> engines = CreateEvalEngines(options, &notes);
  if (!engines.ok()) return engines.status();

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

  SimTallies tallies;
  CliInputs cli;
  if (absl::Status s = RunSimFrames(*engines, gen, scratch, log, t_start, &tallies, &cli, &summary); !s.ok()) {
    return s;
  }
  if (absl::Status s = RunServiceReadPass(*engines, gen, log, &tallies); !s.ok()) return s;
  if (engines->cli) {
    if (absl::Status s = RunCliBaselines(gen, cli, scratch, log, &tallies, &notes); !s.ok()) return s;
  }
  const RealResults real = RunRealData(*engines, options, scratch, log, &notes);

  if (absl::Status s = WriteOverlays(options, gen, tallies, real, out_dir, &summary); !s.ok()) return s;
  if (absl::Status s = WriteFramesTsv(tallies, out_dir); !s.ok()) return s;

  summary.seconds = MsSince(t_start) / 1000.0;
  ReportContext context;
  context.options = &options;
  context.engines = &*engines;
  context.gen = &gen;
  context.omp_thread_limit = omp ? omp : "unset";
  const std::string md = RenderReport(context, tallies, real, &summary);
  summary.report_path = (out_dir / "report.md").string();
  if (absl::Status s = WriteFile(summary.report_path, md); !s.ok()) return s;
  log("wrote ", summary.report_path, " (", absl::StrFormat("%.0f", summary.seconds), " s)");
  return summary;
}

}  // namespace signmap::eval
