// signmap-eval-reloc: relocalization success rate, pose error and time over
// random kidnaps on the simulator (issue 5).
//
//   signmap-eval-reloc [--world hotel5] [--map_m 20] [--kidnaps 20] [--seed 1]
//
// 1. Maps the first --map_m metres of the world's tour (SimDrive, seed 1,
//    easy, 10 Hz) with the committed vocabulary ($SIGNMAP_SOURCE_DIR).
// 2. Each kidnap renders one view at a random pose of the mapped stretch
//    (along the tour within [1 m, map_m − 1 m], ±0.3 m lateral, ±10° yaw
//    about the tour heading; another image-noise seed than the map's) and
//    gives it to a fresh localization-only tracker on a copy of the map
//    (VisualOdometry::Create(options, map)): the tracker knows nothing of
//    the pose, so the frame is relocalized from scratch.
// 3. A kidnap succeeds when the tracker reports OK; its error is against the
//    rendered truth (the tracker's `map` is the simulator's map up to the
//    odometry drift at initialization). "Wrong" counts OK results more than
//    0.3 m or 5° off. Time: thread CPU of Track (ORB extraction included)
//    and of the relocalization alone (relocalizer.h, extraction excluded).
// Prints one row per kidnap and a summary. Exit 0, or 1 on an error.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "libs/sim/camera.h"
#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/relocalizer.h"
#include "libs/vslam/sim_drive.h"
#include "libs/vslam/tracker.h"

