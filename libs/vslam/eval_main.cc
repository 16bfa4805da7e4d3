// signmap-eval-vslam: runs the visual front end over a simulator drive or a
// TUM RGB-D sequence and prints ATE, tracking losses, keyframe and map-point
// counts.
//
//   signmap-eval-vslam [--world hotel5|office|loop|PATH] [--distance_m 20]
//                      [--difficulty easy] [--rotation_aware 0|1] [--mu_deg 10]
//                      [--orb iorb|gorb] [--visual_only 0|1] [--seed 1]
//                      [--laps 1] [--loop_closing 0|1] [--dump PREFIX]
//                      [--odometry_edges 0|1] [--planar_sigma_rad 0.003]
//                      [--planar_sigma_m 0.01] [--odometry_prior_sigma 0.05]
//                      [--odometry_noise_scale 1] [--global_ba ITERATIONS]
//                      [--half_resolution 0|1] [--speed_m_s 0.5]
//                      [--num_features 1000] [--scale_window_period 20]
//                      [--scale_window_keyframes 50] [--scale_window_iterations 5]
//                      [--scale_window_deferred 0|1] [--scale_window_merge_keyframes 5]
//                      [--odometry_pose_prior 0|1] [--odometry_pose_prior_max_chi2 100]
//   signmap-eval-vslam --tum FOLDER [--start_frame 0] [--max_frames 0]
//                      [--rotation_aware 0|1] [--mu_deg 10] [--orb iorb|gorb]
//                      [--init_min_frames 5] [--kf_max_frames 10]
// With --tum the tracker runs without odometry (visual_only) on the RGB
// images with the freiburg1 calibration; ATE is Sim(3)-aligned.
// --dump PREFIX writes TUM trajectories (camera in `map`, unaligned) for
// error curves: PREFIX_{est,truth,odom}.txt (frames tracked OK) and
// PREFIX_kf_{est,truth,odom}.txt (the final map's keyframes), and
// PREFIX_frames.txt (per frame: state, tracked points, keyframe, local BA
// residuals, reason; SlamEvalResult::frame_log).
#include <cstdio>
#include <string>

#include <Eigen/Geometry>

#include "absl/strings/numbers.h"
#include "libs/sim/recorder.h"
#include "libs/vslam/evaluation.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/tum_evaluation.h"

namespace {

bool WriteTum(const std::string& path, const signmap::trajectory_eval::Trajectory& t) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  for (size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d p = t.poses[i].translation();
    const Eigen::Quaterniond q(t.poses[i].linear());
    std::fprintf(f, "%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", t.stamps_s[i], p.x(), p.y(),
                 p.z(), q.x(), q.y(), q.z(), q.w());
  }
  return std::fclose(f) == 0;
}

// Length of the polyline through the positions of `t` [m].
double PathLength(const signmap::trajectory_eval::Trajectory& t) {
  double length = 0;
  for (size_t i = 1; i < t.size(); ++i) length += (t.position(i) - t.position(i - 1)).norm();
  return length;
}

