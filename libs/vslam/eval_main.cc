// signmap-eval-vslam: runs the visual front end over a simulator drive or a
// TUM RGB-D sequence and prints ATE, tracking losses, keyframe and map-point
// counts.
//
//   signmap-eval-vslam [--world hotel5|office|loop|PATH] [--distance_m 20]
//                      [--difficulty easy] [--rotation_aware 0|1] [--mu_deg 10]
//                      [--orb iorb|gorb] [--visual_only 0|1] [--seed 1]
//                      [--laps 1] [--loop_closing 0|1]
//   signmap-eval-vslam --tum FOLDER [--start_frame 0] [--max_frames 0]
//                      [--rotation_aware 0|1] [--mu_deg 10] [--orb iorb|gorb]
//                      [--init_min_frames 5] [--kf_max_frames 10]
// With --tum the tracker runs without odometry (visual_only) on the RGB
// images with the freiburg1 calibration; ATE is Sim(3)-aligned.
#include <cstdio>
#include <string>

#include "absl/strings/numbers.h"
#include "libs/sim/recorder.h"
#include "libs/vslam/evaluation.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/tum_evaluation.h"

int main(int argc, char** argv) {
  signmap::vslam::SimEvalOptions o;
  std::string tum, orb = "iorb";
  int start_frame = 0, max_frames = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    bool ok = true;
    if (flag == "--world") {
      o.drive.world = value;
    } else if (flag == "--distance_m") {
      ok = absl::SimpleAtod(value, &o.max_distance_m);
    } else if (flag == "--difficulty") {
      auto d = signmap::sim::ParseDifficulty(value);
      ok = d.ok();
      if (ok) o.drive.difficulty = *d;
    } else if (flag == "--rotation_aware") {
      o.vo.keyframes.rotation_aware = value == "1" || value == "true";
    } else if (flag == "--mu_deg") {
      ok = absl::SimpleAtod(value, &o.vo.keyframes.rotation_threshold_deg);
    } else if (flag == "--orb") {
      orb = value;
      ok = orb == "iorb" || orb == "gorb";
    } else if (flag == "--visual_only") {
      o.vo.visual_only.enabled = value == "1" || value == "true";
    } else if (flag == "--kf_max_frames") {
      ok = absl::SimpleAtoi(value, &o.vo.keyframes.max_frames);
    } else if (flag == "--init_min_frames") {
      ok = absl::SimpleAtoi(value, &o.vo.visual_only.init_min_frames);
    } else if (flag == "--tum") {
      tum = value;
    } else if (flag == "--start_frame") {
      ok = absl::SimpleAtoi(value, &start_frame);
    } else if (flag == "--max_frames") {
      ok = absl::SimpleAtoi(value, &max_frames);
    } else if (flag == "--laps") {
      ok = absl::SimpleAtoi(value, &o.drive.laps);
    } else if (flag == "--loop_closing") {
      // Loop closing (loop_closing.h) with the simulator vocabulary.
      o.vo.mapping.loop_closing.enabled = value == "1" || value == "true";
      if (o.vo.mapping.loop_closing.enabled && o.vo.vocabulary_path.empty()) {
        auto path = signmap::vslam::SimVocabularyPath();
        ok = path.ok();
        if (ok) o.vo.vocabulary_path = *path;
      }
    } else if (flag == "--seed") {
      int s = 1;
      ok = absl::SimpleAtoi(value, &s);
      o.drive.seed = static_cast<uint64_t>(s);
    } else {
      ok = false;
    }
    if (!ok) {
      std::fprintf(stderr, "signmap-eval-vslam: bad flag %s %s\n", flag.c_str(), value.c_str());
      return 2;
    }
  }
  o.vo.orb = orb == "gorb" ? signmap::vision::GOrbExtractorOptions()
                           : signmap::vision::IOrbExtractorOptions();
  const std::string title =
      (tum.empty() ? o.drive.world : tum) + " " + (orb == "gorb" ? "G-ORB" : "I-ORB") +
      (o.vo.keyframes.rotation_aware ? " rotation-aware KF" : " standard KF") +
      (o.vo.visual_only.enabled || !tum.empty() ? " visual-only" : "");
  absl::StatusOr<signmap::vslam::SlamEvalResult> r;
  if (!tum.empty()) {
    signmap::vslam::TumEvalOptions t;
    t.folder = tum;
    t.vo = o.vo;
    t.start_frame = start_frame;
    t.max_frames = max_frames;
    r = signmap::vslam::EvaluateOnTum(t);
  } else {
    o.max_frames = max_frames;
    r = signmap::vslam::EvaluateOnSimulator(o);
  }
  if (!r.ok()) {
    std::fprintf(stderr, "signmap-eval-vslam: %s\n", r.status().ToString().c_str());
    return 1;
  }
  std::printf("%s\n", signmap::vslam::FormatSlamEval(title, *r).c_str());
  std::printf("first OK frame: %d\n", r->first_ok_frame);
  for (size_t i = 0; i < r->lost_reasons.size() && i < 20; ++i)
    std::printf("  %s\n", r->lost_reasons[i].c_str());
  return 0;
}
