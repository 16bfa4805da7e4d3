// EnginePool: N worker threads, each with its own OcrPipeline (engines loaded
// once, at Create), fed from one bounded FIFO queue.
//
//   * Submit() never blocks: a full queue is RESOURCE_EXHAUSTED at once, so
//     an overloaded service answers quickly instead of timing out.
//   * Each job carries a deadline and a cancellation flag. A worker checks
//     them before starting the job and the pipeline checks them between
//     stages and regions, so work for a cancelled or expired call stops
//     (at the next stage boundary: at most one detection or one line).
//   * Shutdown (the destructor) fails queued jobs with UNAVAILABLE and joins
//     the workers after their current job.
//
// Thread safety: Submit(), Run() and the accessors may be called from any
// thread concurrently.
#pragma once

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "libs/ocr/ocr_pipeline.h"

namespace signmap::ocr {

struct EnginePoolOptions {
  // Worker threads, each with its own engines (memory: ~60 MB per worker
  // with DB + PP-OCR + Tesseract). One per core is right for CPU-bound OCR.
  int workers = 2;  // [1, 64]
  // Jobs waiting for a worker beyond those running. At ~150 ms per frame
  // and 2 workers, 16 queued jobs are ~1.2 s of work: callers with a 1 s
  // deadline beyond that would time out anyway, so they are refused.
  int queue_capacity = 16;  // [0, 10000]

  absl::Status Validate() const;
};

// Stop conditions of one job.
struct JobControl {
  absl::Time deadline = absl::InfiniteFuture();
  // Set to true by the caller to stop the job; may be null (never cancelled).
  std::shared_ptr<std::atomic<bool>> cancelled;
  absl::Time enqueued = absl::InfinitePast();  // set by Submit()
  absl::Time started = absl::InfinitePast();   // set by the worker

  // OK, CANCELLED or DEADLINE_EXCEEDED (cancellation wins).
  absl::Status Check() const;
  // The same as a StopCheck for the pipeline.
  StopCheck AsStopCheck() const {
    return [this] { return Check(); };
  }
  // Time spent waiting in the queue [ms] (0 before the job started).
  double queue_ms() const;
};

struct PoolJob {
  JobControl control;
  // Called exactly once on a worker thread. `pipeline` is the worker's, and
  // `start` is OK; or `pipeline` is null and `start` says why the job did not
  // run (CANCELLED, DEADLINE_EXCEEDED, UNAVAILABLE at shutdown). The
  // callback must own (capture by value) everything it uses: a caller that
  // gave up may be gone when it runs.
  std::function<void(const OcrPipeline* pipeline, const JobControl& control, absl::Status start)>
      run;
};

class EnginePool {
 public:
  // Builds one pipeline per worker (in the calling thread, so a missing
  // model fails here, before serving) and starts the workers.
  //   make_pipeline(worker_index) loads that worker's engines.
  // Errors: INVALID_ARGUMENT for bad options; the factory's error.
  using PipelineFactory = std::function<absl::StatusOr<std::unique_ptr<OcrPipeline>>(int)>;
  static absl::StatusOr<std::unique_ptr<EnginePool>> Create(const EnginePoolOptions& options,
                                                            const PipelineFactory& make_pipeline);

  ~EnginePool();
  EnginePool(const EnginePool&) = delete;
  EnginePool& operator=(const EnginePool&) = delete;

  // Queues `job`. RESOURCE_EXHAUSTED when queue_capacity jobs are waiting,
  // or when the expected wait (jobs ahead ÷ workers × the running mean job
  // time) plus one job time would pass the job's deadline — so overload is
  // answered at once instead of with DEADLINE_EXCEEDED later. UNAVAILABLE
  // after shutdown began, INVALID_ARGUMENT without a callback.
  // On error the callback is not called.
  absl::Status Submit(PoolJob job);

  // Queues all of `jobs` or none of them (RESOURCE_EXHAUSTED when they do
  // not all fit), so a batch call is all-or-nothing.
  absl::Status SubmitAll(std::vector<PoolJob> jobs);

  // Submits `fn` and waits for its result. Returns early with CANCELLED when
  // `caller_cancelled()` turns true (polled every 5 ms; e.g. a gRPC
  // ServerContext::IsCancelled) or DEADLINE_EXCEEDED at `deadline`; the job
  // is then flagged and stops at its next check. `fn` must own what it uses.
  template <typename T>
  absl::StatusOr<T> Run(
      std::function<absl::StatusOr<T>(const OcrPipeline&, const JobControl&)> fn,
      absl::Time deadline, std::function<bool()> caller_cancelled = {});

  // Run() for several functions in parallel; all are submitted at once
  // (SubmitAll). Returns the results in order, or the first error of any of
  // them (the others are then flagged to stop).
  template <typename T>
  absl::StatusOr<std::vector<T>> RunAll(
      std::vector<std::function<absl::StatusOr<T>(const OcrPipeline&, const JobControl&)>> fns,
      absl::Time deadline, std::function<bool()> caller_cancelled = {});

