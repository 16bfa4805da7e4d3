// signmap-traj-eval: absolute (ATE/APE) and relative (RPE) trajectory errors
// with evo's conventions (libs/trajectory_eval/metrics.h), printed as evo
// prints them.
//
//   signmap-traj-eval ate|rpe --ref REF --est EST [options]
//     --format tum|kitti|euroc  file format (default tum). euroc: REF is the
//                               EuRoC ground-truth CSV and EST a TUM file
//                               (as `evo_ape euroc`); --ref_format /
//                               --est_format override per file.
//     --align none|se3|sim3|scale|origin   (default: se3 for ate, none for rpe;
//                               sim3 for monocular SLAM, se3 for metric scale)
//     --n_to_align N            align on the first N pairs only
//     --max_diff S              association tolerance [s] (default 0.02;
//                               evo's default is 0.01)
//     --offset S                added to the estimate's stamps [s]
//     --association evo|tum     nearest (evo) or one-to-one (associate.py)
//     --relation trans_part|angle_deg|angle_rad|rot_part|full
//     --delta D --delta_unit f|m  RPE pair spacing (default 1 frame)
//     --all_pairs --pairs_from_reference   RPE pair selection as evo
//     --evo_result FILE.zip     also compare with an evo --save_results file
//     --save_errors FILE        write "index error" per line
// Flags take "--flag value" or "--flag=value". Exit codes: 0 success, 1 error
// (message on stderr), 2 usage, 3 mismatch with --evo_result (> 1e-6 rel.).
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "libs/datasets/text_io.h"
#include "libs/trajectory_eval/evo_result.h"
#include "libs/trajectory_eval/metrics.h"

namespace {

using namespace signmap::trajectory_eval;  // NOLINT: a small tool

int Usage() {
  std::fprintf(stderr,
               "usage: signmap-traj-eval ate|rpe --ref REF --est EST [--format tum|kitti|euroc]\n"
               "         [--align none|se3|sim3|scale|origin] [--n_to_align N] [--max_diff S]\n"
               "         [--offset S] [--association evo|tum] [--relation trans_part|angle_deg|\n"
               "         angle_rad|rot_part|full] [--delta D] [--delta_unit f|m] [--all_pairs]\n"
               "         [--pairs_from_reference] [--evo_result FILE.zip] [--save_errors FILE]\n");
  return 2;
}

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "signmap-traj-eval: %s\n", std::string(status.message()).c_str());
  return 1;
}

// Parses "--k v", "--k=v" and the boolean flags; false on an unknown flag.
bool ParseFlags(int argc, char** argv, std::map<std::string, std::string>* flags) {
  static const std::set<std::string> kBool = {"all_pairs", "pairs_from_reference"};
  static const std::set<std::string> kValued = {
      "ref",      "est",        "format",     "ref_format", "est_format",
      "align",    "n_to_align", "max_diff",   "offset",     "association",
      "relation", "delta",      "delta_unit", "evo_result", "save_errors"};
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) return false;
    arg = arg.substr(2);
    std::string value;
    const size_t eq = arg.find('=');
    if (eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
    } else if (kValued.count(arg)) {
      if (i + 1 >= argc) return false;
      value = argv[++i];
    } else {
      value = "true";
    }
    if (!kBool.count(arg) && !kValued.count(arg)) return false;
    (*flags)[arg] = value;
  }
  return true;
}

absl::StatusOr<double> Number(const std::map<std::string, std::string>& flags,
                              const std::string& name, double fallback) {
  auto it = flags.find(name);
  if (it == flags.end()) return fallback;
  double v = 0;
  if (!absl::SimpleAtod(it->second, &v) || !std::isfinite(v)) {
    return absl::InvalidArgumentError(absl::StrCat("--", name, ": not a number: ", it->second));
  }
  return v;
}

std::string Get(const std::map<std::string, std::string>& flags, const std::string& name,
                const std::string& fallback) {
  auto it = flags.find(name);
  return it == flags.end() ? fallback : it->second;
}

// Compares with an evo result file; prints a table; true when all agree.
bool CompareWithEvo(const std::string& path, const std::vector<double>& errors,
                    const Statistics& stats) {
  auto evo = ReadEvoResult(path);
  if (!evo.ok()) {
    std::fprintf(stderr, "signmap-traj-eval: %s\n", std::string(evo.status().message()).c_str());
    return false;
  }
  std::printf("\ncomparison with %s (%s)\n", path.c_str(), evo->info["title"].c_str());
  bool ok = true;
  const std::pair<const char*, double> ours[] = {
      {"rmse", stats.rmse}, {"mean", stats.mean}, {"median", stats.median}, {"std", stats.std},
      {"min", stats.min},   {"max", stats.max},   {"sse", stats.sse}};
  for (const auto& [name, value] : ours) {
    if (!evo->stats.count(name)) continue;
    const double theirs = evo->stats[name];
    const double rel = std::abs(value - theirs) / std::max(std::abs(theirs), 1e-300);
    ok = ok && rel <= 1e-6;
    std::printf("%10s\tours %.12g\tevo %.12g\trel.diff %.2e\n", name, value, theirs, rel);
  }
  if (!evo->error_array.empty()) {
    double worst = 0;
    const bool same_size = evo->error_array.size() == errors.size();
    for (size_t i = 0; same_size && i < errors.size(); ++i) {
      worst = std::max(worst, std::abs(errors[i] - evo->error_array[i]) /
                                  std::max(std::abs(evo->error_array[i]), 1e-300));
    }
    std::printf("error_array: %zu values (evo %zu), worst rel.diff %.2e\n", errors.size(),
                evo->error_array.size(), same_size ? worst : NAN);
    ok = ok && same_size && worst <= 1e-6;
  }
  return ok;
}

