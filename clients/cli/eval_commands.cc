#include "clients/cli/eval_commands.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "clients/cli/args.h"
#include "libs/eval/door_frames.h"
#include "libs/eval/map_eval.h"
#include "libs/eval/ocr_eval.h"
#include "libs/sim/recorder.h"
#include "libs/slam_eval/slam_eval.h"

namespace signmap::cli {
namespace {

int UsageError(std::ostream& err, const std::string& cmd, const std::string& msg) {
  err << "signmap eval " << cmd << ": " << msg << "\n\n" << EvalUsage();
  return kExitUsage;
}

int Failure(std::ostream& err, const std::string& cmd, const absl::Status& s) {
  err << "signmap eval " << cmd << ": " << s.ToString() << "\n";
  return kExitError;
}

// See RunEval's comment. Returns only when no re-exec happened.
void EnsureOmpThreadLimit(const std::vector<std::string>& args, std::ostream& err) {
  if (std::getenv("OMP_THREAD_LIMIT") != nullptr) return;
  ::setenv("OMP_THREAD_LIMIT", "1", 1);
  std::vector<std::string> argv_s = {"signmap", "eval"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv("/proc/self/exe", argv.data());
  err << "signmap eval: could not re-exec with OMP_THREAD_LIMIT=1; Tesseract timings will be "
         "inflated (set it yourself)\n";
}

int CmdOcr(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args = Args::Parse(argv,
                          {"out", "frames", "seed", "limit_iiit5k", "data_dir", "model_dir",
                           "patch_lr_candidate", "overlays", "db_input_width_px", "db_input_height_px", "detectors"},
                          {"skip_real", "no_tesseract_cli", "no_db_640x480", "no_miss_overlays"});
  if (!args.ok()) return UsageError(err, "ocr", std::string(args.status().message()));
  eval::OcrEvalOptions o;
  auto outdir = args->Required("out");
  if (!outdir.ok()) return UsageError(err, "ocr", std::string(outdir.status().message()));
  o.out_dir = *outdir;
  auto frames = args->Integer("frames", o.frames);
  auto seed = args->Integer("seed", static_cast<long long>(o.seed));
  auto limit = args->Integer("limit_iiit5k", o.limit_iiit5k);
  auto overlays = args->Integer("overlays", o.overlays);
  auto db_w = args->Integer("db_input_width_px", o.db_input_width_px);
  auto db_h = args->Integer("db_input_height_px", o.db_input_height_px);
  for (const auto* v : {&frames, &seed, &limit, &overlays, &db_w, &db_h}) {
    if (!v->ok()) return UsageError(err, "ocr", std::string(v->status().message()));
  }
  if (*frames < 1 || *frames > 100000) return UsageError(err, "ocr", "--frames: must be in [1, 100000]");
  if (*seed < 0) return UsageError(err, "ocr", "--seed: must be >= 0");
  if (*limit < 0) return UsageError(err, "ocr", "--limit_iiit5k: must be >= 0");
  for (const auto& [flag, v] : {std::pair{"--db_input_width_px", *db_w}, std::pair{"--db_input_height_px", *db_h}}) {
    if (v < 32 || v > 4096 || v % 32 != 0) {
      return UsageError(err, "ocr", absl::StrCat(flag, ": must be a multiple of 32 in [32, 4096]"));
    }
  }
  o.frames = static_cast<int>(*frames);
  o.seed = static_cast<uint64_t>(*seed);
  o.limit_iiit5k = static_cast<int>(*limit);
  o.overlays = static_cast<int>(*overlays);
  o.db_input_width_px = static_cast<int>(*db_w);
  o.db_input_height_px = static_cast<int>(*db_h);
  o.db_compare_640x480 = !args->Has("no_db_640x480");
  o.miss_overlays = !args->Has("no_miss_overlays");
  o.data_dir = args->GetOr("data_dir", "");
  o.model_dir = args->GetOr("model_dir", "");
  o.patch_lr_candidate = args->GetOr("patch_lr_candidate", "");
  if (args->Has("detectors")) {
    o.detectors = absl::StrSplit(args->GetOr("detectors", ""), ',', absl::SkipEmpty());
    if (o.detectors.empty()) return UsageError(err, "ocr", "--detectors: empty list");
  }
  o.real_data = !args->Has("skip_real");
  o.tesseract_cli = !args->Has("no_tesseract_cli");
  o.log = &err;
  o.command_line = absl::StrCat("signmap eval ocr ", absl::StrJoin(argv, " "));
  absl::StatusOr<eval::OcrEvalSummary> s = eval::RunOcrEvaluation(o);
  if (!s.ok()) return Failure(err, "ocr", s.status());
  out << "report: " << s->report_path << "\n"
      << absl::StrFormat("frames: %d (hotel5 %d, office %d), %.0f s\n", s->frames, s->hotel5_frames,
                         s->office_frames, s->seconds);
  for (const auto& [name, v] : s->boxes_per_frame) {
    out << absl::StrFormat("boxes/frame %-20s %.2f\n", name, v);
  }
  for (const auto& [name, worlds] : s->blocks_per_frame_world) {
    out << absl::StrFormat("blocks/frame %-19s hotel5 %.2f office %.2f\n", name, worlds.at("hotel5"),
                           worlds.at("office"));
  }
  for (const auto& [name, v] : s->room_number_accuracy) {
    out << absl::StrFormat("hotel5 room numbers %-16s %.1f %%", name, 100 * v);
    if (auto it = s->room_number_accuracy_by_difficulty.find(name);
        it != s->room_number_accuracy_by_difficulty.end()) {
      for (const auto& [d, a] : it->second) out << absl::StrFormat("  %s %.1f %%", d, 100 * a);
    }
    out << "\n";
  }
  out << absl::StrFormat("median per frame: DB+Tesseract %.0f ms CPU (%.0f wall), DB+PP-OCR %.0f ms CPU (%.0f wall)\n",
                         s->median_frame_cpu_ms_tesseract, s->median_frame_ms_tesseract,
                         s->median_frame_cpu_ms_ppocr, s->median_frame_ms_ppocr);
  out << absl::StrFormat("median per frame, the service's read alone (JPEG + DB + PP-OCR): %.0f ms CPU (%.0f wall)\n",
                         s->median_service_read_cpu_ms, s->median_service_read_ms);
  for (const std::string& n : s->notes) out << "note: " << n << "\n";
  return kExitOk;
}

int CmdMap(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args = Args::Parse(argv,
                          {"out", "worlds", "difficulty", "rate_hz", "seed", "poses", "max_frames",
                           "max_distance_m", "model_dir", "opencv_threads"},
                          {"no_png"});
  if (!args.ok()) return UsageError(err, "map", std::string(args.status().message()));
  eval::MapEvalOptions o;
  auto outdir = args->Required("out");
  if (!outdir.ok()) return UsageError(err, "map", std::string(outdir.status().message()));
  o.out_dir = *outdir;
  const std::string worlds = args->GetOr("worlds", "hotel5,office");
  std::vector<std::string> world_list = absl::StrSplit(worlds, ',', absl::SkipEmpty());
  if (world_list.empty()) return UsageError(err, "map", "--worlds: empty");
  o.worlds = world_list;
  auto difficulty = sim::ParseDifficulty(args->GetOr("difficulty", "medium"));
  if (!difficulty.ok()) return UsageError(err, "map", absl::StrCat("--difficulty: ", std::string(difficulty.status().message())));
  o.run.difficulty = *difficulty;
  auto rate = args->Double("rate_hz", o.run.rate_hz);
  auto maxd = args->Double("max_distance_m", 0.0);
  auto seed = args->Integer("seed", static_cast<long long>(o.run.seed));
  auto frames = args->Integer("max_frames", 0);
  auto threads = args->Integer("opencv_threads", o.opencv_threads);
  if (!rate.ok()) return UsageError(err, "map", std::string(rate.status().message()));
  if (!maxd.ok()) return UsageError(err, "map", std::string(maxd.status().message()));
  for (const auto* v : {&seed, &frames, &threads}) {
    if (!v->ok()) return UsageError(err, "map", std::string(v->status().message()));
  }
  if (*seed < 0) return UsageError(err, "map", "--seed: must be >= 0");
  if (*frames < 0 || *frames > 1000000) return UsageError(err, "map", "--max_frames: must be in [0, 1000000]");
  if (*threads < 0 || *threads > 64) return UsageError(err, "map", "--opencv_threads: must be in [0, 64]");
  o.run.rate_hz = *rate;
  o.run.max_distance_m = *maxd;
  o.run.seed = static_cast<uint64_t>(*seed);
  o.run.max_frames = static_cast<int>(*frames);
  o.opencv_threads = static_cast<int>(*threads);
  const std::string poses = args->GetOr("poses", "slam");
  if (poses == "slam") {
    o.poses = eval::PoseSource::kSlam;
  } else if (poses == "truth") {
    o.poses = eval::PoseSource::kTruth;
  } else {
    return UsageError(err, "map", "--poses: must be slam or truth");
  }
  o.model_dir = args->GetOr("model_dir", "");
  o.write_png = !args->Has("no_png");
  o.run.log = &err;
  o.log = &err;
  o.command_line = absl::StrCat("signmap eval map ", absl::StrJoin(argv, " "));
  absl::StatusOr<eval::MapEvalSummary> s = eval::RunMapEvaluation(o);
  if (!s.ok()) return Failure(err, "map", s.status());
  out << "report: " << s->report_path << "\n" << absl::StrFormat("wall time: %.0f s\n", s->seconds);
  for (const eval::MapVariant& v : s->variants) {
    auto acc = [](const eval::CategoryScore& c) {
      if (c.truth_total == 0) return std::string("string    - user    -");
      return absl::StrFormat("string %3.0f%% user %3.0f%%", 100 * c.StringAccuracy(),
                             100 * c.UserAccuracy());
    };
    out << absl::StrFormat("%-8s %-5s %-9s obs %4d landmarks %4d  numbers %s  names %s\n", v.world,
                           eval::PoseSourceName(v.poses), eval::EndGapReadingName(v.reading),
                           v.observations, v.landmarks_incremental, acc(v.incremental.numbers),
                           acc(v.incremental.names));
  }
  out << s->recommendation << "\n";
  return kExitOk;
}

int CmdTextdetList(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args = Args::Parse(argv, {"out", "frames", "seed"}, {});
  if (!args.ok()) return UsageError(err, "textdet-list", std::string(args.status().message()));
  auto outdir = args->Required("out");
  if (!outdir.ok()) return UsageError(err, "textdet-list", std::string(outdir.status().message()));
  auto frames = args->Integer("frames", 174);
  auto seed = args->Integer("seed", 1001);
  if (!frames.ok()) return UsageError(err, "textdet-list", std::string(frames.status().message()));
  if (!seed.ok()) return UsageError(err, "textdet-list", std::string(seed.status().message()));
  if (*frames < 1 || *seed < 0) return UsageError(err, "textdet-list", "--frames >= 1, --seed >= 0");
  eval::DoorFrameOptions o;
  o.seed = static_cast<uint64_t>(*seed);
  o.views_per_door = static_cast<int>((*frames + 57) / 58);
  o.max_frames = static_cast<int>(*frames);
  auto gen = eval::DoorFrameGenerator::Create(o);
  if (!gen.ok()) return Failure(err, "textdet-list", gen.status());
  int n = 0;
  if (absl::Status s = eval::WriteTextdetList(**gen, *outdir, &n); !s.ok()) {
    return Failure(err, "textdet-list", s);
  }
  out << "wrote " << n << " frames and " << *outdir << "/list.txt\n";
  return kExitOk;
}


// `signmap eval slam` (issue 5 "Evaluation"): libs/slam_eval/slam_eval.h.
int CmdSlam(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args = Args::Parse(argv, {"data", "out", "parts"}, {"quick"});
  if (!args.ok()) return UsageError(err, "slam", std::string(args.status().message()));
  slam_eval::SlamEvalOptions o;
  auto outdir = args->Required("out");
  if (!outdir.ok()) return UsageError(err, "slam", std::string(outdir.status().message()));
  o.out_dir = *outdir;
  o.data_dir = args->GetOr("data", slam_eval::DefaultDataDir());
  if (args->Has("parts")) {
    std::vector<std::string> parts = absl::StrSplit(args->GetOr("parts", ""), ',', absl::SkipEmpty());
    if (parts.empty()) return UsageError(err, "slam", "--parts: empty list");
    o.parts = parts;
  }
  o.quick = args->Has("quick");
  o.log = &err;
  o.command_line = absl::StrCat("signmap eval slam ", absl::StrJoin(argv, " "));
  absl::StatusOr<slam_eval::SlamEvalSummary> s = slam_eval::RunSlamEvaluation(o);
  if (!s.ok()) {
    if (absl::IsInvalidArgument(s.status())) {
      return UsageError(err, "slam", std::string(s.status().message()));
    }
    return Failure(err, "slam", s.status());
  }
  for (const std::string& skipped : s->skipped) out << "skipped: " << skipped << "\n";
  out << "report: " << s->report_path << "\n" << absl::StrFormat("wall time: %.0f s\n", s->seconds);
  return kExitOk;
}

}  // namespace

std::string EvalUsage() {
  return "signmap eval commands:\n"
         "  ocr --out DIR [--frames N=348] [--seed S=1] [--limit_iiit5k N=3000]\n"
         "      [--data_dir DIR] [--model_dir DIR] [--patch_lr_candidate WEIGHTS]\n"
         "      [--overlays N=6] [--skip_real] [--no_tesseract_cli]\n"
         "      [--db_input_width_px W=480] [--db_input_height_px H=352] [--no_db_640x480]\n"
         "      [--no_miss_overlays] [--detectors morph,mser,mser_nms,patch_lr,doorplate,db]\n"
         "      the OCR tables of papers 000 (Tables 1-2), 001 (Table II) and 003\n"
         "      (Tables 1-2) on simulator door-area frames (hotel5, office; easy,\n"
         "      medium, hard) and the shared real data, with the tesseract CLI as\n"
         "      baseline; writes DIR/report.md, DIR/overlay_*.png, DIR/frames.tsv,\n"
         "      DIR/misses/*.png. DB runs at the ocr-service's default input (480x352);\n"
         "      640x480 is an extra row unless --no_db_640x480\n"
         "  map --out DIR [--worlds hotel5,office] [--difficulty medium] [--rate_hz 3]\n"
         "      [--seed 1] [--poses slam|truth] [--max_frames N] [--max_distance_m M]\n"
         "      [--model_dir DIR] [--opencv_threads 1] [--no_png]\n"
         "      paper 001's string- and user-level map accuracy (Tables III-IV) from\n"
         "      simulator mapping runs through the real OCR (DB + PP-OCRv4), SLAM or\n"
         "      true poses, both merge end-gap readings; writes DIR/report.md and a\n"
         "      PNG per map\n"
  "  textdet-list --out DIR [--frames N=174] [--seed S=1001]\n"
         "      simulator door-area frames as DIR/frame_NNNN.png + DIR/list.txt in\n"
         "      signmap-train-textdet's list format (text-line quads from the plate\n"
         "      layout), for retraining the paper-001 patch classifier\n"
         "  slam --out DIR [--data DIR] [--parts matching,laser,place,vo,ate] [--quick]\n"
         "      issue 5's SLAM tables: paper 002 Table 3 (G-ORB vs I-ORB correct\n"
         "      matches on TUM fr1_rpy and simulator pairs), CARMEN grids (PNG) with\n"
         "      LaserSlam2D / odometry RMSE, corridor place-class accuracy against the\n"
         "      simulator's truth, BoW place recognition recall@1/@5 (hotel5, office),\n"
         "      vo: monocular SLAM on hotel5/office/loop and TUM fr1_rpy (ATE, keyframes,\n"
         "      map points, losses; paper 002 Table 4), ate: trajectory_eval against\n"
         "      evo's stored results; writes DIR/report.md; --quick: reduced sets\n";
}

int RunEval(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty()) {
    err << "signmap eval: missing command\n\n" << EvalUsage();
    return kExitUsage;
  }
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  // `signmap eval CMD --help`: the usage on stdout, exit 0 (before any work).
  if (std::find_if(rest.begin(), rest.end(), [](const std::string& a) {
        return a == "--help" || a == "-h";
      }) != rest.end()) {
    out << EvalUsage();
    return kExitOk;
  }
  if (cmd == "ocr") {
    EnsureOmpThreadLimit(args, err);
    return CmdOcr(rest, out, err);
  }
  if (cmd == "textdet-list") return CmdTextdetList(rest, out, err);
  if (cmd == "map") return CmdMap(rest, out, err);
  if (cmd == "slam") return CmdSlam(rest, out, err);
  if (cmd == "help" || cmd == "--help") {
    out << EvalUsage();
    return kExitOk;
  }
  err << "signmap eval: unknown command \"" << cmd << "\"\n\n" << EvalUsage();
  return kExitUsage;
}

}  // namespace signmap::cli