  // Stops accepting jobs, fails the queued ones with UNAVAILABLE and joins
  // the workers. Idempotent; the destructor calls it. Not to be called from
  // two threads at once, nor from a job.
  void Shutdown();

  int workers() const { return static_cast<int>(threads_.size()); }
  int queue_capacity() const { return options_.queue_capacity; }
  // Jobs waiting (not running).
  int queue_depth() const;
  // Jobs currently running on a worker.
  int busy_workers() const { return busy_.load(); }
  // The pipeline of worker 0, for read-only queries (engine names, options).
  const OcrPipeline& any_pipeline() const { return *pipelines_.front(); }

 private:
  EnginePool(const EnginePoolOptions& options,
             std::vector<std::unique_ptr<OcrPipeline>> pipelines);
  void WorkerLoop(const OcrPipeline* pipeline);

  const EnginePoolOptions options_;
  const std::vector<std::unique_ptr<OcrPipeline>> pipelines_;
  std::vector<std::thread> threads_;
  std::atomic<int> busy_{0};

  mutable absl::Mutex mu_;
  // Exponential moving average of the time a job holds a worker [ms]; 0
  // until the first job ran. Used to refuse, at admission, jobs that would
  // wait past their deadline (RESOURCE_EXHAUSTED at once, not a time-out).
  double mean_service_ms_ ABSL_GUARDED_BY(mu_) = 0.0;
  std::deque<PoolJob> queue_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
};

template <typename T>
absl::StatusOr<T> EnginePool::Run(
    std::function<absl::StatusOr<T>(const OcrPipeline&, const JobControl&)> fn,
    absl::Time deadline, std::function<bool()> caller_cancelled) {
  std::vector<std::function<absl::StatusOr<T>(const OcrPipeline&, const JobControl&)>> fns;
  fns.push_back(std::move(fn));
  auto all = RunAll<T>(std::move(fns), deadline, std::move(caller_cancelled));
  if (!all.ok()) return all.status();
  return std::move(all->front());
}

template <typename T>
absl::StatusOr<std::vector<T>> EnginePool::RunAll(
    std::vector<std::function<absl::StatusOr<T>(const OcrPipeline&, const JobControl&)>> fns,
    absl::Time deadline, std::function<bool()> caller_cancelled) {
  // Shared with the jobs, which may outlive this call when it gives up.
  struct State {
    absl::Mutex mu;
    size_t remaining ABSL_GUARDED_BY(mu) = 0;
    absl::Status first_error ABSL_GUARDED_BY(mu);
    std::vector<absl::StatusOr<T>> results ABSL_GUARDED_BY(mu);
  };
  auto state = std::make_shared<State>();
  auto cancelled = std::make_shared<std::atomic<bool>>(false);
  {
    absl::MutexLock lock(&state->mu);
    state->remaining = fns.size();
    state->results.assign(fns.size(), absl::UnknownError("not run"));
  }
  std::vector<PoolJob> jobs;
  for (size_t i = 0; i < fns.size(); ++i) {
    PoolJob job;
    job.control.deadline = deadline;
    job.control.cancelled = cancelled;
    job.run = [state, cancelled, i, fn = std::move(fns[i])](
                  const OcrPipeline* pipeline, const JobControl& control, absl::Status start) {
      absl::StatusOr<T> result = start.ok() ? fn(*pipeline, control) : absl::StatusOr<T>(start);
      absl::MutexLock lock(&state->mu);
      if (!result.ok() && state->first_error.ok()) {
        state->first_error = result.status();
        cancelled->store(true);  // the other jobs of the batch stop too
      }
      state->results[i] = std::move(result);
      --state->remaining;
    };
    jobs.push_back(std::move(job));
  }
  if (absl::Status s = SubmitAll(std::move(jobs)); !s.ok()) return s;
  absl::MutexLock lock(&state->mu);
  const auto done = [&state]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(state->mu) {
    return state->remaining == 0 || !state->first_error.ok();
  };
  while (!done()) {
    state->mu.AwaitWithTimeout(absl::Condition(&done), absl::Milliseconds(5));
    if (done()) break;
    if (caller_cancelled && caller_cancelled()) {
      cancelled->store(true);
      return absl::CancelledError("the call was cancelled by the client");
    }
    if (absl::Now() >= deadline) {
      cancelled->store(true);
      return absl::DeadlineExceededError("deadline exceeded while reading the image");
    }
  }
  if (!state->first_error.ok()) return state->first_error;
  std::vector<T> out;
  out.reserve(state->results.size());
  for (auto& r : state->results) out.push_back(std::move(*r));
  return out;
}

}  // namespace signmap::ocr