int Run(int argc, char** argv) {
  if (argc < 2) return Usage();
  const std::string command = argv[1];
  if (command != "ate" && command != "ape" && command != "rpe") return Usage();
  std::map<std::string, std::string> flags;
  if (!ParseFlags(argc, argv, &flags) || !flags.count("ref") || !flags.count("est")) {
    return Usage();
  }
  const bool rpe = command == "rpe";

  const std::string format = Get(flags, "format", "tum");
  auto ref_format = ParseTrajectoryFormat(Get(flags, "ref_format", format));
  auto est_format =
      ParseTrajectoryFormat(Get(flags, "est_format", format == "euroc" ? "tum" : format));
  if (!ref_format.ok()) return Fail(ref_format.status());
  if (!est_format.ok()) return Fail(est_format.status());
  auto ref = ReadTrajectory(flags["ref"], *ref_format);
  if (!ref.ok()) return Fail(ref.status());
  auto est = ReadTrajectory(flags["est"], *est_format);
  if (!est.ok()) return Fail(est.status());

  AssociationOptions association;
  auto max_diff = Number(flags, "max_diff", association.max_diff_s);
  auto offset = Number(flags, "offset", 0.0);
  if (!max_diff.ok()) return Fail(max_diff.status());
  if (!offset.ok()) return Fail(offset.status());
  association.max_diff_s = *max_diff;
  association.offset_s = *offset;
  const std::string method = Get(flags, "association", "evo");
  if (method != "evo" && method != "tum") return Usage();
  association.method =
      method == "evo" ? AssociationMethod::kEvoNearest : AssociationMethod::kOneToOne;

  AlignmentOptions alignment;
  auto mode = ParseAlignmentMode(Get(flags, "align", rpe ? "none" : "se3"));
  if (!mode.ok()) return Fail(mode.status());
  alignment.mode = *mode;
  auto n_to_align = Number(flags, "n_to_align", -1);
  if (!n_to_align.ok()) return Fail(n_to_align.status());
  alignment.num_poses = static_cast<int>(*n_to_align);
  auto relation = ParsePoseRelation(Get(flags, "relation", "trans_part"));
  if (!relation.ok()) return Fail(relation.status());

  std::vector<double> errors;
  Statistics stats;
  std::string title;
  size_t pairs = 0;
  Similarity3 applied;
  if (rpe) {
    RpeOptions options;
    options.association = association;
    options.alignment = alignment;
    options.relation = *relation;
    auto delta = Number(flags, "delta", 1.0);
    if (!delta.ok()) return Fail(delta.status());
    options.delta = *delta;
    const std::string unit = Get(flags, "delta_unit", "f");
    if (unit != "f" && unit != "m") return Usage();
    options.delta_unit = unit == "f" ? DeltaUnit::kFrames : DeltaUnit::kMeters;
    options.all_pairs = flags.count("all_pairs") > 0;
    options.pairs_from_reference = flags.count("pairs_from_reference") > 0;
    auto r = ComputeRpe(*ref, *est, options);
    if (!r.ok()) return Fail(r.status());
    errors = r->errors;
    stats = r->stats;
    title = r->title;
    pairs = r->synced.pairs.size();
    applied = r->alignment;
  } else {
    ApeOptions options;
    options.association = association;
    options.alignment = alignment;
    options.relation = *relation;
    auto r = ComputeApe(*ref, *est, options);
    if (!r.ok()) return Fail(r.status());
    errors = r->errors;
    stats = r->stats;
    title = r->title;
    pairs = r->synced.pairs.size();
    applied = r->alignment;
  }
  std::printf("associated %zu of %zu reference / %zu estimated poses\n", pairs, ref->size(),
              est->size());
  if (alignment.mode != AlignmentMode::kNone) {
    std::printf(
        "alignment: scale %.9g, rotation [%s], translation [%.6f %.6f %.6f]\n", applied.scale,
        absl::StrCat(
            applied.rotation(0, 0), " ", applied.rotation(0, 1), " ", applied.rotation(0, 2), "; ",
            applied.rotation(1, 0), " ", applied.rotation(1, 1), " ", applied.rotation(1, 2), "; ",
            applied.rotation(2, 0), " ", applied.rotation(2, 1), " ", applied.rotation(2, 2))
            .c_str(),
        applied.translation.x(), applied.translation.y(), applied.translation.z());
  }
  std::printf("%s", FormatStatistics(title, stats).c_str());
  if (flags.count("save_errors")) {
    std::string text;
    for (size_t i = 0; i < errors.size(); ++i) {
      absl::StrAppend(&text, i, " ", signmap::datasets::FormatDouble(errors[i]), "\n");
    }
    const absl::Status s = signmap::datasets::WriteStringToFile(flags["save_errors"], text);
    if (!s.ok()) return Fail(s);
  }
  if (flags.count("evo_result") && !CompareWithEvo(flags["evo_result"], errors, stats)) {
    std::fprintf(stderr, "signmap-traj-eval: disagrees with %s\n", flags["evo_result"].c_str());
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
