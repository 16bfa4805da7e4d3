#include "libs/slam_eval/evo_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/common/status_macros.h"
#include "libs/trajectory_eval/evo_result.h"
#include "libs/trajectory_eval/metrics.h"

namespace signmap::slam_eval {
namespace {

namespace te = trajectory_eval;

struct Case {
  const char* result;
  const char* estimate;
  bool rpe;
};

constexpr Case kCases[] = {{"orb_ape", "KITTI_00_ORB.txt", false},
                           {"sptam_ape", "KITTI_00_SPTAM.txt", false},
                           {"orb_rpe", "KITTI_00_ORB.txt", true},
                           {"sptam_rpe", "KITTI_00_SPTAM.txt", true}};

double RelDiff(double ours, double evo) {
  return std::abs(ours - evo) / std::max(std::abs(evo), 1e-12);
}

std::string Sci(double v) { return absl::StrFormat("%.1e", v); }

}  // namespace

absl::StatusOr<EvoCheckReport> BuildEvoCheckReport(const std::string& folder) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(fs::path(folder) / "res_files")) {
    return absl::NotFoundError(absl::StrCat(folder, "/res_files is absent"));
  }
  ASSIGN_OR_RETURN(const te::Trajectory ref,
                   te::ReadTrajectory(folder + "/KITTI_00_gt.txt", te::TrajectoryFormat::kKitti));
  EvoCheckReport report;
  for (const Case& c : kCases) {
    ASSIGN_OR_RETURN(const te::EvoResult evo,
                     te::ReadEvoResult(absl::StrCat(folder, "/res_files/", c.result, ".zip")));
    ASSIGN_OR_RETURN(const te::Trajectory est,
                     te::ReadTrajectory(absl::StrCat(folder, "/", c.estimate),
                                        te::TrajectoryFormat::kKitti));
    std::vector<double> errors;
    te::Statistics stats;
    std::string title;
    if (c.rpe) {
      te::RpeOptions o;
      o.delta = 10.0;
      o.delta_unit = te::DeltaUnit::kMeters;
      ASSIGN_OR_RETURN(te::RpeResult r, te::ComputeRpe(ref, est, o));
      errors = std::move(r.errors);
      stats = r.stats;
      title = r.title;
    } else {
      te::ApeOptions o;
      o.alignment.mode = te::AlignmentMode::kSe3;
      ASSIGN_OR_RETURN(te::ApeResult r, te::ComputeApe(ref, est, o));
      errors = std::move(r.errors);
      stats = r.stats;
      title = r.title;
    }
    EvoCheckRow row;
    row.result = c.result;
    row.estimate = c.estimate;
    row.metric = c.rpe ? "RPE trans., 10 m pairs, unaligned" : "APE trans., SE(3) Umeyama";
    row.ours_count = errors.size();
    row.evo_count = evo.error_array.size();
    row.ours_rmse_m = stats.rmse;
    row.evo_rmse_m = evo.stats.count("rmse") ? evo.stats.at("rmse") : std::nan("");
    const std::pair<const char*, double> ours[] = {
        {"rmse", stats.rmse}, {"mean", stats.mean}, {"median", stats.median}, {"std", stats.std},
        {"min", stats.min},   {"max", stats.max},   {"sse", stats.sse}};
    for (const auto& [name, value] : ours) {
      const auto it = evo.stats.find(name);
      row.max_stat_rel_diff = std::max(
          row.max_stat_rel_diff, it == evo.stats.end() ? INFINITY : RelDiff(value, it->second));
    }
    if (row.ours_count == row.evo_count) {
      for (size_t i = 0; i < errors.size(); ++i) {
        row.max_error_rel_diff =
            std::max(row.max_error_rel_diff, RelDiff(errors[i], evo.error_array[i]));
      }
    } else {
      row.max_error_rel_diff = INFINITY;
    }
    const auto t = evo.info.find("title");
    row.title_matches = t != evo.info.end() && t->second == title;
    report.rows.push_back(std::move(row));
  }
  std::string& md = report.markdown;
  md =
      "libs/trajectory_eval (the ATE / RPE used by every table of this report) against evo's "
      "own stored results (`evo_ape` / `evo_rpe --save_results`, evo's test data in "
      "data/trajectories_evo: KITTI 00 ground truth vs the ORB-SLAM and S-PTAM estimates). "
      "Relative difference = |ours − evo| / |evo|; the agreement test "
      "(trajectory_eval evo_agreement_test) requires ≤ 1e-9.\n\n"
      "| evo result | estimate | metric | pairs ours / evo | RMSE ours [m] | RMSE evo [m] | max "
      "rel. diff. of the 7 statistics | max rel. diff. per pose / pair | title identical |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const EvoCheckRow& r : report.rows) {
    md += absl::StrFormat("| %s.zip | %s | %s | %d / %d | %.6f | %.6f | %s | %s | %s |\n",
                          r.result, r.estimate, r.metric, r.ours_count, r.evo_count,
                          r.ours_rmse_m, r.evo_rmse_m, Sci(r.max_stat_rel_diff),
                          Sci(r.max_error_rel_diff), r.title_matches ? "yes" : "no");
  }
  return report;
}

}  // namespace signmap::slam_eval
