// Part `ate` of `signmap eval slam` (issue 5: "the ATE implementation is
// checked against evo's own results"): libs/trajectory_eval's APE / RPE on
// the KITTI 00 trajectories of data/trajectories_evo against evo's stored
// result files (res_files/*.zip: per-pose errors and statistics). The evo
// options of each file are deduced from its info.json (as in
// libs/trajectory_eval/evo_agreement_test.cc): APE translation part with
// SE(3) Umeyama (-a); RPE translation part, delta 10 m, no alignment.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace signmap::slam_eval {

struct EvoCheckRow {
  std::string result;    // res_files/<result>.zip
  std::string estimate;  // estimate file name
  std::string metric;    // "APE, SE(3)" / "RPE, 10 m"
  size_t ours_count = 0, evo_count = 0;
  double ours_rmse_m = 0, evo_rmse_m = 0;
  double max_stat_rel_diff = 0;   // over rmse, mean, median, std, min, max, sse
  double max_error_rel_diff = 0;  // per pose / pair
  bool title_matches = false;     // our title string == evo's info.json title
};

struct EvoCheckReport {
  std::vector<EvoCheckRow> rows;
  std::string markdown;  // table + notes, no heading
};

// `folder` is data/trajectories_evo. NOT_FOUND without res_files/; reader
// and metric errors otherwise.
absl::StatusOr<EvoCheckReport> BuildEvoCheckReport(const std::string& folder);

}  // namespace signmap::slam_eval
