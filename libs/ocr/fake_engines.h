// Fake TextDetector / TextRecognizer for pipeline, pool and service tests
// (test-only; no models). Thread-safe counters so tests can observe how much
// work ran.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "libs/ocr/ocr_pipeline.h"
#include "libs/ocr/text_detector.h"
#include "libs/ocr/text_recognizer.h"

namespace signmap::ocr::testing {

// Shared observation point for fakes living inside pipelines.
struct FakeCounters {
  std::atomic<int> detect_calls{0};
  std::atomic<int> recognize_calls{0};
};

// Returns `regions` (image pixels) after sleeping `delay_ms`.
class FakeDetector final : public TextDetector {
 public:
  FakeDetector(std::vector<TextRegion> regions, int delay_ms, FakeCounters* counters)
      : regions_(std::move(regions)), delay_ms_(delay_ms), counters_(counters) {}
  absl::StatusOr<std::vector<TextRegion>> Detect(const cv::Mat& bgr) const override {
    if (counters_ != nullptr) counters_->detect_calls.fetch_add(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    return regions_;
  }
  std::string_view name() const override { return "fake_detector"; }

 private:
  std::vector<TextRegion> regions_;
  int delay_ms_;
  FakeCounters* counters_;
};

// Reads `text` (or "42" in digits-only mode) after sleeping `delay_ms`.
class FakeRecognizer final : public TextRecognizer {
 public:
  FakeRecognizer(std::string text, int delay_ms, FakeCounters* counters)
      : text_(std::move(text)), delay_ms_(delay_ms), counters_(counters) {}
  absl::StatusOr<RecognizedText> Recognize(const cv::Mat& crop,
                                           const RecognizeOptions& options) const override {
    if (counters_ != nullptr) counters_->recognize_calls.fetch_add(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    return RecognizedText{options.digits_only ? "42" : text_, 0.9f};
  }
  std::string_view name() const override { return "fake_recognizer"; }

 private:
  std::string text_;
  int delay_ms_;
  FakeCounters* counters_;
};

inline Quad RectQuad(float x, float y, float w, float h) {
  return {cv::Point2f(x, y), cv::Point2f(x + w, y), cv::Point2f(x + w, y + h),
          cv::Point2f(x, y + h)};
}

// A pipeline with detector "fake" and recognizer "fake" as defaults.
inline std::unique_ptr<OcrPipeline> MakeFakePipeline(std::vector<TextRegion> regions,
                                                     int detect_ms, int recognize_ms,
                                                     FakeCounters* counters,
                                                     const std::string& text = "Room 7") {
  OcrEngines engines;
  engines.detectors["fake"] = std::make_unique<FakeDetector>(regions, detect_ms, counters);
  engines.recognizers["fake"] = std::make_unique<FakeRecognizer>(text, recognize_ms, counters);
  PipelineOptions options;
  options.default_detector = "fake";
  options.default_recognizer = "fake";
  return std::move(OcrPipeline::Create(std::move(engines), options)).value();
}

}  // namespace signmap::ocr::testing
