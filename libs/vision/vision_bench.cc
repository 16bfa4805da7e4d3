// vision_bench: extraction and matching time per 640×480 frame on one core
// (cv::setNumThreads(1); thread CPU time) for G-ORB and I-ORB.
//
//   vision_bench [--data /work/shared/data/tum_fr1_rpy] [--frames 60]
//
// Frames: consecutive pairs of the TUM sequence when --data is given and
// readable, else simulator hotel5 renders. Prints per variant the median and
// the 95th percentile of Extract (one frame) and Match (one pair), in ms.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "absl/strings/numbers.h"
#include "libs/vision/matcher.h"
#include "libs/vision/matching_eval.h"
#include "libs/vision/orb_extractor.h"

namespace {

namespace vision = signmap::vision;

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

// CPU time of this thread since t0_ms: one core's work, unaffected by other
// processes on a shared machine.
double Ms(double t0_ms) { return vision::ThreadCpuMs() - t0_ms; }

}  // namespace

int main(int argc, char** argv) {
  std::string data = "/work/shared/data/tum_fr1_rpy";
  int frames = 60;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--data") {
      data = argv[i + 1];
    } else if (flag == "--frames" && absl::SimpleAtoi(argv[i + 1], &frames) && frames > 0) {
    } else {
      std::fprintf(stderr, "usage: vision_bench [--data DIR] [--frames N]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);
  std::vector<vision::ViewPair> pairs;
  std::string source;
  if (!data.empty()) {
    absl::StatusOr<std::vector<vision::ViewPair>> tum = vision::LoadTumPairs(data, frames, 1);
    if (tum.ok()) {
      pairs = *std::move(tum);
      source = "TUM " + data;
    }
  }
  if (pairs.empty()) {
    vision::SimPairOptions o;
    o.num_pairs = frames;
    signmap::CameraIntrinsics k;
    absl::StatusOr<std::vector<vision::ViewPair>> sim = vision::RenderSimPairs(o, &k);
    if (!sim.ok()) {
      std::fprintf(stderr, "vision_bench: %s\n", sim.status().ToString().c_str());
      return 1;
    }
    pairs = *std::move(sim);
    source = "simulator hotel5";
  }
  std::printf("vision_bench: %zu pairs of 640x480 frames from %s, 1 thread\n", pairs.size(),
              source.c_str());
  std::printf("%-6s %9s %9s %9s %9s %9s %9s %10s\n", "", "extr p50", "extr p95", "match p50",
              "match p95", "total p50", "kp/frame", "matches");
  const struct {
    const char* name;
    vision::OrbExtractorOptions extractor;
    vision::MatcherOptions matcher;
  } variants[] = {
      {"G-ORB", vision::GOrbExtractorOptions(), vision::GOrbMatcherOptions()},
      {"I-ORB", vision::IOrbExtractorOptions(), vision::IOrbMatcherOptions()},
  };
  for (const auto& v : variants) {
    auto extractor = vision::CreateOrbExtractor(v.extractor);
    auto matcher = vision::CreateFeatureMatcher(v.matcher);
    if (!extractor.ok() || !matcher.ok()) return 1;
    std::vector<double> extract_ms, match_ms, total_ms;
    double keypoints = 0, matches = 0;
    // One warm-up pair (allocations, OpenCV dispatch) is not timed.
    for (size_t i = 0; i <= pairs.size(); ++i) {
      const vision::ViewPair& p = pairs[i == 0 ? 0 : i - 1];
      double t0 = vision::ThreadCpuMs();
      auto fa = (*extractor)->Extract(p.a.image);
      const double ea = Ms(t0);
      t0 = vision::ThreadCpuMs();
      auto fb = (*extractor)->Extract(p.b.image);
      const double eb = Ms(t0);
      if (!fa.ok() || !fb.ok()) return 1;
      t0 = vision::ThreadCpuMs();
      auto m = (*matcher)->Match(*fa, *fb);
      const double mm = Ms(t0);
      if (!m.ok()) return 1;
      if (i == 0) continue;
      extract_ms.push_back(ea);
      extract_ms.push_back(eb);
      match_ms.push_back(mm);
      // Per frame in a tracking loop: one extraction and one matching.
      total_ms.push_back(eb + mm);
      keypoints += fa->keypoints.size() + fb->keypoints.size();
      matches += m->size();
    }
    std::printf("%-6s %9.2f %9.2f %9.2f %9.2f %9.2f %9.0f %10.0f\n", v.name,
                Percentile(extract_ms, 0.5), Percentile(extract_ms, 0.95),
                Percentile(match_ms, 0.5), Percentile(match_ms, 0.95), Percentile(total_ms, 0.5),
                keypoints / (2.0 * pairs.size()), matches / pairs.size());
  }
  return 0;
}
