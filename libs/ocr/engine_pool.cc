#include "libs/ocr/engine_pool.h"

#include "absl/strings/str_format.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace signmap::ocr {

absl::Status EnginePoolOptions::Validate() const {
  if (workers < 1 || workers > 64) {
    return absl::InvalidArgumentError(absl::StrCat("workers must be in [1, 64], got ", workers));
  }
  if (queue_capacity < 0 || queue_capacity > 10000) {
    return absl::InvalidArgumentError(
        absl::StrCat("queue_capacity must be in [0, 10000], got ", queue_capacity));
  }
  return absl::OkStatus();
}

absl::Status JobControl::Check() const {
  if (cancelled != nullptr && cancelled->load()) {
    return absl::CancelledError("the call was cancelled");
  }
  if (absl::Now() >= deadline) return absl::DeadlineExceededError("the call's deadline passed");
  return absl::OkStatus();
}

double JobControl::queue_ms() const {
  if (started == absl::InfinitePast() || enqueued == absl::InfinitePast()) return 0.0;
  return absl::ToDoubleMilliseconds(started - enqueued);
}

absl::StatusOr<std::unique_ptr<EnginePool>> EnginePool::Create(
    const EnginePoolOptions& options, const PipelineFactory& make_pipeline) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (!make_pipeline) return absl::InvalidArgumentError("make_pipeline is empty");
  std::vector<std::unique_ptr<OcrPipeline>> pipelines;
  for (int i = 0; i < options.workers; ++i) {
    auto pipeline = make_pipeline(i);
    if (!pipeline.ok()) return pipeline.status();
    if (*pipeline == nullptr) return absl::InternalError("make_pipeline returned null");
    pipelines.push_back(std::move(*pipeline));
  }
  return std::unique_ptr<EnginePool>(new EnginePool(options, std::move(pipelines)));
}

EnginePool::EnginePool(const EnginePoolOptions& options,
                       std::vector<std::unique_ptr<OcrPipeline>> pipelines)
    : options_(options), pipelines_(std::move(pipelines)) {
  for (const auto& pipeline : pipelines_) {
    threads_.emplace_back([this, p = pipeline.get()] { WorkerLoop(p); });
  }
}

EnginePool::~EnginePool() { Shutdown(); }

void EnginePool::Shutdown() {
  std::deque<PoolJob> dropped;
  {
    absl::MutexLock lock(&mu_);
    stopping_ = true;
    dropped.swap(queue_);
  }
  for (PoolJob& job : dropped) {
    job.run(nullptr, job.control, absl::UnavailableError("the OCR service is shutting down"));
  }
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

absl::Status EnginePool::Submit(PoolJob job) {
  std::vector<PoolJob> jobs;
  jobs.push_back(std::move(job));
  return SubmitAll(std::move(jobs));
}

absl::Status EnginePool::SubmitAll(std::vector<PoolJob> jobs) {
  for (const PoolJob& job : jobs) {
    if (!job.run) return absl::InvalidArgumentError("job without a callback");
  }
  const absl::Time now = absl::Now();
  absl::MutexLock lock(&mu_);
  if (stopping_) return absl::UnavailableError("the OCR service is shutting down");
  // Idle workers take queued jobs at once, so the queue is full when
  // queue_capacity jobs would still be waiting after every idle worker took
  // one. (busy_ rises under mu_ and falls outside it, so `idle` may lag
  // behind by a job: conservative.)
  const int idle = std::max(0, workers() - busy_.load());
  if (static_cast<int>(queue_.size() + jobs.size()) > options_.queue_capacity + idle) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "the OCR queue is full (", queue_.size(), " waiting, ", busy_.load(), " of ",
        workers(), " workers busy); retry later or add ocr-service replicas"));
  }
  if (mean_service_ms_ > 0.0) {
    // Jobs ahead of the last of these, spread over the workers, then its own run.
    const double ahead = static_cast<double>(queue_.size() + busy_.load() + jobs.size() - 1);
    const double expected_ms = (ahead / workers() + 1.0) * mean_service_ms_;
    for (const PoolJob& job : jobs) {
      if (job.control.deadline == absl::InfiniteFuture()) continue;
      const double remaining_ms = absl::ToDoubleMilliseconds(job.control.deadline - now);
      if (expected_ms > remaining_ms) {
        return absl::ResourceExhaustedError(absl::StrFormat(
            "the OCR service is overloaded: expected wait %.0f ms exceeds the call's remaining "
            "deadline of %.0f ms (%d waiting, %d of %d workers busy); retry later or add "
            "ocr-service replicas",
            expected_ms, remaining_ms, static_cast<int>(queue_.size()), busy_.load(), workers()));
      }
    }
  }
  for (PoolJob& job : jobs) {
    job.control.enqueued = now;
    queue_.push_back(std::move(job));
  }
  return absl::OkStatus();
}

int EnginePool::queue_depth() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(queue_.size());
}

void EnginePool::WorkerLoop(const OcrPipeline* pipeline) {
  for (;;) {
    PoolJob job;
    {
      absl::MutexLock lock(&mu_);
      const auto ready = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
        return stopping_ || !queue_.empty();
      };
      mu_.Await(absl::Condition(&ready));
      if (queue_.empty()) return;  // stopping
      job = std::move(queue_.front());
      queue_.pop_front();
      busy_.fetch_add(1);
    }
    job.control.started = absl::Now();
    const absl::Status start = job.control.Check();
    job.run(start.ok() ? pipeline : nullptr, job.control, start);
    if (start.ok()) {
      const double ms = absl::ToDoubleMilliseconds(absl::Now() - job.control.started);
      absl::MutexLock lock(&mu_);
      mean_service_ms_ = mean_service_ms_ == 0.0 ? ms : 0.8 * mean_service_ms_ + 0.2 * ms;
    }
    busy_.fetch_sub(1);
  }
}

}  // namespace signmap::ocr
