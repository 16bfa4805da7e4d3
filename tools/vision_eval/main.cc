// signmap-eval-matching: matching accuracy of G-ORB vs I-ORB (paper 002
// Table 3) with true correspondences from depth and ground-truth poses.
//
//   signmap-eval-matching --data /work/shared/data/tum_fr1_rpy --out DIR
//       [--pairs N=50] [--gap K (default: 1, 3 and 5)] [--sim_pairs M=40]
//       [--k 20] [--world hotel5]
//
// For every gap: N pairs (i, i + K) of associated TUM frames (every second
// rgb frame has a depth image, so one gap step is ~1/15 s) and M simulator
// pairs (libs/vision/matching_eval.h, RenderSimPairs). Writes
// DIR/matching_accuracy.md (also printed). Single-threaded (cv::setNumThreads(1)):
// the timings are one core's. --data "" skips TUM, --sim_pairs 0 the simulator.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/vision/matching_eval.h"

namespace {

namespace vision = signmap::vision;

int Usage() {
  std::fprintf(stderr,
               "usage: signmap-eval-matching --data DIR --out DIR [--pairs N] [--gap K]\n"
               "           [--sim_pairs M] [--k K] [--world NAME]\n");
  return 2;
}

// Accepts "--name value" and "--name=value".
bool ParseFlags(int argc, char** argv, std::map<std::string, std::string>* flags) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) return false;
    arg = arg.substr(2);
    const size_t eq = arg.find('=');
    if (eq != std::string::npos) {
      (*flags)[arg.substr(0, eq)] = arg.substr(eq + 1);
    } else if (i + 1 < argc) {
      (*flags)[arg] = argv[++i];
    } else {
      return false;
    }
  }
  return true;
}

bool IntFlag(const std::map<std::string, std::string>& flags, const std::string& name, int* out) {
  auto it = flags.find(name);
  if (it == flags.end()) return true;
  return absl::SimpleAtoi(it->second, out);
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> flags;
  if (!ParseFlags(argc, argv, &flags) || !flags.count("out")) return Usage();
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

  const std::vector<vision::MethodSpec> methods = vision::Table3Methods(k);
  std::string report = absl::StrCat(
      "## Matching accuracy, G-ORB vs I-ORB (paper 002 Table 3)\n\n"
      "Correct = the true correspondence (depth + ground-truth pose, distortion modelled) lies "
      "within the threshold of the matched keypoint and the depth in B agrees; matches without "
      "valid depth at A are excluded (column 'no depth'). Paper 002 Table 3 gives one figure per "
      "method over 10 unspecified image pairs: G-ORB 56.6 %, I-ORB 99.8 %. I-ORB constraint k = ",
      k, ".\n\n");
  std::fputs(report.c_str(), stdout);
  auto run = [&](const std::string& title, const std::vector<vision::ViewPair>& views,
                 const signmap::CameraIntrinsics& intrinsics) -> bool {
    absl::StatusOr<std::vector<vision::MatchingStats>> stats =
        vision::EvaluateMatching(views, intrinsics, methods);
    if (!stats.ok()) {
      std::fprintf(stderr, "signmap-eval-matching: %s\n", stats.status().ToString().c_str());
      return false;
    }
    const std::string table = vision::MarkdownTable(title, *stats) + "\n";
    std::fputs(table.c_str(), stdout);
    std::fflush(stdout);
    report += table;
    return true;
  };
  for (int g : gaps) {
    if (!data.empty()) {
      absl::StatusOr<std::vector<vision::ViewPair>> views = vision::LoadTumPairs(data, pairs, g);
      if (!views.ok()) {
        std::fprintf(stderr, "signmap-eval-matching: %s\n", views.status().ToString().c_str());
        return 1;
      }
      const std::string name = std::filesystem::path(data).filename().string();
      const signmap::CameraIntrinsics k = vision::TumFreiburg1Intrinsics();
      if (!run(absl::StrFormat("TUM %s, %d pairs, gap %d associated frames (~%.0f ms), mocap poses",
                               name, views->size(), g, g * 66.7),
               *views, k))
        return 1;
      // The same pairs with the per-pair SIFT rotation refinement of the
      // ground truth (matching_eval.h); pairs it cannot refine are dropped.
      std::vector<vision::ViewPair> refined;
      double correction_deg = 0, before = 0, after = 0;
      for (vision::ViewPair& p : *views) {
        const vision::GroundTruthRefinement r = vision::RefineRotationWithSift(&p, k);
        if (!r.applied) continue;
        correction_deg += r.correction_deg;
        before += r.median_error_before_px;
        after += r.median_error_after_px;
        refined.push_back(std::move(p));
      }
      const double n = std::max<size_t>(1, refined.size());
      const std::string note = absl::StrFormat(
          "Ground-truth refinement: %d of %d pairs refined, mean |dR| %.2f deg, mean median SIFT "
          "error %.2f -> %.2f px.\n\n",
          refined.size(), views->size(), correction_deg / n, before / n, after / n);
      if (!run(absl::StrFormat("TUM %s, %d pairs, gap %d, mocap + SIFT rotation refinement", name,
                               refined.size(), g),
               refined, k))
        return 1;
      std::fputs(note.c_str(), stdout);
      report += note;
    }
    if (sim_pairs > 0) {
      vision::SimPairOptions o;
      o.world = world;
      o.num_pairs = sim_pairs;
      o.gap = g;
      signmap::CameraIntrinsics intrinsics;
      absl::StatusOr<std::vector<vision::ViewPair>> views = vision::RenderSimPairs(o, &intrinsics);
      if (!views.ok()) {
        std::fprintf(stderr, "signmap-eval-matching: %s\n", views.status().ToString().c_str());
        return 1;
      }
      if (!run(absl::StrFormat("Simulator %s, %d pairs, gap %d (%.2f m, %d deg)", world,
                               views->size(), g, 0.10 * g, 3 * g),
               *views, intrinsics))
        return 1;
    }
  }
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
