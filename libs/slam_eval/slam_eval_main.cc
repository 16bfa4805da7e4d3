// signmap-eval-slam --out DIR [--data DIR] [--parts matching,laser,place,vo,ate] [--quick]
//                   [--tum-starts 0,150,300] [--tum-extractors G-ORB,I-ORB] [--help]
// The same evaluation as `signmap eval slam` (libs/slam_eval/slam_eval.h)
// without linking the rest of the CLI (OCR engines, map stores). The
// TUM-only parts matching-tum and vo-tum are not in the default list.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "libs/slam_eval/slam_eval.h"

namespace {

void Usage(std::FILE* to) {
  std::fprintf(to,
               "usage: signmap-eval-slam --out DIR [--data DIR] [--parts P,...] [--quick]\n"
               "                         [--tum-starts N,...] [--tum-extractors G-ORB,I-ORB]\n"
               "parts (default matching,laser,place,vo,ate):\n"
               "  matching      G-ORB vs I-ORB matching accuracy, TUM fr1_rpy + simulator\n"
               "  laser         CARMEN grids, LaserSlam2D, corridor place classes\n"
               "  place         BoW place recognition\n"
               "  vo            monocular VO, simulator drives + TUM fr1_rpy tracking losses\n"
               "  ate           ATE against evo's stored results\n"
               "  matching-tum  part matching on TUM fr1_rpy only, gap 1 (not in the default)\n"
               "  vo-tum        part vo on TUM fr1_rpy only (not in the default)\n"
               "--tum-starts / --tum-extractors: the TUM runs of vo and vo-tum\n"
               "  (default starts 0,150,300 and both extractors; --quick: 0 and G-ORB)\n");
}

}  // namespace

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
    } else if (a == "--tum-starts") {
      for (const std::string& v :
           std::vector<std::string>(absl::StrSplit(value(), ',', absl::SkipEmpty()))) {
        int start = 0;
        if (!absl::SimpleAtoi(v, &start) || start < 0) {
          std::fprintf(stderr, "signmap-eval-slam: --tum-starts: \"%s\" is not a frame >= 0\n",
                       v.c_str());
          return 2;
        }
        o.tum_starts.push_back(start);
      }
    } else if (a == "--tum-extractors") {
      o.tum_extractors = absl::StrSplit(value(), ',', absl::SkipEmpty());
    } else if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else {
      Usage(stderr);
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
