// Laser scans per second (400 beams, 12 m) on one core, in the built-in worlds.
#include <benchmark/benchmark.h>

#include "libs/sim/builtin_worlds.h"
#include "libs/sim/laser.h"

namespace {

using signmap::Pose2D;
using signmap::sim::BuiltinWorld;
using signmap::sim::LaserOptions;
using signmap::sim::LaserSimulator;

void BM_LaserScan(benchmark::State& state, const char* world_name) {
  const auto world = BuiltinWorld(world_name).value();
  const LaserSimulator laser = LaserSimulator::Create(world, LaserOptions()).value();
  // Poses along the world's tour.
  std::vector<Pose2D> poses;
  Eigen::Vector2d prev(world.start.x_m, world.start.y_m);
  for (const Eigen::Vector2d& p : world.tour) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector2d q = prev + (p - prev) * (k / 20.0);
      poses.push_back({q.x(), q.y(), 0.1 * k});
    }
    prev = p;
  }
  uint64_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(laser.Scan(poses[i % poses.size()], 0.0, i));
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["scans_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_LaserScan, hotel5, "hotel5");
BENCHMARK_CAPTURE(BM_LaserScan, office, "office");
BENCHMARK_CAPTURE(BM_LaserScan, loop, "loop");

}  // namespace

BENCHMARK_MAIN();
