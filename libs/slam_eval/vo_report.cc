#include "libs/slam_eval/vo_report.h"

#include <algorithm>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/vision/orb_extractor.h"
#include "libs/vslam/tum_evaluation.h"

namespace signmap::slam_eval {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

vision::OrbExtractorOptions Extractor(const std::string& name) {
  return name == "G-ORB" ? vision::GOrbExtractorOptions() : vision::IOrbExtractorOptions();
}

std::string Rule(bool rotation_aware) { return rotation_aware ? "rotation-aware" : "standard"; }

std::string Metres(double v, int frames) {
  return frames > 0 ? absl::StrFormat("%.3f", v) : std::string("–");
}

// LOST frames grouped by the tracker's reason (the text before its first
// ':', e.g. "too few matches"), most frequent first: "too few matches 240,
// textureless image 10"; "–" when none.
std::string LostReasonSummary(const vslam::SlamEvalResult& r) {
  std::map<std::string, int> count;
  for (const std::string& line : r.lost_reasons) {
    // "frame 12: too few matches: 3 of 250 local map points < 15"
    std::string why = line.substr(std::min(line.size(), line.find(": ") + 2));
    why = why.substr(0, why.find(':'));
    ++count[why.empty() ? "?" : why];
  }
  std::vector<std::pair<int, std::string>> sorted;
  for (const auto& [why, n] : count) sorted.emplace_back(-n, why);
  std::sort(sorted.begin(), sorted.end());
  std::string out;
  for (const auto& [n, why] : sorted) absl::StrAppend(&out, out.empty() ? "" : ", ", why, " ", -n);
  return out.empty() ? "–" : out;
}

// Paper 002 Table 4 (TUM fr1_desk, fr1_desk2, fr1_xyz; five runs each, the
// paper does not say which statistic): keyframes, map points, RMSE [m].
constexpr const char* kPaperTable4 =
    "| paper 002 Table 4 sequence | keyframes G-ORB / I-ORB | map points G-ORB / I-ORB | RMSE "
    "[m] G-ORB / I-ORB |\n|---|---|---|---|\n"
    "| fr1_desk (9.62 m) | 68 / 79 | 3157 / 4129 | 0.075 / 0.019 |\n"
    "| fr1_desk2 (10.16 m) | 121 / 138 | 4236 / 5714 | 0.303 / 0.140 |\n"
    "| fr1_xyz (7.11 m) | 31 / 33 | 1714 / 1827 | 0.168 / 0.032 |\n";

std::string SimTable(const std::vector<VoRun>& runs) {
  std::string md =
      "| drive | extractor | keyframe rule | frames | OK / lost / not init. | keyframes in map "
      "(inserted, by rotation) | map points (on a surface) | ATE SE(3) [m] | ATE Sim(3) [m] | "
      "odometry ATE SE(3) [m] | final keyframes ATE SE(3) [m] (odometry; keyframes) | Track median "
      "[ms, wall] |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const VoRun& v : runs) {
    const vslam::SlamEvalResult& r = v.result;
    md += absl::StrFormat(
        "| %s %.0f m | %s | %s | %d | %d / %d / %d | %d (%d, %d) | %d (%.0f %%) | %s | %s | %s | "
        "%s (%s; %d) | %.1f |\n",
        v.source, r.distance_m, v.extractor, Rule(v.rotation_aware), r.frames, r.ok_frames,
        r.lost_frames, r.not_initialized_frames, r.keyframes, r.keyframes_inserted,
        r.rotation_keyframes, r.map_points, 100 * r.map_points_on_surface,
        Metres(r.ate_rmse_m, r.ok_frames >= 3 ? r.ok_frames : 0) +
            (r.ate_alignment == "SE(3)" ? "" : " (unaligned)"),
        Metres(r.sim3_ate_rmse_m, r.sim3_ate_frames) +
            (r.sim3_alignment == "Sim(3)" ? "" : " (origin + scale)"),
        Metres(r.odometry_ate_rmse_m, r.ok_frames >= 3 ? r.ok_frames : 0),
        Metres(r.keyframe_ate_rmse_m, r.keyframe_ate_count),
        Metres(r.keyframe_odometry_ate_rmse_m, r.keyframe_ate_count), r.keyframe_ate_count,
        Median(r.track_ms));
  }
  return md;
}

