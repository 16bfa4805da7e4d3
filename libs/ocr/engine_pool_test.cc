// EnginePool with fake engines: queue full -> RESOURCE_EXHAUSTED, cancelled
// and expired jobs stop, shutdown fails queued jobs.
#include "libs/ocr/engine_pool.h"

#include <future>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/ocr/fake_engines.h"

namespace signmap::ocr {
namespace {

using testing::FakeCounters;
using testing::MakeFakePipeline;
using testing::RectQuad;

const cv::Mat kFrame(240, 320, CV_8UC3, cv::Scalar::all(200));

std::vector<TextRegion> Regions(int n) {
  std::vector<TextRegion> regions;
  for (int i = 0; i < n; ++i) regions.push_back({RectQuad(10, 10 + 20 * i, 60, 12), 0.9f});
  return regions;
}

std::unique_ptr<EnginePool> MakePool(int workers, int capacity, int detect_ms, int recognize_ms,
                                     int regions, FakeCounters* counters) {
  EnginePoolOptions options;
  options.workers = workers;
  options.queue_capacity = capacity;
  auto pool = EnginePool::Create(options, [&](int) {
    return absl::StatusOr<std::unique_ptr<OcrPipeline>>(
        MakeFakePipeline(Regions(regions), detect_ms, recognize_ms, counters));
  });
  EXPECT_TRUE(pool.ok()) << pool.status();
  return std::move(pool).value();
}

absl::StatusOr<ReadResult> ReadOn(EnginePool& pool, absl::Duration timeout,
                                  std::function<bool()> cancelled = {}) {
  const cv::Mat frame = kFrame;
  return pool.Run<ReadResult>(
      [frame](const OcrPipeline& p, const JobControl& c) {
        return p.ReadSigns(frame, {}, c.AsStopCheck());
      },
      absl::Now() + timeout, std::move(cancelled));
}

TEST(EnginePoolTest, RunsJobsOnWorkers) {
  FakeCounters counters;
  auto pool = MakePool(2, 4, 0, 0, 2, &counters);
  auto r = ReadOn(*pool, absl::Seconds(5));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->blocks.size(), 1u);
  EXPECT_EQ(pool->workers(), 2);
}

TEST(EnginePoolTest, FullQueueIsResourceExhausted) {
  FakeCounters counters;
  // 1 worker, 2 queue slots; each job takes ~300 ms.
  auto pool = MakePool(1, 2, 300, 0, 0, &counters);
  std::vector<std::future<absl::StatusOr<ReadResult>>> running;
  for (int i = 0; i < 3; ++i) {
    running.push_back(std::async(std::launch::async, [&] { return ReadOn(*pool, absl::Seconds(10)); }));
    // Let each job reach the pool in order.
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  auto refused = ReadOn(*pool, absl::Seconds(10));
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted) << refused.status();
  EXPECT_THAT(std::string(refused.status().message()), ::testing::HasSubstr("queue is full"));
  for (auto& f : running) EXPECT_TRUE(f.get().ok());
  // Capacity frees up again.
  EXPECT_TRUE(ReadOn(*pool, absl::Seconds(10)).ok());
}

TEST(EnginePoolTest, JobThatWouldMissItsDeadlineIsRefusedAtOnce) {
  FakeCounters counters;
  // 1 worker, plenty of queue; each job takes ~200 ms.
  auto pool = MakePool(1, 16, 200, 0, 0, &counters);
  ASSERT_TRUE(ReadOn(*pool, absl::Seconds(10)).ok());  // learns the job time
  std::vector<std::future<absl::StatusOr<ReadResult>>> running;
  for (int i = 0; i < 3; ++i) {
    running.push_back(std::async(std::launch::async, [&] { return ReadOn(*pool, absl::Seconds(10)); }));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // ~3 jobs ahead x 200 ms + its own 200 ms > a 300 ms deadline.
  const absl::Time t0 = absl::Now();
  auto refused = ReadOn(*pool, absl::Milliseconds(300));
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted) << refused.status();
  EXPECT_THAT(std::string(refused.status().message()), ::testing::HasSubstr("expected wait"));
  EXPECT_LT(absl::Now() - t0, absl::Milliseconds(100));  // answered at admission
  // A caller with time to spare is still queued and served.
  auto patient = ReadOn(*pool, absl::Seconds(10));
  EXPECT_TRUE(patient.ok()) << patient.status();
  for (auto& f : running) EXPECT_TRUE(f.get().ok());
}

TEST(EnginePoolTest, CancelledJobStopsBetweenRegions) {
  FakeCounters counters;
  // 20 regions x 30 ms = 600 ms of recognition if nothing stops it.
  auto pool = MakePool(1, 2, 0, 30, 20, &counters);
  const auto start = absl::Now();
  auto r = ReadOn(*pool, absl::Seconds(10), [start] { return absl::Now() - start > absl::Milliseconds(100); });
  EXPECT_EQ(r.status().code(), absl::StatusCode::kCancelled);
  // The worker notices the flag at the next region and frees up.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_LT(counters.recognize_calls.load(), 10);
  EXPECT_EQ(pool->busy_workers(), 0);
}

TEST(EnginePoolTest, DeadlineStopsRunningAndQueuedJobs) {
  FakeCounters counters;
  auto pool = MakePool(1, 4, 0, 30, 20, &counters);
  auto first = std::async(std::launch::async,
                          [&] { return ReadOn(*pool, absl::Milliseconds(100)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // Queued behind the first; its deadline passes before it can start.
  auto second = ReadOn(*pool, absl::Milliseconds(50));
  EXPECT_EQ(second.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(first.get().status().code(), absl::StatusCode::kDeadlineExceeded);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_LT(counters.recognize_calls.load(), 10);
  EXPECT_EQ(counters.detect_calls.load(), 1) << "the expired queued job must not run";
}

TEST(EnginePoolTest, ShutdownFailsQueuedJobs) {
  FakeCounters counters;
  auto pool = MakePool(1, 4, 200, 0, 0, &counters);
  std::atomic<int> unavailable{0};
  for (int i = 0; i < 3; ++i) {
    PoolJob job;
    job.run = [&](const OcrPipeline* p, const JobControl&, absl::Status start) {
      if (start.code() == absl::StatusCode::kUnavailable) unavailable.fetch_add(1);
      if (p != nullptr) p->ReadSigns(kFrame, {}).IgnoreError();
    };
    ASSERT_TRUE(pool->Submit(std::move(job)).ok());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  pool->Shutdown();
  EXPECT_EQ(unavailable.load(), 2);
  PoolJob late;
  late.run = [](const OcrPipeline*, const JobControl&, absl::Status) {};
  EXPECT_EQ(pool->Submit(std::move(late)).code(), absl::StatusCode::kUnavailable);
}

TEST(EnginePoolTest, FactoryErrorFailsCreate) {
  EnginePoolOptions options;
  auto pool = EnginePool::Create(options, [](int) -> absl::StatusOr<std::unique_ptr<OcrPipeline>> {
    return absl::NotFoundError("model missing");
  });
  EXPECT_EQ(pool.status().code(), absl::StatusCode::kNotFound);
  options.workers = 0;
  EXPECT_EQ(EnginePool::Create(options, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace signmap::ocr
