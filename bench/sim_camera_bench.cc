// Frames per second of the simulated camera at 640x480 on one core, per
// difficulty, with and without depth and distortion, on the hotel5 world
// (45 m corridor, 30 doors with plates) while driving down the corridor.
//
//   cmake --build build --target sim_camera_bench
//   build/bin/sim_camera_bench --benchmark_counters_tabular=true
//
// Goal: > 30 frames/s for every configuration (items_per_second).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <opencv2/core.hpp>

#include "libs/sim/builtin_worlds.h"
#include "libs/sim/camera.h"

namespace signmap::sim {
namespace {

void BM_Render(benchmark::State& state, Difficulty difficulty, bool depth, bool distortion) {
  cv::setNumThreads(1);  // one core: OpenCV's filters and codecs would otherwise fan out
  absl::StatusOr<World> world = BuiltinWorld("hotel5");
  if (!world.ok()) {
    state.SkipWithError(std::string(world.status().message()).c_str());
    return;
  }
  CameraOptions options;
  options.difficulty = difficulty;
  options.render_depth = depth;
  if (distortion) options.intrinsics.k1 = -0.25, options.intrinsics.k2 = 0.07;
  absl::StatusOr<std::unique_ptr<CameraRenderer>> renderer =
      CameraRenderer::Create(*world, options);
  if (!renderer.ok()) {
    state.SkipWithError(std::string(renderer.status().message()).c_str());
    return;
  }
  uint64_t frame = 0;
  CameraMount mount;
  for (auto _ : state) {
    // Drive east along the midline, weaving a little, panning toward plates.
    const double x = 2.0 + std::fmod(0.05 * frame, 40.0);
    const Pose2D base{x, 0.15 * std::sin(0.1 * frame), 0.05 * std::sin(0.07 * frame)};
    mount.pan_rad =
        (frame / 40) % 2 == 0 ? 0.0 : PanTowardNearestPlate(*world, base, mount).pan_rad;
    RenderedView view = (*renderer)->Render(base, mount, frame++);
    benchmark::DoNotOptimize(view.bgr.data);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_Render, Clean, Difficulty::kClean, false, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, Easy, Difficulty::kEasy, false, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, Medium, Difficulty::kMedium, false, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, Hard, Difficulty::kHard, false, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, EasyDepth, Difficulty::kEasy, true, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, HardDepthDistorted, Difficulty::kHard, true, true)
    ->Unit(benchmark::kMillisecond);

void BM_Create(benchmark::State& state) {
  absl::StatusOr<World> world = BuiltinWorld("hotel5");
  if (!world.ok()) {
    state.SkipWithError(std::string(world.status().message()).c_str());
    return;
  }
  for (auto _ : state) {
    auto r = CameraRenderer::Create(*world, CameraOptions{});
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Create)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace signmap::sim

BENCHMARK_MAIN();
