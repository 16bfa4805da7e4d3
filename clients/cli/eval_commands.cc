#include "clients/cli/eval_commands.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "clients/cli/args.h"
#include "libs/eval/door_frames.h"
#include "libs/eval/ocr_eval.h"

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
                           "patch_lr_candidate", "overlays"},
                          {"skip_real", "no_tesseract_cli"});
  if (!args.ok()) return UsageError(err, "ocr", std::string(args.status().message()));
  eval::OcrEvalOptions o;
  auto outdir = args->Required("out");
  if (!outdir.ok()) return UsageError(err, "ocr", std::string(outdir.status().message()));
  o.out_dir = *outdir;
  auto frames = args->Integer("frames", o.frames);
  auto seed = args->Integer("seed", static_cast<long long>(o.seed));
  auto limit = args->Integer("limit_iiit5k", o.limit_iiit5k);
  auto overlays = args->Integer("overlays", o.overlays);
  for (const auto* v : {&frames, &seed, &limit, &overlays}) {
    if (!v->ok()) return UsageError(err, "ocr", std::string(v->status().message()));
  }
  if (*frames < 1 || *frames > 100000) return UsageError(err, "ocr", "--frames: must be in [1, 100000]");
  if (*seed < 0) return UsageError(err, "ocr", "--seed: must be >= 0");
  if (*limit < 0) return UsageError(err, "ocr", "--limit_iiit5k: must be >= 0");
  o.frames = static_cast<int>(*frames);
  o.seed = static_cast<uint64_t>(*seed);
  o.limit_iiit5k = static_cast<int>(*limit);
  o.overlays = static_cast<int>(*overlays);
  o.data_dir = args->GetOr("data_dir", "");
  o.model_dir = args->GetOr("model_dir", "");
  o.patch_lr_candidate = args->GetOr("patch_lr_candidate", "");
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
  for (const auto& [name, v] : s->room_number_accuracy) {
    out << absl::StrFormat("hotel5 room numbers %-16s %.1f %%\n", name, 100 * v);
  }
  out << absl::StrFormat("median per frame: DB+Tesseract %.0f ms CPU (%.0f wall), DB+PP-OCR %.0f ms CPU (%.0f wall)\n",
                         s->median_frame_cpu_ms_tesseract, s->median_frame_ms_tesseract,
                         s->median_frame_cpu_ms_ppocr, s->median_frame_ms_ppocr);
  for (const std::string& n : s->notes) out << "note: " << n << "\n";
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

}  // namespace

std::string EvalUsage() {
  return "signmap eval commands:\n"
         "  ocr --out DIR [--frames N=348] [--seed S=1] [--limit_iiit5k N=3000]\n"
         "      [--data_dir DIR] [--model_dir DIR] [--patch_lr_candidate WEIGHTS]\n"
         "      [--overlays N=6] [--skip_real] [--no_tesseract_cli]\n"
         "      the OCR tables of papers 000 (Tables 1-2), 001 (Table II) and 003\n"
         "      (Tables 1-2) on simulator door-area frames (hotel5, office; easy,\n"
         "      medium, hard) and the shared real data, with the tesseract CLI as\n"
         "      baseline; writes DIR/report.md, DIR/overlay_*.png, DIR/frames.tsv\n"
         "  textdet-list --out DIR [--frames N=174] [--seed S=1001]\n"
         "      simulator door-area frames as DIR/frame_NNNN.png + DIR/list.txt in\n"
         "      signmap-train-textdet's list format (text-line quads from the plate\n"
         "      layout), for retraining the paper-001 patch classifier\n";
}

int RunEval(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty()) {
    err << "signmap eval: missing command\n\n" << EvalUsage();
    return kExitUsage;
  }
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (cmd == "ocr") {
    EnsureOmpThreadLimit(args, err);
    return CmdOcr(rest, out, err);
  }
  if (cmd == "textdet-list") return CmdTextdetList(rest, out, err);
  if (cmd == "help" || cmd == "--help") {
    out << EvalUsage();
    return kExitOk;
  }
  err << "signmap eval: unknown command \"" << cmd << "\"\n\n" << EvalUsage();
  return kExitUsage;
}

}  // namespace signmap::cli