std::string TumTable(const std::vector<VoRun>& runs) {
  std::string md =
      "| start frame | extractor | keyframe rule | frames | first OK frame | OK | LOST | LOST by "
      "reason | not init. | resets | keyframes inserted (by rotation) | map points | Sim(3) ATE "
      "[m] (frames) | motionless estimate's Sim(3) ATE [m] | Track median [ms, wall] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const VoRun& v : runs) {
    const vslam::SlamEvalResult& r = v.result;
    md += absl::StrFormat(
        "| %d | %s | %s | %d | %s | %d | %d | %s | %d | %d | %d (%d) | %d | %s (%d) | %s | %.1f |\n",
        v.start_frame, v.extractor, Rule(v.rotation_aware), r.frames,
        r.first_ok_frame >= 0 ? absl::StrCat(r.first_ok_frame) : std::string("never"),
        r.ok_frames, r.lost_frames, LostReasonSummary(r), r.not_initialized_frames, r.resets, r.keyframes_inserted,
        r.rotation_keyframes, r.map_points, Metres(r.sim3_ate_rmse_m, r.sim3_ate_frames),
        r.sim3_ate_frames, Metres(r.sim3_static_rmse_m, r.sim3_ate_frames), Median(r.track_ms));
  }
  return md;
}

const VoRun* FindRun(const std::vector<VoRun>& runs, const std::string& source,
                     const std::string& extractor, bool rotation_aware, int start) {
  for (const VoRun& v : runs) {
    if (v.source == source && v.extractor == extractor && v.rotation_aware == rotation_aware &&
        v.start_frame == start) {
      return &v;
    }
  }
  return nullptr;
}

// Paper 002 Table 4's form: G-ORB with the standard keyframe rule against
// I-ORB with the rotation-aware rule (the paper compares the two complete
// systems), final-map keyframes and map points, Sim(3) ATE RMSE (monocular,
// as the paper's ORB-SLAM runs).
std::string OursInTable4Form(const VoReport& report) {
  std::string md =
      "| our sequence | keyframes G-ORB / I-ORB | map points G-ORB / I-ORB | Sim(3) ATE RMSE [m] "
      "G-ORB / I-ORB (frames in it) | resets G-ORB / I-ORB |\n|---|---|---|---|---|\n";
  auto row = [&](const std::string& name, const VoRun* g, const VoRun* i) {
    if (!g || !i) return;
    const vslam::SlamEvalResult &a = g->result, &b = i->result;
    md += absl::StrFormat("| %s | %d / %d | %d / %d | %s (%d) / %s (%d) | %d / %d |\n", name,
                          a.keyframes, b.keyframes, a.map_points, b.map_points,
                          Metres(a.sim3_ate_rmse_m, a.sim3_ate_frames), a.sim3_ate_frames,
                          Metres(b.sim3_ate_rmse_m, b.sim3_ate_frames), b.sim3_ate_frames,
                          a.resets, b.resets);
  };
  for (const VoRun& v : report.sim) {
    if (v.extractor != "G-ORB" || v.rotation_aware) continue;
    row(absl::StrFormat("simulator %s (%.1f m)", v.source, v.result.distance_m), &v,
        FindRun(report.sim, v.source, "I-ORB", true, 0));
  }
  for (const VoRun& v : report.tum) {
    if (v.extractor != "G-ORB" || v.rotation_aware) continue;
    row(absl::StrFormat("tum_fr1_rpy from frame %d (%d frames)", v.start_frame, v.result.frames),
        &v, FindRun(report.tum, v.source, "I-ORB", true, v.start_frame));
  }
  return md;
}

// Tracking losses on TUM fr1_rpy, standard vs rotation-aware rule.
std::string TumLossSummary(const std::vector<VoRun>& runs) {
  std::string md =
      "| start frame | extractor | frames | LOST standard → rotation-aware | resets | OK | keyframes "
      "inserted (by rotation) |\n|---|---|---|---|---|---|---|\n";
  for (const VoRun& v : runs) {
    if (v.rotation_aware) continue;
    const VoRun* r = FindRun(runs, v.source, v.extractor, true, v.start_frame);
    if (!r) continue;
    const vslam::SlamEvalResult &a = v.result, &b = r->result;
    md += absl::StrFormat("| %d | %s | %d | %d → %d | %d → %d | %d → %d | %d (%d) → %d (%d) |\n",
                          v.start_frame, v.extractor, a.frames, a.lost_frames, b.lost_frames,
                          a.resets, b.resets, a.ok_frames, b.ok_frames, a.keyframes_inserted,
                          a.rotation_keyframes, b.keyframes_inserted, b.rotation_keyframes);
  }
  return md;
}

// ORB-SLAM's standard rule inserts at the latest after `fps` frames: 30 at
// TUM's 30 Hz (the simulator's 10 Hz keeps the default 10).
constexpr int kTumMaxFrames = 30;
// --quick: the first 5 s of the TUM sequence.
constexpr int kTumQuickFrames = 150;

}  // namespace