bool WriteLines(const std::string& path, const std::vector<std::string>& lines) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  for (const std::string& l : lines) std::fprintf(f, "%s\n", l.c_str());
  return std::fclose(f) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  signmap::vslam::SimEvalOptions o;
  std::string tum, orb = "iorb", dump;
  int start_frame = 0, max_frames = 0, num_features = 0;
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
    } else if (flag == "--odometry_edges") {
      o.vo.mapping.ba.odometry_edges = value == "1" || value == "true";
    } else if (flag == "--planar_sigma_rad") {
      ok = absl::SimpleAtod(value, &o.vo.mapping.ba.planar_sigma_rad);
    } else if (flag == "--planar_sigma_m") {
      ok = absl::SimpleAtod(value, &o.vo.mapping.ba.planar_sigma_m);
    } else if (flag == "--odometry_prior_sigma") {
      // Absolute odometry prior of local BA, the same σ for rad and m; 0 = off.
      double sigma = 0;
      ok = absl::SimpleAtod(value, &sigma);
      o.vo.mapping.ba.odometry_prior_sigma_rad = o.vo.mapping.ba.odometry_prior_sigma_m = sigma;
    } else if (flag == "--odometry_noise_scale") {
      // Scales the variances of the odometry edges' noise model (local_ba.h).
      double k = 1;
      ok = absl::SimpleAtod(value, &k) && k > 0;
      auto& n = o.vo.mapping.ba.odometry_noise;
      n.alpha1 *= k;
      n.alpha2 *= k;
      n.alpha3 *= k;
      n.alpha4 *= k;
    } else if (flag == "--half_resolution") {
      // 320×240, f = 262.5 px (as the loop-closing test).
      if (value == "1" || value == "true") {
        auto& in = o.drive.intrinsics;
        in.width_px = in.width_px / 2;
        in.height_px = in.height_px / 2;
        in.fx /= 2;
        in.fy /= 2;
        in.cx = (in.cx + 0.5) / 2 - 0.5;
        in.cy = (in.cy + 0.5) / 2 - 0.5;
      }
    } else if (flag == "--num_features") {
      ok = absl::SimpleAtoi(value, &num_features) && num_features > 0;
    } else if (flag == "--speed_m_s") {
      ok = absl::SimpleAtod(value, &o.drive.cruise_speed_m_s) && o.drive.cruise_speed_m_s > 0;
    } else if (flag == "--scale_window_period") {
      // Scale window of local mapping (local_mapping.h): period in keyframes, 0 = off.
      ok = absl::SimpleAtoi(value, &o.vo.mapping.scale_window_period);
    } else if (flag == "--scale_window_keyframes") {
      ok = absl::SimpleAtoi(value, &o.vo.mapping.scale_window_keyframes);
    } else if (flag == "--scale_window_iterations") {
      ok = absl::SimpleAtoi(value, &o.vo.mapping.scale_window_iterations);
    } else if (flag == "--scale_window_deferred") {
      // Deferred scale window (scale_window.h): worker thread, merged later.
      o.vo.mapping.scale_window_deferred = value == "1" || value == "true";
    } else if (flag == "--scale_window_merge_keyframes") {
      ok = absl::SimpleAtoi(value, &o.vo.mapping.scale_window_merge_keyframes);
    } else if (flag == "--odometry_pose_prior") {
      // Per-frame odometry pose prior of the tracker (tracker.h), off by default.
      o.vo.odometry_pose_prior = value == "1" || value == "true";
    } else if (flag == "--odometry_pose_prior_max_chi2") {
      ok = absl::SimpleAtod(value, &o.vo.odometry_pose_prior_max_chi2);
    } else if (flag == "--global_ba") {
      // Full BA after a loop correction (loop_closing.h), iterations; 0 = off.
      ok = absl::SimpleAtoi(value, &o.vo.mapping.loop_closing.global_ba_iterations);
    } else if (flag == "--dump") {
      dump = value;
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
  if (num_features > 0) o.vo.orb.num_features = num_features;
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
  // Scale check: the final map's keyframe path against the truth's at the
  // same frames (a visual scale drift shows as a ratio away from 1).
  const double kf_est_m = PathLength(r->keyframe_estimate);
  const double kf_truth_m = PathLength(r->keyframe_truth);
  std::printf("keyframe path %.3f m, truth %.3f m (ratio %.4f); frame path %.3f m, truth %.3f m\n",
              kf_est_m, kf_truth_m, kf_truth_m > 0 ? kf_est_m / kf_truth_m : 0.0,
              PathLength(r->estimate), PathLength(r->truth));
  if (!dump.empty()) {
    const bool ok = WriteTum(dump + "_est.txt", r->estimate) &&
                    WriteTum(dump + "_truth.txt", r->truth) &&
                    WriteTum(dump + "_odom.txt", r->odometry) &&
                    WriteTum(dump + "_kf_est.txt", r->keyframe_estimate) &&
                    WriteTum(dump + "_kf_truth.txt", r->keyframe_truth) &&
                    WriteTum(dump + "_kf_odom.txt", r->keyframe_odometry) &&
                    WriteLines(dump + "_frames.txt", r->frame_log);
    if (!ok) {
      std::fprintf(stderr, "signmap-eval-vslam: --dump %s: cannot write\n", dump.c_str());
      return 1;
    }
  }
  for (size_t i = 0; i < r->lost_reasons.size() && i < 20; ++i)
    std::printf("  %s\n", r->lost_reasons[i].c_str());
  return 0;
}
