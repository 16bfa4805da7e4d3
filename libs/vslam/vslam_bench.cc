// vslam_bench: per-frame tracking time of VisualOdometry::Track at 640×480
// on one thread (cv::setNumThreads(1), local BA with 1 Ceres thread), over a
// simulator drive of hotel5 ('easy' images, 10 Hz, forward camera). Frames
// are rendered before timing. Time is the calling thread's CPU time, so other
// processes on a shared machine do not inflate it.
//
// Counters (ms): median / max over all tracked frames, over frames WITHOUT a
// keyframe insertion (the issue's "no frame over 100 ms outside keyframe
// insertion"), and over keyframe frames (tracking + local mapping + local
// BA). Goal (issue 5): median <= 20 ms. The scale window (local_mapping.h)
// runs synchronously (deferred:0) or on its worker thread (deferred:1,
// scale_window.h): the CPU time of the tracking thread does not count the
// worker, so wall time is reported too — max_wall_ms (the frames' wall-time
// max, what the caller of Track waits), wait_ms_total / wait_ms_max (the
// tracking thread's wall-time waits for the worker at the merges) and
// max_wall_window_ms (the max over the frames where a window ran
// synchronously or was merged).
//
// BM_Relocalize: CPU time of one relocalization attempt (relocalizer.h: BoW
// vector + database query + matching + PnP RANSAC + refinement; ORB
// extraction excluded) of 20 frames of a second drive (seed 2) against the
// map the sequence builds with the committed vocabulary
// ($SIGNMAP_SOURCE_DIR/libs/vslam/data). Counters: median / max ms and the
// number of successful attempts.
//
//   vslam_bench [--benchmark_filter=...]   (env VSLAM_BENCH_FRAMES, default 200;
//   VSLAM_BENCH_ODOMETRY_EDGES=0 turns local BA's odometry edges off, for
//   comparing their cost; VSLAM_BENCH_SCALE_WINDOW_PERIOD=0 turns local
//   mapping's scale window off)
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <vector>

#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/relocalizer.h"
#include "libs/vslam/sim_drive.h"
#include "libs/vslam/tracker.h"

