// Part `vo` of `signmap eval slam` (issue 5 "Evaluation"): the monocular
// visual front end (libs/vslam) in the manner of paper 002 Table 4 —
// keyframes, map points, ATE RMSE — for G-ORB vs I-ORB and with paper 002's
// rotation-aware keyframe insertion off / on:
//   * simulator drives hotel5, office, loop (vslam/evaluation.h): wheel
//     odometry for scale and prior; SE(3) ATE (metric scale from odometry),
//     Sim(3) ATE and the odometry-only ATE on the same frames, lost frames,
//     per-frame Track time median;
//   * TUM fr1_rpy (vslam/tum_evaluation.h): no odometry (visual-only mode),
//     frames tracked / LOST, keyframes, Sim(3) ATE over the frames tracked in
//     one map, from several start offsets (initialization on nearly pure
//     rotation may fail).
// Single-threaded figures: call cv::setNumThreads(1) first.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/vslam/evaluation.h"

namespace signmap::slam_eval {

struct VoReportOptions {
  std::string tum_folder;  // e.g. data/tum_fr1_rpy; "" skips TUM
  // Full: hotel5 / office / loop, 40 m each, both extractors, rotation-aware
  // off / on; TUM: the whole sequence from start offsets 0, 150, 300 with
  // both extractors, rotation-aware off / on.
  // Quick: hotel5 10 m, I-ORB, off / on; TUM: 150 frames from offset 0,
  // G-ORB, off / on.
  bool quick = false;
  // False: TUM runs only (part vo-tum of `signmap eval slam`).
  bool simulator = true;
  // TUM start offsets; empty: the defaults above ({0, 150, 300}; quick {0}).
  std::vector<int> tum_starts;
  // TUM extractors; empty: the defaults above (G-ORB and I-ORB; quick G-ORB).
  std::vector<std::string> tum_extractors;
  std::ostream* log = nullptr;  // one line per run (optional)
};

struct VoRun {
  std::string source;     // world name or "tum_fr1_rpy"
  std::string extractor;  // "G-ORB" / "I-ORB"
  bool rotation_aware = false;
  int start_frame = 0;    // TUM: first rgb entry
  vslam::SlamEvalResult result;
};

struct VoReport {
  std::vector<VoRun> sim;
  std::vector<VoRun> tum;
  std::string markdown;  // the section body (tables, notes), no level-2 heading
  std::vector<std::string> skipped;
};

// One log line of a TUM run: only what a visual-only run on TUM measures (no
// odometry, SE(3) ATE, surface fraction or keyframe ATE: "–" for a Sim(3)
// ATE without frames).
std::string FormatTumRun(const std::string& title, const vslam::SlamEvalResult& r);

// Errors of the simulator, the TUM reader or the tracker options.
absl::StatusOr<VoReport> BuildVoReport(const VoReportOptions& options);

}  // namespace signmap::slam_eval
