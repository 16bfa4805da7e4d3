#include "services/ocr/read_stream.h"

#include <atomic>
#include <deque>
#include <thread>
#include <unordered_set>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "services/ocr/read_job.h"

namespace signmap::ocr_service {

using internal::Clock;

struct ReadStreamSession::Shared {
  absl::Mutex mu;
  // Responses ready to be written, in completion order.
  std::deque<v1::StreamReadSignsResponse> ready ABSL_GUARDED_BY(mu);
  // Frames read off the stream whose response has not been written yet.
  int pending ABSL_GUARDED_BY(mu) = 0;
  // The reader saw the end of the stream (half-close or call ended).
  bool reader_done ABSL_GUARDED_BY(mu) = false;
  // The writer gave up (cancellation, deadline, failed write): the reader
  // stops, and late job results are dropped.
  bool stopped ABSL_GUARDED_BY(mu) = false;
  // request_ids of the frames submitted to the pool and not yet answered: a
  // frame that reuses one is rejected (its answer could not be told apart).
  std::unordered_set<uint64_t> pending_ids ABSL_GUARDED_BY(mu);
  // Set when the stream stops; every job of the stream polls it.
  const std::shared_ptr<std::atomic<bool>> cancelled = std::make_shared<std::atomic<bool>>(false);

  void Push(v1::StreamReadSignsResponse response) ABSL_LOCKS_EXCLUDED(mu) {
    absl::MutexLock lock(&mu);
    if (!stopped) ready.push_back(std::move(response));
  }
  // The answer of a frame whose id was registered in pending_ids.
  void Finish(v1::StreamReadSignsResponse response) ABSL_LOCKS_EXCLUDED(mu) {
    absl::MutexLock lock(&mu);
    pending_ids.erase(response.request_id());
    if (!stopped) ready.push_back(std::move(response));
  }
};

namespace {

v1::StreamReadSignsResponse ErrorResponse(uint64_t request_id, const absl::Status& status) {
  v1::StreamReadSignsResponse response;
  response.set_request_id(request_id);
  response.mutable_error()->set_code(static_cast<int32_t>(status.code()));
  response.mutable_error()->set_message(std::string(status.message()));
  return response;
}

}  // namespace

ReadStreamSession::ReadStreamSession(ocr::EnginePool* pool, const ReadStreamOptions& options,
                                     FrameStream* stream)
    : pool_(pool), options_(options), stream_(stream), shared_(std::make_shared<Shared>()) {}

ReadStreamSession::~ReadStreamSession() = default;

void ReadStreamSession::ReadLoop(const CallInfo& call) {
  Shared& s = *shared_;
  const int max_in_flight = options_.max_in_flight;
  while (true) {
    {
      absl::MutexLock lock(&s.mu);
      // Flow control: do not read ahead of max_in_flight pending frames.
      const auto may_read = [&s, max_in_flight]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(s.mu) {
        return s.stopped || s.pending < max_in_flight;
      };
      s.mu.Await(absl::Condition(&may_read));
      if (s.stopped) break;
    }
    v1::StreamReadSignsRequest request;
    if (!stream_->Read(&request)) break;
    const auto t0 = Clock::now();
    const uint64_t id = request.request_id();
    bool duplicate = false;
    {
      absl::MutexLock lock(&s.mu);
      ++s.pending;
      duplicate = !s.pending_ids.insert(id).second;
    }
    if (duplicate) {
      s.Push(ErrorResponse(
          id, absl::InvalidArgumentError("request_id: duplicate of a pending frame")));
      continue;
    }
    if (!request.has_read()) {
      s.Finish(ErrorResponse(id, absl::InvalidArgumentError("read: required")));
      continue;
    }
    const v1::ReadSignsRequest& read = request.read();
    auto prepared = internal::Prepare(read.has_image() ? &read.image() : nullptr, read.options(),
                                      "read.", options_.decode, pool_->any_pipeline(), true, true);
    if (!prepared.ok()) {
      s.Finish(ErrorResponse(id, prepared.status()));
      continue;
    }
    ocr::PoolJob job;
    job.control.deadline = std::min(call.deadline, absl::Now() + options_.max_frame_duration);
    job.control.cancelled = s.cancelled;
    // Owns what it uses: it may run after this session is gone.
    internal::ReadJobFn fn = internal::ReadJob(*prepared);
    job.run = [shared = shared_, id, t0, p = std::move(*prepared), fn = std::move(fn)](
                  const ocr::OcrPipeline* pipeline, const ocr::JobControl& control,
                  absl::Status start) {
      if (!start.ok()) {
        shared->Finish(ErrorResponse(id, start));
        return;
      }
      auto result = fn(*pipeline, control);
      if (!result.ok()) {
        shared->Finish(ErrorResponse(id, result.status()));
        return;
      }
      v1::StreamReadSignsResponse response;
      response.set_request_id(id);
      internal::FillReadResponse(*result, p, internal::MsSince(t0), response.mutable_read());
      shared->Finish(std::move(response));
    };
    if (absl::Status submitted = pool_->Submit(std::move(job)); !submitted.ok()) {
      s.Finish(ErrorResponse(id, submitted));  // RESOURCE_EXHAUSTED: the queue is full
    }
  }
  absl::MutexLock lock(&s.mu);
  s.reader_done = true;
}

absl::Status ReadStreamSession::Run(const CallInfo& call) {
  Shared& s = *shared_;
  std::thread reader([this, &call] { ReadLoop(call); });
  absl::Status result;
  while (true) {
    std::deque<v1::StreamReadSignsResponse> batch;
    bool finished = false;
    {
      absl::MutexLock lock(&s.mu);
      const auto wake = [&s]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(s.mu) {
        return !s.ready.empty() || (s.reader_done && s.pending == 0);
      };
      s.mu.AwaitWithTimeout(absl::Condition(&wake), absl::Milliseconds(5));
      batch.swap(s.ready);
      finished = batch.empty() && s.reader_done && s.pending == 0;
    }
    if (finished) break;
    if (call.cancelled && call.cancelled()) {
      result = absl::CancelledError("the stream was cancelled by the client");
      break;
    }
    if (absl::Now() >= call.deadline) {
      result = absl::DeadlineExceededError("the stream's deadline passed");
      break;
    }
    bool written = true;
    int sent = 0;
    for (const v1::StreamReadSignsResponse& response : batch) {
      if (!stream_->Write(response)) {
        written = false;
        break;
      }
      ++sent;
    }
    absl::MutexLock lock(&s.mu);
    s.pending -= sent;
    if (!written) {
      result = absl::CancelledError("the client went away (a write failed)");
      break;
    }
  }
  {
    absl::MutexLock lock(&s.mu);
    s.stopped = true;
    s.ready.clear();
  }
  s.cancelled->store(true);  // pending frames stop at their next stage boundary
  // The reader is in Read() (which returns once the call ended) or wakes on
  // `stopped`.
  reader.join();
  return result;
}

}  // namespace signmap::ocr_service