namespace signmap::vslam {
namespace {

double WallMs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Sequence {
  std::vector<SimFrame> frames;
  Eigen::Isometry3d T_base_camera;
  CameraIntrinsics intrinsics;
};

const Sequence& GetSequence() {
  static const Sequence* seq = [] {
    auto* s = new Sequence();
    int n = 200;
    if (const char* e = std::getenv("VSLAM_BENCH_FRAMES")) n = std::max(10, std::atoi(e));
    auto drive = SimDrive::Create({});
    if (!drive.ok()) return s;
    s->T_base_camera = (*drive)->T_base_camera();
    s->intrinsics = (*drive)->intrinsics();
    SimFrame f;
    while (static_cast<int>(s->frames.size()) < n && (*drive)->Next(&f)) s->frames.push_back(f);
    return s;
  }();
  return *seq;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double Max(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
}

void BM_TrackSequence(benchmark::State& state) {
  cv::setNumThreads(1);
  const Sequence& seq = GetSequence();
  if (seq.frames.empty()) {
    state.SkipWithError("no simulator frames");
    return;
  }
  VisualOdometryOptions o;
  o.intrinsics = seq.intrinsics;
  o.T_base_camera = seq.T_base_camera;
  o.keyframes.rotation_aware = state.range(0) != 0;
  o.mapping.scale_window_deferred = state.range(1) != 0;
  if (const char* e = std::getenv("VSLAM_BENCH_ODOMETRY_EDGES"))
    o.mapping.ba.odometry_edges = std::atoi(e) != 0;
  if (const char* e = std::getenv("VSLAM_BENCH_SCALE_WINDOW_PERIOD"))
    o.mapping.scale_window_period = std::max(0, std::atoi(e));
  std::vector<double> all, no_kf, kf, wall, window_wall;
  int lost = 0, keyframes = 0, windows = 0;
  double wait_total = 0, wait_max = 0;
  for (auto _ : state) {
    all.clear();
    no_kf.clear();
    kf.clear();
    wall.clear();
    window_wall.clear();
    lost = keyframes = windows = 0;
    wait_total = wait_max = 0;
    auto vo = VisualOdometry::Create(o);
    if (!vo.ok()) {
      state.SkipWithError("VisualOdometry::Create failed");
      return;
    }
    for (const SimFrame& f : seq.frames) {
      const double w0 = WallMs();
      const double t0 = ThreadCpuMs();
      auto r = (*vo)->Track(f.stamp_s, f.grey, f.odometry.pose_odom_base);
      const double ms = ThreadCpuMs() - t0;
      const double wall_ms = WallMs() - w0;
      if (!r.ok()) {
        state.SkipWithError("Track failed");
        return;
      }
      if (r->state == TrackingState::kLost) ++lost;
      if (r->state != TrackingState::kOk) continue;  // initialization frames excluded
      all.push_back(ms);
      wall.push_back(wall_ms);
      (r->keyframe_inserted ? kf : no_kf).push_back(ms);
      if (r->mapping.scale_window_ran) {
        ++windows;
        window_wall.push_back(wall_ms);
      }
      wait_total += r->mapping.scale_window_wait_ms;
      wait_max = std::max(wait_max, r->mapping.scale_window_wait_ms);
      keyframes += r->keyframe_inserted ? 1 : 0;
    }
  }
  state.counters["frames"] = static_cast<double>(all.size());
  state.counters["median_ms"] = Median(all);
  state.counters["max_ms"] = Max(all);
  state.counters["median_noKF_ms"] = Median(no_kf);
  state.counters["max_noKF_ms"] = Max(no_kf);
  state.counters["median_KF_ms"] = Median(kf);
  state.counters["max_KF_ms"] = Max(kf);
  state.counters["max_wall_ms"] = Max(wall);
  state.counters["median_wall_ms"] = Median(wall);
  state.counters["windows"] = windows;
  state.counters["max_wall_window_ms"] = Max(window_wall);
  state.counters["wait_ms_total"] = wait_total;
  state.counters["wait_ms_max"] = wait_max;
  state.counters["keyframes"] = keyframes;
  state.counters["lost"] = lost;
}
BENCHMARK(BM_TrackSequence)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->ArgNames({"rotation_aware", "deferred"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

void BM_Relocalize(benchmark::State& state) {
  cv::setNumThreads(1);
  const Sequence& seq = GetSequence();
  absl::StatusOr<std::string> path = SimVocabularyPath();
  if (seq.frames.empty() || !path.ok()) {
    state.SkipWithError("no simulator frames or SIGNMAP_SOURCE_DIR unset");
    return;
  }
  auto voc = LoadVocabularyFile(*path);
  if (!voc.ok()) {
    state.SkipWithError("vocabulary not loaded");
    return;
  }
  VisualOdometryOptions o;
  o.intrinsics = seq.intrinsics;
  o.T_base_camera = seq.T_base_camera;
  o.vocabulary = *voc;
  auto vo = VisualOdometry::Create(o);
  if (!vo.ok()) {
    state.SkipWithError("VisualOdometry::Create failed");
    return;
  }
  for (const SimFrame& f : seq.frames)
    if (!(*vo)->Track(f.stamp_s, f.grey, f.odometry.pose_odom_base).ok()) return;
  // Query frames: a second drive (other noise), every 10th frame.
  SimDriveOptions d;
  d.seed = 2;
  auto drive = SimDrive::Create(d);
  auto extractor = vision::CreateOrbExtractor(o.orb);
  auto camera = PinholeCamera::Create(o.intrinsics);
  if (!drive.ok() || !extractor.ok() || !camera.ok()) {
    state.SkipWithError("setup failed");
    return;
  }
  std::vector<Frame> queries;
  SimFrame f;
  for (int k = 0; k < static_cast<int>(seq.frames.size()) && (*drive)->Next(&f); ++k) {
    if (k % 10 != 5) continue;
    auto frame = MakeFrame(k, f.stamp_s, f.grey, **extractor, *camera);
    if (frame.ok()) queries.push_back(*std::move(frame));
  }
  std::vector<double> ms;
  int ok = 0;
  for (auto _ : state) {
    ms.clear();
    ok = 0;
    for (const Frame& q : queries) {
      Frame frame = q;
      const double t0 = ThreadCpuMs();
      (void)ComputeFrameBow(**voc, (*vo)->direct_index_level(), &frame);
      auto r = Relocalize(*camera, (*vo)->map(), *(*vo)->keyframe_database(), o.relocalization, &frame);
      ms.push_back(ThreadCpuMs() - t0);
      ok += r.ok() && r->ok;
    }
  }
  state.counters["attempts"] = static_cast<double>(ms.size());
  state.counters["success"] = ok;
  state.counters["keyframes"] = static_cast<double>((*vo)->map().num_keyframes());
  state.counters["median_ms"] = Median(ms);
  state.counters["max_ms"] = Max(ms);
}
BENCHMARK(BM_Relocalize)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace signmap::vslam

BENCHMARK_MAIN();
