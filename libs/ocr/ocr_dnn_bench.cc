// Per-call cost of the PP-OCRv4 engines on ONE core (cv::setNumThreads(1)),
// the way a worker of the shared ocr-service runs them:
//   BM_DbDetect/<W>/<H>    one frame through the detector at that input size
//   BM_Recognize/<W>       one line crop through the W-pixel recognizer
//   BM_LoadDetector, BM_LoadRecognizer   model loading incl. warm-up
// Needs the converted models (scripts/setup.sh). Run:
//   build/bin/ocr_dnn_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "libs/ocr/db_detector.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_test_util.h"
#include "libs/ocr/ppocr_recognizer.h"

namespace signmap::ocr {
namespace {

std::string DetPath() { return JoinModelPath(ResolveModelDir(), kPpocrDetModelFile); }

void BM_DbDetect(benchmark::State& state) {
  DbDetectorOptions options;
  options.input_width_px = static_cast<int>(state.range(0));
  options.input_height_px = static_cast<int>(state.range(1));
  auto detector = DbDetector::Create(DetPath(), options);
  if (!detector.ok()) {
    state.SkipWithError(std::string(detector.status().message()).c_str());
    return;
  }
  const cv::Mat frame = testing::RenderDoorplateScene().bgr;  // 640 x 480
  size_t regions = 0;
  for (auto _ : state) {
    auto r = (*detector)->Detect(frame);
    if (!r.ok()) {
      state.SkipWithError(std::string(r.status().message()).c_str());
      return;
    }
    regions = r->size();
  }
  state.counters["regions"] = static_cast<double>(regions);
}
BENCHMARK(BM_DbDetect)
    ->Args({640, 480})
    ->Args({480, 352})
    ->Args({320, 256})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

void BM_Recognize(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  PpocrRecognizerOptions options;
  options.model_widths_px = {width};
  auto recognizer = PpocrRecognizer::Create(ResolveModelDir(), options);
  if (!recognizer.ok()) {
    state.SkipWithError(std::string(recognizer.status().message()).c_str());
    return;
  }
  const cv::Mat crop = testing::RenderLineCrop("Dr. Anna Weber");
  for (auto _ : state) {
    auto r = (*recognizer)->Recognize(crop, {});
    if (!r.ok()) {
      state.SkipWithError(std::string(r.status().message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(r->text);
  }
}
BENCHMARK(BM_Recognize)->Arg(160)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_LoadDetector(benchmark::State& state) {
  for (auto _ : state) {
    auto d = DbDetector::Create(DetPath());
    if (!d.ok()) {
      state.SkipWithError(std::string(d.status().message()).c_str());
      return;
    }
  }
}
BENCHMARK(BM_LoadDetector)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_LoadRecognizer(benchmark::State& state) {
  for (auto _ : state) {
    auto r = PpocrRecognizer::Create(ResolveModelDir());
    if (!r.ok()) {
      state.SkipWithError(std::string(r.status().message()).c_str());
      return;
    }
  }
}
BENCHMARK(BM_LoadRecognizer)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace signmap::ocr

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core per worker, as in the service
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::printf("models: %s\n", signmap::ocr::ResolveModelDir().c_str());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
