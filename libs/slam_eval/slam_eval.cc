#include "libs/slam_eval/slam_eval.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "libs/common/status_macros.h"

namespace signmap::slam_eval {
namespace {

namespace fs = std::filesystem;

bool Wants(const SlamEvalOptions& o, const std::string& part) {
  return std::find(o.parts.begin(), o.parts.end(), part) != o.parts.end();
}

std::string Pct(double v) { return std::isnan(v) ? "–" : absl::StrFormat("%.1f %%", 100 * v); }

// The headline table of paper 002 Table 3: share of correct matches at 3 px.
std::string MatchingSummary(const MatchingReport& m) {
  std::string md =
      "| pairs | gap | G-ORB correct @3 px (ours) | G-ORB (paper 002) | I-ORB correct @3 px "
      "(ours) | I-ORB (paper 002) | G-ORB / I-ORB matches |\n|---|---|---|---|---|---|---|\n";
  for (const MatchingTable& t : m.tables) {
    const vision::MatchingStats* g = t.Find("G-ORB");
    const vision::MatchingStats* i = t.Find("I-ORB");
    if (!g || !i) continue;
    const char* src = t.source == PairSource::kTum          ? "TUM fr1_rpy, mocap"
                      : t.source == PairSource::kTumRefined ? "TUM fr1_rpy, mocap + SIFT refinement"
                                                            : "simulator hotel5, exact";
    md += absl::StrFormat("| %s (%d) | %d | %s | 56.6 %% | %s | 99.8 %% | %d / %d |\n", src,
                          g->pairs, t.gap, Pct(g->Accuracy(0)), Pct(i->Accuracy(0)), g->matches,
                          i->matches);
  }
  return md;
}

std::string PlaceClassTable(const std::vector<PlaceClassResult>& rows) {
  std::string md =
      "| tour | scans | accuracy (ours) | errors: truth → detected (count) |\n"
      "|---|---|---|---|\n";
  for (const PlaceClassResult& r : rows) {
    std::vector<std::string> errors;
    for (int t = 0; t < laser::kNumPlaceClasses; ++t) {
      for (int d = 0; d < laser::kNumPlaceClasses; ++d) {
        if (t == d || r.confusion[t][d] == 0) continue;
        errors.push_back(absl::StrFormat("%s → %s (%d)", laser::PlaceClassName(laser::PlaceClass(t)),
                                         laser::PlaceClassName(laser::PlaceClass(d)),
                                         r.confusion[t][d]));
      }
    }
    md += absl::StrFormat("| %s | %d | %.3f | %s |\n", r.world, r.scans, r.Accuracy(),
                          errors.empty() ? "none" : absl::StrJoin(errors, ", "));
  }
  return md;
}

std::string PlaceRecognitionTable(const std::vector<PlaceRecognitionResult>& rows,
                                  const VocabularyInfo& v) {
  std::string md = absl::StrFormat(
      "Vocabulary trained in this run: k = %d, L = %d, %d words from %d descriptors of %d office "
      "frames (%.1f s). hotel5 is unseen in training and repeats a door every 3 m. Correct = "
      "a returned keyframe within 1 m of the query, heading within 90°. Nearby queries: 10–20 cm "
      "along the tour from a keyframe, ±10 cm lateral, 2–5° yaw; kidnapped: anywhere on the "
      "tour, ±0.3 m lateral, ±10° yaw. No paper gives recall figures for these worlds.\n\n"
      "| world | keyframes (spacing) | nearby queries | nearby R@1 | nearby R@5 | kidnapped "
      "queries | kidnapped R@1 | kidnapped R@5 |\n|---|---|---|---|---|---|---|---|\n",
      v.k, v.L, v.words, v.descriptors, v.images, v.train_s);
  for (const PlaceRecognitionResult& r : rows) {
    md += absl::StrFormat("| %s | %d (%.1f m) | %d | %.3f | %.3f | %d | %.3f | %.3f |\n", r.world,
                          r.keyframes, r.keyframe_spacing_m, r.nearby.queries, r.nearby.Recall1(),
                          r.nearby.Recall5(), r.kidnapped.queries, r.kidnapped.Recall1(),
                          r.kidnapped.Recall5());
  }
  return md;
}

}  // namespace

std::string DefaultDataDir() { return SIGNMAP_SLAM_EVAL_DEFAULT_DATA_DIR; }

absl::StatusOr<SlamEvalSummary> RunSlamEvaluation(const SlamEvalOptions& o) {
  if (o.out_dir.empty()) return absl::InvalidArgumentError("out: empty");
  if (o.parts.empty()) return absl::InvalidArgumentError("parts: empty");
  for (const std::string& p : o.parts) {
    if (std::find_if(std::begin(kSlamEvalParts), std::end(kSlamEvalParts),
                     [&](const char* k) { return p == k; }) == std::end(kSlamEvalParts)) {
      return absl::InvalidArgumentError(
          absl::StrCat("parts: unknown part \"", p, "\" (known: ",
                       absl::StrJoin(std::begin(kSlamEvalParts), std::end(kSlamEvalParts), ", "),
                       ")"));
    }
  }
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", o.out_dir, ": ", ec.message()));
  const auto start = std::chrono::steady_clock::now();
  auto log = [&](const std::string& s) {
    if (o.log) *o.log << s << std::flush;
  };
  cv::setNumThreads(1);  // one core's figures; the machine is shared
  SlamEvalSummary sum;
  sum.report_path = (fs::path(o.out_dir) / "report.md").string();
  std::string body;
  std::vector<std::string> part_times;  // "matching 812 s"
  auto part_start = std::chrono::steady_clock::now();
  // Writes report.md: after each part (marked partial, so a long run that is
  // stopped leaves what it has) and at the end.
  auto write_report = [&](bool done) -> absl::Status {
    sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::time_t now = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    std::string head = absl::StrFormat(
        "# SLAM evaluation (issue 5)\n\n`%s`\n\n%s; wall time %.0f s%s (%s); OpenCV "
        "single-threaded.\n\n",
        o.command_line.empty() ? "signmap eval slam" : o.command_line, stamp, sum.seconds,
        o.quick ? " (--quick: reduced sets)" : "", absl::StrJoin(part_times, ", "));
    if (!done) {
      head += absl::StrFormat("**Partial report: %d of %d parts done, the run goes on.**\n\n",
                              part_times.size(), o.parts.size());
    }
    for (const std::string& k : sum.skipped) head += absl::StrCat("- skipped: ", k, "\n");
    if (!sum.skipped.empty()) head += "\n";
    sum.markdown = head + body;
    std::ofstream out(sum.report_path);
    out << sum.markdown;
    out.close();
    if (!out) return absl::InternalError(absl::StrCat("cannot write ", sum.report_path));
    return absl::OkStatus();
  };
  auto part_done = [&](const std::string& part) -> absl::Status {
    const auto now = std::chrono::steady_clock::now();
    part_times.push_back(absl::StrFormat(
        "%s %.0f s", part, std::chrono::duration<double>(now - part_start).count()));
    part_start = now;
    return part_times.size() < o.parts.size() ? write_report(/*done=*/false) : absl::OkStatus();
  };

  for (const std::string part : {"matching", "matching-tum"}) {
    if (!Wants(o, part)) continue;
    const bool tum_only = part == std::string("matching-tum");
    MatchingReportOptions m;
    const fs::path tum = fs::path(o.data_dir) / "tum_fr1_rpy";
    if (!o.data_dir.empty() && fs::is_directory(tum)) {
      m.tum_folder = tum.string();
    } else {
      sum.skipped.push_back(absl::StrCat(part, " on TUM: ", tum.string(), " is absent"));
      if (tum_only) {
        RETURN_IF_ERROR(part_done(part));
        continue;
      }
    }
    m.tum_pairs = o.quick ? 10 : 50;
    m.sim_pairs = tum_only ? 0 : o.quick ? 10 : 40;
    m.gaps = o.quick || tum_only ? std::vector<int>{1} : std::vector<int>{1, 3, 5};
    m.log = o.log;  // each table as it is finished
    log("matching: G-ORB vs I-ORB ...\n");
    ASSIGN_OR_RETURN(MatchingReport report, BuildMatchingReport(m));
    body += absl::StrCat(
        "## Matching: G-ORB vs I-ORB (paper 002 Table 3)\n\nShare of correct matches at 3 px "
        "(paper 002 gives one figure per method over 10 unspecified pairs).\n\n",
        MatchingSummary(report), "\nAll variants and thresholds:\n\n");
    std::string details = report.markdown;
    // Drop the detail section's own level-2 heading.
    if (const size_t nl = details.find('\n'); details.rfind("## ", 0) == 0) details.erase(0, nl + 1);
    body += details;
    sum.matching = std::move(report);
    RETURN_IF_ERROR(part_done(part));
  }

  if (Wants(o, "laser")) {
    body += "## Laser: CARMEN grids, LaserSlam2D, place classes\n\n";
    if (FindCarmenFolder(o.data_dir).empty()) {
      sum.skipped.push_back(absl::StrCat("laser on CARMEN: ", o.data_dir,
                                         "/carmen_corrected is absent"));
      body += "CARMEN logs: skipped (data absent).\n\n";
    } else {
      CarmenOptions c;
      std::vector<CarmenLogSpec> logs = DefaultCarmenLogs();
      if (o.quick) {
        c.slam_fraction = 0.25;
        logs.resize(1);  // ACES
      }
      log("laser: CARMEN logs ...\n");
      ASSIGN_OR_RETURN(sum.carmen, EvaluateCarmenLogs(o.data_dir, o.out_dir, c, logs));
      body += CarmenMarkdown(sum.carmen, c, "###") + "\n";
      for (const CarmenLogResult& r : sum.carmen) {
        body += absl::StrFormat("![%s](%s.png)\n", r.name, r.name);
      }
      body += "\n";
    }
    std::vector<std::string> tours = {"hotel5", "office", "loop"};
    if (o.quick) tours.resize(2);
    for (const std::string& t : tours) {
      log(absl::StrCat("laser: place classes on the ", t, " tour ...\n"));
      ASSIGN_OR_RETURN(PlaceClassResult r, EvaluatePlaceClass(t));
      sum.place_class.push_back(std::move(r));
    }
    body += absl::StrCat(
        "### Corridor place classes against the simulator's truth\n\nThe corridor tracker "
        "(libs/laser, paper 000 §3.1) on every scan (10 Hz, exact odometry) of each built-in "
        "tour, against the class derived from the world's free space with the same definitions "
        "and thresholds. Paper 000 gives no place-class accuracy to compare with.\n\n",
        PlaceClassTable(sum.place_class), "\n");
    RETURN_IF_ERROR(part_done("laser"));
  }

  if (Wants(o, "place")) {
    PlaceRecognitionOptions p;
    if (o.quick) {
      p.vocabulary_k = 8;
      p.vocabulary_L = 3;
      p.training_frames = 40;
      p.kidnapped_queries = 20;
      p.nearby_stride = 3;
      p.office_spacing_m = 1.5;
    }
    log("place: BoW place recognition ...\n");
    ASSIGN_OR_RETURN(sum.place_recognition, EvaluatePlaceRecognition(p, &sum.vocabulary, o.log));
    body += absl::StrCat("## Place recognition: bag of words (paper 000 eqs 22–23)\n\n",
                         PlaceRecognitionTable(sum.place_recognition, sum.vocabulary), "\n");
    RETURN_IF_ERROR(part_done("place"));
  }

  for (const std::string part : {"vo", "vo-tum"}) {
    if (!Wants(o, part)) continue;
    VoReportOptions v;
    const fs::path tum = fs::path(o.data_dir) / "tum_fr1_rpy";
    if (!o.data_dir.empty() && fs::is_directory(tum)) v.tum_folder = tum.string();
    v.quick = o.quick;
    v.simulator = part == std::string("vo");
    v.tum_starts = o.tum_starts;
    v.tum_extractors = o.tum_extractors;
    v.log = o.log;
    log(v.simulator ? "vo: monocular front end on the simulator and TUM fr1_rpy ...\n"
                    : "vo-tum: monocular front end on TUM fr1_rpy ...\n");
    ASSIGN_OR_RETURN(VoReport report, BuildVoReport(v));
    for (const std::string& k : report.skipped) sum.skipped.push_back(k);
    body += absl::StrCat(
        "## Monocular visual odometry: G-ORB vs I-ORB, rotation-aware keyframes (paper 002 "
        "Table 4)\n\n",
        report.markdown);
    sum.vo = std::move(report);
    RETURN_IF_ERROR(part_done(part));
  }

  if (Wants(o, "ate")) {
    const fs::path evo = fs::path(o.data_dir) / "trajectories_evo";
    body += "## ATE implementation against evo's own results\n\n";
    if (o.data_dir.empty() || !fs::is_directory(evo / "res_files")) {
      sum.skipped.push_back(absl::StrCat("ate against evo: ", evo.string(), " is absent"));
      body += "Skipped (data absent).\n\n";
    } else {
      log("ate: libs/trajectory_eval against evo's result files ...\n");
      ASSIGN_OR_RETURN(EvoCheckReport report, BuildEvoCheckReport(evo.string()));
      body += report.markdown + "\n";
      sum.evo = std::move(report);
    }
    RETURN_IF_ERROR(part_done("ate"));
  }

  RETURN_IF_ERROR(write_report(/*done=*/true));
  return sum;
}

}  // namespace signmap::slam_eval