std::string FormatTumRun(const std::string& title, const vslam::SlamEvalResult& r) {
  const double max_ms = r.track_ms.empty() ? 0 : *std::max_element(r.track_ms.begin(),
                                                                    r.track_ms.end());
  return absl::StrFormat(
      "%s: %d frames; first OK frame %s; OK %d, LOST %d (resets %d), not initialized %d; Sim(3) "
      "ATE RMSE %s m over %d frames (motionless estimate %s m); keyframes %d in map (%d "
      "inserted, %d by rotation); map points %d; Track median %.1f ms, max %.1f ms; LOST by "
      "reason: %s",
      title, r.frames,
      r.first_ok_frame >= 0 ? absl::StrCat(r.first_ok_frame) : std::string("never"), r.ok_frames,
      r.lost_frames, r.resets, r.not_initialized_frames,
      Metres(r.sim3_ate_rmse_m, r.sim3_ate_frames), r.sim3_ate_frames, Metres(r.sim3_static_rmse_m, r.sim3_ate_frames), r.keyframes,
      r.keyframes_inserted, r.rotation_keyframes, r.map_points, Median(r.track_ms), max_ms,
      LostReasonSummary(r));
}

absl::StatusOr<VoReport> BuildVoReport(const VoReportOptions& o) {
  for (int start : o.tum_starts)
    if (start < 0) return absl::InvalidArgumentError("tum_starts: a start frame is < 0");
  for (const std::string& ex : o.tum_extractors)
    if (ex != "G-ORB" && ex != "I-ORB")
      return absl::InvalidArgumentError(
          absl::StrCat("tum_extractors: unknown extractor \"", ex, "\" (G-ORB or I-ORB)"));
  VoReport report;
  auto log = [&](const std::string& s) {
    if (o.log) *o.log << s << "\n" << std::flush;
  };
  const std::vector<std::string> extractors =
      o.quick ? std::vector<std::string>{"I-ORB"} : std::vector<std::string>{"G-ORB", "I-ORB"};
  const std::vector<std::string> worlds =
      !o.simulator ? std::vector<std::string>{}
      : o.quick    ? std::vector<std::string>{"hotel5"}
                   : std::vector<std::string>{"hotel5", "office", "loop"};
  for (const std::string& world : worlds) {
    for (const std::string& ex : extractors) {
      for (bool rot : {false, true}) {
        vslam::SimEvalOptions s;
        s.drive.world = world;
        s.max_distance_m = o.quick ? 10.0 : 40.0;
        s.vo.orb = Extractor(ex);
        s.vo.keyframes.rotation_aware = rot;
        absl::StatusOr<vslam::SlamEvalResult> r = vslam::EvaluateOnSimulator(s);
        if (!r.ok()) return r.status();
        log(vslam::FormatSlamEval(absl::StrCat("vo: ", world, " ", ex, " ", Rule(rot)), *r));
        report.sim.push_back({world, ex, rot, 0, *std::move(r)});
      }
    }
  }
  if (o.tum_folder.empty()) {
    report.skipped.push_back("vo on TUM fr1_rpy: the sequence folder is absent");
  } else {
    const std::vector<int> starts = !o.tum_starts.empty() ? o.tum_starts
                                    : o.quick            ? std::vector<int>{0}
                                                         : std::vector<int>{0, 150, 300};
    const std::vector<std::string> tum_extractors =
        !o.tum_extractors.empty() ? o.tum_extractors
        : o.quick                 ? std::vector<std::string>{"G-ORB"}
                                  : std::vector<std::string>{"G-ORB", "I-ORB"};
    for (int start : starts) {
      for (const std::string& ex : tum_extractors) {
        for (bool rot : {false, true}) {
          vslam::TumEvalOptions t;
          t.folder = o.tum_folder;
          t.start_frame = start;
          t.max_frames = o.quick ? kTumQuickFrames : 0;
          t.vo.orb = Extractor(ex);
          t.vo.keyframes.rotation_aware = rot;
          t.vo.keyframes.max_frames = kTumMaxFrames;
          absl::StatusOr<vslam::SlamEvalResult> r = vslam::EvaluateOnTum(t);
          if (!r.ok()) return r.status();
          log(FormatTumRun(absl::StrCat("vo: tum_fr1_rpy from ", start, " ", ex, " ", Rule(rot)),
                           *r));
          report.tum.push_back({"tum_fr1_rpy", ex, rot, start, *std::move(r)});
        }
      }
    }
  }

  const vslam::VisualOdometryOptions defaults;
  std::string& md = report.markdown;
  md += absl::StrFormat(
      "The monocular front end of libs/vslam (E/H initialization, PnP + RANSAC tracking on the "
      "local map, motion-only LM, local BA) with G-ORB or I-ORB features (libs/vision) and the "
      "standard ORB-SLAM keyframe rule, alone or with paper 002's rotation-aware insertion (μ = "
      "%.0f°, within %d frames, > %d tracked points). Paper 002 reports Table 4 on other TUM "
      "sequences (below for reference); its keyframe and map-point counts depend on sequence "
      "length and are not comparable with ours.\n\n%s\n",
      defaults.keyframes.rotation_threshold_deg, defaults.keyframes.rotation_window_frames,
      defaults.keyframes.rotation_min_tracked, kPaperTable4);
  if (o.simulator) {
  md += absl::StrFormat(
      "### Simulator drives (wheel odometry as prior and scale)\n\nThe first %.0f m of each "
      "tour, easy difficulty, 10 Hz, 640×480, seed 1. ATE over the frames tracked OK against "
      "the simulator's camera truth (optical frame); SE(3) keeps the odometry's metric scale, "
      "Sim(3) also fits a scale (as for monocular SLAM); the odometry-only camera trajectory on "
      "the same frames is the baseline. Collinear positions (a straight corridor) make "
      "Umeyama degenerate: “unaligned” compares in `map` directly (`map` is the odometry "
      "frame), “origin + scale” takes both trajectories relative to their first pose and fits "
      "the scale only. Lost = LOST or re-initializing after a reset.\n\n",
      o.quick ? 10.0 : 40.0);
  md += SimTable(report.sim) + "\n";
  md += absl::StrCat(
      "### Ours in the form of paper 002 Table 4\n\nG-ORB with the standard keyframe rule "
      "against I-ORB with the rotation-aware rule (the paper compares the two complete "
      "systems); keyframes and map points of the final map, Sim(3) ATE over the frames tracked "
      "OK (TUM: the map with most OK frames). A reset starts a new map, so after one the counts "
      "are those of the last map only, and two ATEs over different frame sets are not "
      "comparable. Other sequences than the paper's: compare the direction of the "
      "differences, not the values.\n\n",
      OursInTable4Form(report), "\n");
  }
  md += "### TUM fr1_rpy (visual only: no odometry)\n\n";
  if (report.tum.empty()) {
    md += "Skipped: the sequence folder is absent.\n\n";
  } else {
    md += absl::StrFormat(
        "RGB frames (30 Hz) → grey, freiburg1 calibration with its distortion, no odometry: "
        "constant-velocity motion prior, initialization by parallax from %d frames after the "
        "reference on, initial median depth = 1 (scale arbitrary), standard keyframe rule "
        "at most %d frames apart (ORB-SLAM: the frame rate). %s Sim(3) ATE against "
        "groundtruth.txt (evo association, 0.02 s) over the OK frames of the map with most OK "
        "frames (a reset starts a new map with a new scale). The camera centre of fr1_rpy moves "
        "little, so the ATE of a motionless estimate over the same frames is given as the "
        "floor an estimate must beat. Paper 002 gives no figures for fr1_rpy.\n\n",
        defaults.visual_only.init_min_frames, kTumMaxFrames,
        o.quick ? "First 150 frames (5 s) only (--quick)." : "Whole sequence from each start.");
    std::string episodes;
    for (const VoRun& v : report.tum) {
      int shown = 0, total = 0;
      for (const std::string& line : v.result.lost_reasons) {
        if (line.find(" [after OK frame ") == std::string::npos) continue;
        if (++total <= 12)
          absl::StrAppend(&episodes, "- from ", v.start_frame, " ", v.extractor, " ",
                          Rule(v.rotation_aware), ": ", line, "\n");
        shown = std::min(total, 12);
      }
      if (total > shown)
        absl::StrAppend(&episodes, "- from ", v.start_frame, " ", v.extractor, " ",
                        Rule(v.rotation_aware), ": … ", total - shown, " more\n");
    }
    md += absl::StrCat(
        "Loss episodes (the first LOST frame after an OK one; later frames of an episode and "
        "re-initialization after a reset are in the LOST count but not here), with the last OK "
        "frame's standing against the keyframe rules — paper 002's rotation rule can only have "
        "fired there if it was within 20 frames and μ of rotation of its keyframe:\n\n",
        episodes.empty() ? "none\n" : episodes, "\n");
    md += absl::StrCat("Tracking losses, standard → rotation-aware keyframe rule:\n\n",
                       TumLossSummary(report.tum), "\nAll figures:\n\n", TumTable(report.tum),
                       "\n");
  }
  return report;
}

}  // namespace signmap::slam_eval
