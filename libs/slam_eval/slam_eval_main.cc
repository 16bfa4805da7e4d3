// signmap-eval-slam --out DIR [--data DIR] [--parts matching,laser,place,vo,ate] [--quick]
// The same evaluation as `signmap eval slam` (libs/slam_eval/slam_eval.h)
// without linking the rest of the CLI (OCR engines, map stores).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "libs/slam_eval/slam_eval.h"

int main(int argc, char** argv) {
  signmap::slam_eval::SlamEvalOptions o;
  o.data_dir = signmap::slam_eval::DefaultDataDir();
  std::vector<std::string> args(argv + 1, argv + argc);
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string { return i + 1 < args.size() ? args[++i] : ""; };
    if (a == "--quick") {
      o.quick = true;
    } else if (a == "--out") {
      o.out_dir = value();
    } else if (a == "--data") {
      o.data_dir = value();
    } else if (a == "--parts") {
      o.parts = absl::StrSplit(value(), ',', absl::SkipEmpty());
    } else {
      std::fprintf(stderr,
                   "usage: signmap-eval-slam --out DIR [--data DIR] "
                   "[--parts matching,laser,place,vo,ate] [--quick]\n");
      return 2;
    }
  }
  o.log = &std::cerr;
  o.command_line = absl::StrCat("signmap-eval-slam ", absl::StrJoin(args, " "));
  auto s = signmap::slam_eval::RunSlamEvaluation(o);
  if (!s.ok()) {
    std::fprintf(stderr, "signmap-eval-slam: %s\n", s.status().ToString().c_str());
    return absl::IsInvalidArgument(s.status()) ? 2 : 1;
  }
  for (const std::string& k : s->skipped) std::printf("skipped: %s\n", k.c_str());
  std::printf("report: %s\nwall time: %.0f s\n", s->report_path.c_str(), s->seconds);
  return 0;
}
