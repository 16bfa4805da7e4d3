// signmap-eval-matching: matching accuracy of G-ORB vs I-ORB (paper 002
// Table 3) with true correspondences from depth and ground-truth poses.
//
//   signmap-eval-matching --data /work/shared/data/tum_fr1_rpy --out DIR
//       [--pairs N=50] [--gap K (default: 1, 3 and 5)] [--sim_pairs M=40]
//       [--k 20] [--world hotel5]
//
// For every gap: N pairs (i, i + K) of associated TUM frames (every second
// rgb frame has a depth image, so one gap step is ~1/15 s) and M simulator
// pairs (libs/slam_eval/matching_report.h, shared with `signmap eval slam`). Writes
// DIR/matching_accuracy.md (also printed). Single-threaded (cv::setNumThreads(1)):
// the timings are one core's. --data "" skips TUM, --sim_pairs 0 the simulator.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/common/flag_map.h"
#include "libs/slam_eval/matching_report.h"

namespace {

int Usage() {
  std::fprintf(stderr,
               "usage: signmap-eval-matching --data DIR --out DIR [--pairs N] [--gap K]\n"
               "           [--sim_pairs M] [--k K] [--world NAME]\n");
  return 2;
}

bool IntFlag(const std::map<std::string, std::string>& flags, const std::string& name, int* out) {
  auto it = flags.find(name);
  if (it == flags.end()) return true;
  return absl::SimpleAtoi(it->second, out);
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> flags;
  if (!signmap::ParseFlagMap(argc, argv, &flags) || !flags.count("out")) return Usage();
  for (const auto& [name, value] : flags) {
    if (name != "data" && name != "out" && name != "pairs" && name != "gap" &&
        name != "sim_pairs" && name != "k" && name != "world") {
      std::fprintf(stderr, "signmap-eval-matching: unknown flag --%s\n", name.c_str());
      return Usage();
    }
  }
  int pairs = 50, sim_pairs = 40, k = 20, gap = 0;
  if (!IntFlag(flags, "pairs", &pairs) || !IntFlag(flags, "sim_pairs", &sim_pairs) ||
      !IntFlag(flags, "k", &k) || !IntFlag(flags, "gap", &gap) || pairs < 1 || sim_pairs < 0 ||
      gap < 0)
    return Usage();
  const std::string data = flags.count("data") ? flags["data"] : "";
  const std::string world = flags.count("world") ? flags["world"] : "hotel5";
  const std::vector<int> gaps = gap > 0 ? std::vector<int>{gap} : std::vector<int>{1, 3, 5};
  cv::setNumThreads(1);

  signmap::slam_eval::MatchingReportOptions o;
  o.tum_folder = data;
  o.tum_pairs = pairs;
  o.sim_pairs = sim_pairs;
  o.gaps = gaps;
  o.k = k;
  o.world = world;
  o.log = &std::cout;
  absl::StatusOr<signmap::slam_eval::MatchingReport> built =
      signmap::slam_eval::BuildMatchingReport(o);
  if (!built.ok()) {
    std::fprintf(stderr, "signmap-eval-matching: %s\n", built.status().ToString().c_str());
    return 1;
  }
  const std::string& report = built->markdown;
  std::error_code ec;
  std::filesystem::create_directories(flags["out"], ec);
  const std::string path = flags["out"] + "/matching_accuracy.md";
  std::ofstream out(path);
  out << report;
  if (!out) {
    std::fprintf(stderr, "signmap-eval-matching: cannot write %s\n", path.c_str());
    return 1;
  }
  std::fprintf(stderr, "wrote %s\n", path.c_str());
  return 0;
}