namespace {

using namespace signmap;         // NOLINT
using namespace signmap::vslam;  // NOLINT

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "error: %s\n", s.ToString().c_str());
  return 1;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  std::map<std::string, std::string> flags = {
      {"world", "hotel5"}, {"map_m", "20"}, {"kidnaps", "20"}, {"seed", "1"}};
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0 || !flags.count(k.substr(2))) {
      std::fprintf(stderr, "usage: %s [--world W] [--map_m 20] [--kidnaps 20] [--seed 1]\n",
                   argv[0]);
      return 2;
    }
    flags[k.substr(2)] = argv[i + 1];
  }
  double map_m = 20;
  int kidnaps = 20, seed = 1;
  if (!absl::SimpleAtod(flags["map_m"], &map_m) || !absl::SimpleAtoi(flags["kidnaps"], &kidnaps) ||
      !absl::SimpleAtoi(flags["seed"], &seed) || map_m < 3 || kidnaps < 1) {
    std::fprintf(stderr, "--map_m >= 3, --kidnaps >= 1, --seed: numbers\n");
    return 2;
  }
  absl::StatusOr<std::string> voc_path = SimVocabularyPath();
  if (!voc_path.ok()) return Fail(voc_path.status());
  auto voc = LoadVocabularyFile(*voc_path);
  if (!voc.ok()) return Fail(voc.status());

  // 1. The map.
  SimDriveOptions d;
  d.world = flags["world"];
  auto drive = SimDrive::Create(d);
  if (!drive.ok()) return Fail(drive.status());
  VisualOdometryOptions o;
  o.intrinsics = (*drive)->intrinsics();
  o.T_base_camera = (*drive)->T_base_camera();
  o.vocabulary = *voc;
  auto mapper = VisualOdometry::Create(o);
  if (!mapper.ok()) return Fail(mapper.status());
  SimFrame f;
  std::vector<Pose2D> path;  // truth along the mapped stretch
  int ok_frames = 0, frames = 0;
  while ((*drive)->Next(&f) && f.distance_m < map_m) {
    auto r = (*mapper)->Track(f.stamp_s, f.grey, f.odometry.pose_odom_base);
    if (!r.ok()) return Fail(r.status());
    ++frames;
    ok_frames += r->state == TrackingState::kOk;
    if (f.distance_m >= 1.0 && f.distance_m <= map_m - 1.0) path.push_back(f.T_map_base);
  }
  const Map& map = (*mapper)->map();
  std::printf("%s: mapped %.1f m, %d/%d frames OK, %zu keyframes, %zu points\n", d.world.c_str(),
              map_m, ok_frames, frames, map.num_keyframes(), map.num_points());
  if (path.empty()) return Fail(absl::FailedPreconditionError("nothing mapped"));

  // 2. Kidnaps.
  sim::CameraOptions cam;
  cam.intrinsics = o.intrinsics;
  cam.difficulty = d.difficulty;
  cam.seed = 4242 + seed;
  auto renderer = sim::CameraRenderer::Create((*drive)->world(), cam);
  if (!renderer.ok()) return Fail(renderer.status());
  auto camera = PinholeCamera::Create(o.intrinsics);
  if (!camera.ok()) return Fail(camera.status());
  auto extractor = vision::CreateOrbExtractor(o.orb);
  if (!extractor.ok()) return Fail(extractor.status());
  VisualOdometryOptions lo = o;
  lo.localization_only = true;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, path.size() - 1);
  std::uniform_real_distribution<double> lateral(-0.3, 0.3), yaw(-10.0, 10.0);
  int success = 0, wrong = 0;
  std::vector<double> t_err, r_err, track_ms, reloc_ms, kf_dist;
  std::printf("%4s %7s %7s %7s | %-6s %6s %8s %8s %8s %9s %9s\n", "#", "x_m", "y_m", "yaw_deg",
              "state", "kf", "kf_d_m", "err_m", "err_deg", "track_ms", "reloc_ms");
  for (int k = 0; k < kidnaps; ++k) {
    const Pose2D on_path = path[pick(rng)];
    const Pose2D pose = on_path * Pose2D{0.0, lateral(rng), yaw(rng) * M_PI / 180.0};
    const sim::RenderedView view = (*renderer)->Render(pose, d.mount, 100000 + k);
    cv::Mat grey;
    cv::cvtColor(view.bgr, grey, cv::COLOR_BGR2GRAY);
    auto vo = VisualOdometry::Create(lo, map);
    if (!vo.ok()) return Fail(vo.status());
    const double t0 = ThreadCpuMs();
    auto r = (*vo)->Track(1.0, grey, Pose2D{});
    const double ms = ThreadCpuMs() - t0;
    if (!r.ok()) return Fail(r.status());
    track_ms.push_back(ms);
    // The relocalization step alone on the same frame.
    auto frame = MakeFrame(0, 1.0, grey, **extractor, *camera);
    if (!frame.ok()) return Fail(frame.status());
    const double t1 = ThreadCpuMs();
    if (auto s = ComputeFrameBow(**voc, (*vo)->direct_index_level(), &*frame); !s.ok())
      return Fail(s);
    auto rr = Relocalize(*camera, map, *(*mapper)->keyframe_database(), o.relocalization, &*frame);
    reloc_ms.push_back(ThreadCpuMs() - t1);
    if (!rr.ok()) return Fail(rr.status());
    double et = NAN, er = NAN, kd = NAN;
    if (r->state == TrackingState::kOk) {
      et = (r->T_map_camera.translation() - view.T_map_camera.translation()).norm();
      er = Eigen::AngleAxisd(r->T_map_camera.linear().transpose() * view.T_map_camera.linear())
               .angle() *
           180.0 / M_PI;
      const KeyFrame* kf = map.keyframe(r->relocalized_keyframe_id);
      if (kf != nullptr) kd = (kf->CameraCentre() - view.T_map_camera.translation()).norm();
      if (et > 0.3 || er > 5.0) {
        ++wrong;
      } else {
        ++success;
        t_err.push_back(et);
        r_err.push_back(er);
        kf_dist.push_back(kd);
      }
    }
    std::printf("%4d %7.2f %7.2f %7.1f | %-6s %6lld %8.2f %8.3f %8.2f %9.1f %9.1f%s%s\n", k,
                pose.x_m, pose.y_m, pose.yaw_rad * 180.0 / M_PI, TrackingStateName(r->state),
                static_cast<long long>(r->relocalized_keyframe_id), kd, et, er, ms, reloc_ms.back(),
                r->state == TrackingState::kOk ? "" : "  ",
                r->state == TrackingState::kOk ? "" : r->reason.substr(0, 100).c_str());
  }
  std::printf(
      "\nsummary: %d/%d relocalized (%.0f %%), %d wrong (> 0.3 m or 5 deg); error median %.3f m / "
      "%.2f deg, "
      "max %.3f m / %.2f deg; keyframe distance median %.2f m, max %.2f m\n",
      success, kidnaps, 100.0 * success / kidnaps, wrong, Percentile(t_err, 0.5),
      Percentile(r_err, 0.5), Percentile(t_err, 1.0), Percentile(r_err, 1.0),
      Percentile(kf_dist, 0.5), Percentile(kf_dist, 1.0));
  std::printf(
      "time (thread CPU): Track median %.1f ms, max %.1f ms; relocalization alone median %.1f ms, "
      "max %.1f ms\n",
      Percentile(track_ms, 0.5), Percentile(track_ms, 1.0), Percentile(reloc_ms, 0.5),
      Percentile(reloc_ms, 1.0));
  return 0;
}
