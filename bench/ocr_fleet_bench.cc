// ocr_fleet_bench — issue 3's "Serving a fleet" goals, measured against the
// real signmap-ocr-service binary (a child process on 127.0.0.1, OS-chosen
// port via --port_file) over real gRPC channels.
//
//   cmake --build build --target ocr_fleet_bench   # builds the service too
//   build/bin/ocr_fleet_bench --duration_s=60 --out=/tmp/ocr_fleet.md
//
// Frames (ocr_bench_frames.h): hotel5 door-area views (d501..d530, --views_per_door each), 640x480,
// easy/medium alternating, JPEG q85 as a robot sends them. A view starts from
// sim::ViewpointForPlate and varies the wall standoff (0.55-0.9 m; the
// corridor is 1.85 m wide), the position along the wall (+-0.35 m), the
// driving direction, pan (+-6 deg) and tilt jitter; it is kept when the plate
// is >= 90 % visible, corners 8 px inside. Truth: the plate number ("517").
//
// (a) One client, sequential; --workers=1 pinned to --single_core_cpu (as
//     `taskset -c 1`); each DB size x recognizer; ReadSigns digits-only. Wall
//     p50/p90/p99, and the service's CPU time per call (sum over its threads'
//     /proc/<pid>/task/*/schedstat): on a shared machine wall time includes
//     waiting for other processes, CPU time does not, and on an idle pinned
//     core the latency is that CPU time. Boxes/frame: a DetectText pass.
// (b) --robots threads, each with its own channel and TCP connection
//     (GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL), one frame every --period_s at a
//     random phase, --deadline_ms, one call in flight; --workers=2 unpinned.
// (c) The same with --overload_robots: RESOURCE_EXHAUSTED vs
//     DEADLINE_EXCEEDED, and how fast rejections come back.
// (m) Memory: for each --memory_workers x --memory_second_look, a service
//     on all CPUs, its VmRSS after start-up (engines loaded and warmed),
//     then a burst of --memory_robots robots for --memory_duration_s, then
//     VmRSS and VmHWM (peak) again. Every table also has RSS columns.
// (b, c, m) use the pick from (a) — the lowest CPU p50 among the rows meeting
// the accuracy and boxes goals — unless --fleet_config is given. The bench
// pins itself to --client_cpu (default 0). Each row records the load average.
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "bench/ocr_bench_frames.h"
#include "bench/ocr_service_process.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/camera.h"
#include "libs/sim/viewpoints.h"
#include "services/runtime/flags.h"
#include "signmap/v1/ocr_service.grpc.pb.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace sim = signmap::sim;
namespace v1 = signmap::v1;
using signmap::bench::PinTo;
using signmap::bench::ServiceProcess;

struct BenchFlags {
  std::string service_binary = SIGNMAP_OCR_SERVICE_BINARY;
  std::string model_dir;  // empty = the service's default
  std::string out;
  std::string phases = "a,b,c";
  std::string sizes = "640x480,480x352,320x256";
  std::string recognizers = "tesseract,ppocr";
  std::string fleet_config;  // "480x352/tesseract"; empty = picked from (a)
  std::string service_args;  // extra service flags for every start, comma-separated
  std::string memory_workers = "1,2,default";
  std::string memory_second_look = "true,false";
  int memory_robots = 8;
  double memory_duration_s = 10.0;
  int views_per_door = 4;
  int max_frames = 0;  // 0 = all
  int warmup = 3;
  int single_core_cpu = 1;
  int client_cpu = 0;
  int robots = 20;
  int overload_robots = 60;
  int fleet_workers = 2;
  int queue_capacity = -1;  // -1 = the service's default
  double period_s = 2.0;
  double duration_s = 30.0;
  double overload_duration_s = 20.0;
  int deadline_ms = 2000;
  int jpeg_quality = 85;
  double accuracy_goal = 0.987;
  double boxes_goal = 1.5;
  int64_t seed = 1;
};

using signmap::bench::Frame;

double LoadAverage1() {
  double a = -1;
  std::ifstream("/proc/loadavg") >> a;
  return a;
}

// The nearest-rank percentile (q in [0, 1]) of `v`; NaN when empty.
double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(q * v.size()));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

std::string Ms(double v) { return std::isnan(v) ? "–" : absl::StrFormat("%.0f", v); }
std::string MiB(int64_t kib) { return kib < 0 ? "–" : absl::StrFormat("%.0f", kib / 1024.0); }

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

template <typename T>
T OrDie(absl::StatusOr<T> v) {
  if (!v.ok()) {
    std::cerr << v.status() << "\n";
    std::exit(1);
  }
  return std::move(*v);
}

// ---------------------------------------------------------------- service

// The service with the flags every phase uses; exits when it does not start.
std::unique_ptr<ServiceProcess> StartService(const BenchFlags& f, std::vector<std::string> args,
                                             int cpu, const std::string& dir) {
  args.insert(args.end(),
              {"--metrics_address=", "--detectors=db", "--recognizers=" + f.recognizers});
  for (const absl::string_view a : absl::StrSplit(f.service_args, ',', absl::SkipEmpty())) {
    args.emplace_back(a);
  }
  if (!f.model_dir.empty()) args.push_back("--model_dir=" + f.model_dir);
  if (f.queue_capacity >= 0) args.push_back(absl::StrCat("--queue_capacity=", f.queue_capacity));
  auto service = std::make_unique<ServiceProcess>(f.service_binary, args, cpu, dir);
  if (!service->started()) {
    std::cerr << "signmap-ocr-service did not start; its log:\n" << service->log() << "\n";
    std::exit(1);
  }
  return service;
}

std::shared_ptr<grpc::Channel> OwnChannel(const std::string& target) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);  // a TCP connection of its own
  auto channel = grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args);
  channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return channel;
}

v1::ReadSignsRequest MakeRequest(const Frame& frame, const std::string& recognizer) {
  v1::ReadSignsRequest req;
  req.mutable_image()->set_content(frame.jpeg);
  req.mutable_options()->set_detector("db");
  req.mutable_options()->set_recognizer(recognizer);
  req.mutable_options()->set_digits_only(true);
  return req;
}

grpc::Status Read(v1::OcrService::Stub& stub, const v1::ReadSignsRequest& req,
                  v1::ReadSignsResponse* resp, int deadline_ms) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(deadline_ms));
  return stub.ReadSigns(&ctx, req, resp);
}

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Exact reading of a frame: `top` = the most confident line, spaces removed,
// equals the room number (what a robot would use); `any` = some line does.
struct Reading {
  bool top = false;
  bool any = false;
  int lines = 0;
};
Reading Judge(const v1::ReadSignsResponse& resp, const std::string& room) {
  Reading r;
  float best = -1;
  for (const v1::TextBlock& b : resp.blocks()) {
    for (const v1::TextLine& l : b.lines()) {
      std::string text = l.text();
      text.erase(std::remove(text.begin(), text.end(), ' '), text.end());
      ++r.lines;
      r.any = r.any || text == room;
      if (l.confidence() > best) best = l.confidence(), r.top = text == room;
    }
  }
  return r;
}

// ---------------------------------------------------------------- (a)

struct ConfigResult {
  std::string size, recognizer;
  int frames = 0, errors = 0;
  double p50 = 0, p90 = 0, p99 = 0, cpu_p50 = 0, cpu_mean = 0;
  double exact_top = 0, exact_any = 0, boxes = 0, lines = 0, load = 0;
  ServiceProcess::Memory start_memory, end_memory;  // after start-up; after this row
  bool MeetsGoals(const BenchFlags& f) const {
    return errors == 0 && exact_top >= f.accuracy_goal && boxes <= f.boxes_goal;
  }
};

std::vector<ConfigResult> RunSingleCore(const BenchFlags& f, const std::vector<Frame>& frames,
                                        const std::string& dir) {
  std::vector<ConfigResult> results;
  const std::vector<std::string> sizes = absl::StrSplit(f.sizes, ',', absl::SkipEmpty());
  const std::vector<std::string> recognizers =
      absl::StrSplit(f.recognizers, ',', absl::SkipEmpty());
  for (const std::string& size : sizes) {
    const std::vector<std::string> wh = absl::StrSplit(size, 'x');
    const auto service = StartService(
        f, {"--workers=1", "--db_input_width_px=" + wh.at(0), "--db_input_height_px=" + wh.at(1)},
        f.single_core_cpu, dir);
    const ServiceProcess::Memory start_memory = service->ResidentMemory();
    auto stub = v1::OcrService::NewStub(OwnChannel(service->target()));
    // Boxes per frame: detection alone, not timed.
    double boxes = 0;
    for (const Frame& frame : frames) {
      v1::DetectTextRequest req;
      req.mutable_image()->set_content(frame.jpeg);
      req.mutable_options()->set_detector("db");
      v1::DetectTextResponse resp;
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
      if (stub->DetectText(&ctx, req, &resp).ok()) boxes += resp.regions_size();
    }
    for (const std::string& recognizer : recognizers) {
      ConfigResult r;
      r.size = size;
      r.recognizer = recognizer;
      r.boxes = boxes / frames.size();
      for (int i = 0; i < f.warmup; ++i) {
        v1::ReadSignsResponse resp;
        Read(*stub, MakeRequest(frames[i % frames.size()], recognizer), &resp, 30'000);
      }
      std::vector<double> wall_ms, cpu_ms;
      int top = 0, any = 0, lines = 0;
      const int64_t total0 = service->TotalCpuNs();
      for (const Frame& frame : frames) {
        const v1::ReadSignsRequest req = MakeRequest(frame, recognizer);
        v1::ReadSignsResponse resp;
        const int64_t cpu0 = service->ThreadsCpuNs();
        const auto t0 = Clock::now();
        const grpc::Status s = Read(*stub, req, &resp, 30'000);
        wall_ms.push_back(MsSince(t0));
        cpu_ms.push_back(std::max<int64_t>(0, service->ThreadsCpuNs() - cpu0) / 1e6);
        if (!s.ok()) {
          ++r.errors;
          continue;
        }
        const Reading reading = Judge(resp, frame.room);
        top += reading.top;
        any += reading.any;
        lines += reading.lines;
      }
      r.frames = static_cast<int>(frames.size());
      r.cpu_mean = (service->TotalCpuNs() - total0) / 1e6 / r.frames;
      r.p50 = Percentile(wall_ms, 0.5);
      r.p90 = Percentile(wall_ms, 0.9);
      r.p99 = Percentile(wall_ms, 0.99);
      r.cpu_p50 = Percentile(cpu_ms, 0.5);
      r.exact_top = static_cast<double>(top) / r.frames;
      r.exact_any = static_cast<double>(any) / r.frames;
      r.lines = static_cast<double>(lines) / r.frames;
      r.load = LoadAverage1();
      r.start_memory = start_memory;
      r.end_memory = service->ResidentMemory();
      std::cerr << absl::StrFormat("(a) %s %s: p50 %.0f ms, cpu %.0f ms, exact %.3f\n", size,
                                   recognizer, r.p50, r.cpu_p50, r.exact_top);
      results.push_back(r);
    }
  }
  return results;
}

// ---------------------------------------------------------------- (b), (c)

struct CallRecord {
  grpc::StatusCode code = grpc::StatusCode::OK;
  double latency_ms = 0;
  double late_ms = 0;  // how long after its scheduled time the call was sent
  bool exact = false;
  double queue_ms = 0;  // server-reported wait for a worker (OK calls)
};

struct FleetResult {
  std::string phase;
  int robots = 0;
  std::vector<CallRecord> calls;
  double duration_s = 0, cpu_cores = 0, load = 0;
  int workers = 0;  // 0 = the service's default
  std::string service_flags;  // the phase's own extra flags
  // After start-up (engines loaded), after the warm-up calls, after the run.
  ServiceProcess::Memory start_memory, warm_memory, end_memory;
};

// `workers` <= 0: the service's default; `extra_args`: more service flags.
FleetResult RunFleet(const BenchFlags& f, const std::vector<Frame>& frames, const std::string& size,
                     const std::string& recognizer, int robots, double duration_s,
                     const std::string& phase, const std::string& dir, int workers,
                     const std::vector<std::string>& extra_args = {}) {
  const std::vector<std::string> wh = absl::StrSplit(size, 'x');
  std::vector<std::string> args = {"--db_input_width_px=" + wh.at(0),
                                   "--db_input_height_px=" + wh.at(1)};
  if (workers > 0) args.push_back(absl::StrCat("--workers=", workers));
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  const auto service = StartService(f, args, /*cpu=*/-1, dir);
  FleetResult result;
  result.start_memory = service->ResidentMemory();
  {  // warm the workers
    auto stub = v1::OcrService::NewStub(OwnChannel(service->target()));
    for (int i = 0; i < 2 * (workers > 0 ? workers : 2); ++i) {
      v1::ReadSignsResponse resp;
      Read(*stub, MakeRequest(frames[i % frames.size()], recognizer), &resp, 30'000);
    }
  }
  result.warm_memory = service->ResidentMemory();
  std::vector<std::vector<CallRecord>> per_robot(robots);
  const auto start = Clock::now() + std::chrono::seconds(2);  // after all have connected
  const auto end = start + Seconds(duration_s);
  std::vector<std::thread> threads;
  for (int r = 0; r < robots; ++r) {
    threads.emplace_back([&, r] {
      std::mt19937_64 rng(static_cast<uint64_t>(f.seed) * 7919 + r);
      const double phase_s = std::uniform_real_distribution<double>(0, f.period_s)(rng);
      auto stub = v1::OcrService::NewStub(OwnChannel(service->target()));
      auto next = start + Seconds(phase_s);
      for (size_t k = 0; next < end; ++k, next += Seconds(f.period_s)) {
        std::this_thread::sleep_until(next);
        const Frame& frame = frames[(r * 7 + k) % frames.size()];
        const v1::ReadSignsRequest req = MakeRequest(frame, recognizer);
        v1::ReadSignsResponse resp;
        CallRecord rec;
        const auto t0 = Clock::now();
        rec.late_ms = std::chrono::duration<double, std::milli>(t0 - next).count();
        const grpc::Status s = Read(*stub, req, &resp, f.deadline_ms);
        rec.latency_ms = MsSince(t0);
        rec.code = s.error_code();
        rec.exact = s.ok() && Judge(resp, frame.room).top;
        rec.queue_ms = resp.timings().queue_ms();
        per_robot[r].push_back(rec);
      }
    });
  }
  std::this_thread::sleep_until(start);
  const int64_t cpu0 = service->TotalCpuNs();
  for (std::thread& t : threads) t.join();
  result.end_memory = service->ResidentMemory();
  result.workers = workers;
  result.service_flags = absl::StrJoin(extra_args, " ");
  result.phase = phase;
  result.robots = robots;
  result.duration_s = std::chrono::duration<double>(Clock::now() - start).count();
  result.cpu_cores = (service->TotalCpuNs() - cpu0) / 1e9 / result.duration_s;
  result.load = LoadAverage1();
  for (auto& v : per_robot) result.calls.insert(result.calls.end(), v.begin(), v.end());
  std::cerr << "(" << phase << ") " << robots << " robots: " << result.calls.size() << " calls\n";
  return result;
}

// ---------------------------------------------------------------- report

std::string SingleCoreTable(const std::vector<ConfigResult>& rows, const BenchFlags& f) {
  std::ostringstream o;
  o << "| DB input | recognizer | frames | p50 ms | p90 ms | p99 ms | CPU ms/frame p50 | "
       "CPU ms/frame mean | exact (top line) | exact (any line) | boxes/frame | "
       "lines/frame | errors | goals | RSS start-up / after / peak MiB | load 1 min |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | "
       "--- | --- |\n";
  for (const ConfigResult& r : rows) {
    o << absl::StrFormat(
        "| %s | %s | %d | %s | %s | %s | %s | %s | %.3f | %.3f | %.2f | %.2f | %d | %s | %s | "
        "%.2f |\n",
        r.size, r.recognizer, r.frames, Ms(r.p50), Ms(r.p90), Ms(r.p99), Ms(r.cpu_p50),
        Ms(r.cpu_mean), r.exact_top, r.exact_any, r.boxes, r.lines, r.errors,
        r.MeetsGoals(f) ? "yes" : "no",
        absl::StrCat(MiB(r.start_memory.rss_kib), " / ", MiB(r.end_memory.rss_kib), " / ",
                     MiB(r.end_memory.hwm_kib)),
        r.load);
  }
  return o.str();
}

std::string FleetTable(const std::vector<FleetResult>& rows, const BenchFlags& f) {
  std::ostringstream o;
  o << "| phase | robots | offered req/s | calls | OK | RESOURCE_EXHAUSTED | DEADLINE_EXCEEDED | "
       "other errors | OK req/s | OK p50 / p90 / p99 ms | OK: server queue p50 / p99 ms | "
       "rejection p50 / p99 ms | sent > 100 ms late | exact (OK calls) | service CPU [cores] | "
       "RSS start-up / after / peak MiB | load 1 min |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
       "| --- | --- |\n";
  for (const FleetResult& r : rows) {
    std::vector<double> ok_ms, queue_ms, rejected_ms;
    std::map<grpc::StatusCode, int> codes;
    int late = 0, exact = 0;
    for (const CallRecord& c : r.calls) {
      ++codes[c.code];
      late += c.late_ms > 100;
      if (c.code == grpc::StatusCode::OK) {
        ok_ms.push_back(c.latency_ms), queue_ms.push_back(c.queue_ms), exact += c.exact;
      }
      if (c.code == grpc::StatusCode::RESOURCE_EXHAUSTED) rejected_ms.push_back(c.latency_ms);
    }
    const int ok = codes[grpc::StatusCode::OK];
    const int exhausted = codes[grpc::StatusCode::RESOURCE_EXHAUSTED];
    const int deadline = codes[grpc::StatusCode::DEADLINE_EXCEEDED];
    std::string other;
    for (const auto& [code, n] : codes) {
      if (code != grpc::StatusCode::OK && code != grpc::StatusCode::RESOURCE_EXHAUSTED &&
          code != grpc::StatusCode::DEADLINE_EXCEEDED) {
        absl::StrAppend(&other, other.empty() ? "" : ", ", "code ", code, ": ", n);
      }
    }
    o << absl::StrFormat(
        "| %s | %d | %.1f | %d | %d | %d | %d | %s | %.1f | %s / %s / %s | %s / %s | %s / %s | %d "
        "| %s | %.2f | %s | %.2f |\n",
        r.phase, r.robots, r.robots / f.period_s, r.calls.size(), ok, exhausted, deadline,
        other.empty() ? "0" : other, ok / r.duration_s, Ms(Percentile(ok_ms, 0.5)),
        Ms(Percentile(ok_ms, 0.9)), Ms(Percentile(ok_ms, 0.99)), Ms(Percentile(queue_ms, 0.5)),
        Ms(Percentile(queue_ms, 0.99)), Ms(Percentile(rejected_ms, 0.5)),
        Ms(Percentile(rejected_ms, 0.99)), late,
        ok > 0 ? absl::StrFormat("%.3f", static_cast<double>(exact) / ok) : "–", r.cpu_cores,
        absl::StrCat(MiB(r.start_memory.rss_kib), " / ", MiB(r.end_memory.rss_kib), " / ",
                     MiB(r.end_memory.hwm_kib)),
        r.load);
  }
  return o.str();
}

std::string MemoryTable(const std::vector<FleetResult>& rows) {
  std::ostringstream o;
  o << "| workers | service flags | calls | OK | RSS after start-up MiB | RSS after warm-up MiB | "
       "RSS after burst MiB | peak RSS (VmHWM) MiB | load 1 min |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const FleetResult& r : rows) {
    int ok = 0;
    for (const CallRecord& c : r.calls) ok += c.code == grpc::StatusCode::OK;
    o << absl::StrFormat("| %s | %s | %d | %d | %s | %s | %s | %s | %.2f |\n",
                         r.workers > 0 ? absl::StrCat(r.workers) : "default", r.service_flags,
                         r.calls.size(), ok, MiB(r.start_memory.rss_kib),
                         MiB(r.warm_memory.rss_kib), MiB(r.end_memory.rss_kib),
                         MiB(r.end_memory.hwm_kib), r.load);
  }
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  BenchFlags f;
  signmap::runtime::FlagSet flags(
      "ocr_fleet_bench",
      "Latency, accuracy and fleet load of the real signmap-ocr-service (issue 3 goals).", "");
  flags.AddString("service_binary", &f.service_binary, "signmap-ocr-service to spawn.");
  flags.AddString("model_dir", &f.model_dir, "Passed to the service (empty = its default).");
  flags.AddString("out", &f.out, "Also write the Markdown report here.");
  flags.AddString("phases", &f.phases,
                  "Comma-separated: a (one core), b (fleet), c (overload), m (memory).");
  flags.AddString("sizes", &f.sizes, "DB input sizes WxH for (a).");
  flags.AddString("recognizers", &f.recognizers, "Recognizers for (a).");
  flags.AddString("fleet_config", &f.fleet_config,
                  "WxH/recognizer for (b) and (c); empty = the pick from (a), else 480x352/"
                  "tesseract.");
  flags.AddString("service_args", &f.service_args,
                  "Extra service flags for every start, comma-separated (e.g. "
                  "--db_second_look=false).");
  flags.AddString("memory_workers", &f.memory_workers,
                  "(m): --workers values, comma-separated; \"default\" passes none.");
  flags.AddString("memory_second_look", &f.memory_second_look,
                  "(m): --db_second_look values, comma-separated.");
  flags.AddInt("memory_robots", &f.memory_robots, "(m): robots in each burst.");
  flags.AddDouble("memory_duration_s", &f.memory_duration_s, "(m): length of each burst [s].");
  flags.AddInt("views_per_door", &f.views_per_door, "Viewpoints per hotel5 door (30 doors).");
  flags.AddInt("max_frames", &f.max_frames, "Cap on the frames rendered (0 = all).");
  flags.AddInt("warmup", &f.warmup, "Untimed calls per configuration in (a).");
  flags.AddInt("single_core_cpu", &f.single_core_cpu, "CPU the service is pinned to in (a).");
  flags.AddInt("client_cpu", &f.client_cpu, "CPU the bench pins itself to (-1 = none).");
  flags.AddInt("robots", &f.robots, "Robots in (b).");
  flags.AddInt("overload_robots", &f.overload_robots, "Robots in (c).");
  flags.AddInt("fleet_workers", &f.fleet_workers, "Service --workers in (b) and (c).");
  flags.AddInt("queue_capacity", &f.queue_capacity, "Service --queue_capacity (-1 = default).");
  flags.AddDouble("period_s", &f.period_s, "Seconds between a robot's frames.");
  flags.AddDouble("duration_s", &f.duration_s, "Length of (b) [s].");
  flags.AddDouble("overload_duration_s", &f.overload_duration_s, "Length of (c) [s].");
  flags.AddInt("deadline_ms", &f.deadline_ms, "Deadline of every fleet call [ms].");
  flags.AddInt("jpeg_quality", &f.jpeg_quality, "JPEG quality of the frames sent.");
  flags.AddDouble("accuracy_goal", &f.accuracy_goal, "Exact room-number rate goal.");
  flags.AddDouble("boxes_goal", &f.boxes_goal, "Most detected boxes per frame.");
  flags.AddInt64("seed", &f.seed, "Seeds viewpoints, noise and robot phases.");
  if (absl::Status s = flags.Parse(argc, argv); !s.ok() || flags.help_requested()) {
    std::cerr << (s.ok() ? "" : std::string(s.message()) + "\n") << flags.Usage();
    return s.ok() ? 0 : 1;
  }
  if (f.client_cpu >= 0) PinTo(f.client_cpu);
  char dir_template[] = "/tmp/ocr_fleet_bench.XXXXXX";
  const std::string dir = mkdtemp(dir_template);
  std::string command;
  for (int i = 0; i < argc; ++i) absl::StrAppend(&command, i ? " " : "", argv[i]);

  const double load_start = LoadAverage1();
  const std::vector<Frame> frames =
      signmap::bench::RenderDoorAreaFrames(f.views_per_door, f.max_frames, f.jpeg_quality, f.seed);
  size_t jpeg_bytes = 0;
  for (const Frame& fr : frames) jpeg_bytes += fr.jpeg.size();
  std::ostringstream report;
  report << "# ocr-service fleet benchmark\n\n`" << command << "`\n\n"
         << frames.size() << " hotel5 door-area frames (640x480, easy/medium, JPEG q"
         << f.jpeg_quality << ", mean " << jpeg_bytes / std::max<size_t>(1, frames.size()) / 1024
         << " KiB), " << std::thread::hardware_concurrency() << " CPUs, load average at start "
         << absl::StrFormat("%.2f", load_start) << ".\n\n";

  std::string fleet_size = "480x352", fleet_recognizer = "tesseract";
  if (absl::StrContains(f.phases, 'a')) {
    const std::vector<ConfigResult> rows = RunSingleCore(f, frames, dir);
    report << "## (a) One core: single client, --workers=1 pinned to CPU " << f.single_core_cpu
           << "\n\nReadSigns digits-only; wall = client-measured; CPU = the service's threads' "
              "run time per call (not inflated by other processes). Goals: exact >= "
           << f.accuracy_goal << ", boxes <= " << f.boxes_goal << ", p50 <= 150 ms.\n\n"
           << SingleCoreTable(rows, f) << "\n";
    const ConfigResult* best = nullptr;
    for (const ConfigResult& r : rows) {
      if (r.MeetsGoals(f) && (best == nullptr || r.cpu_p50 < best->cpu_p50)) best = &r;
    }
    if (best != nullptr) {
      fleet_size = best->size, fleet_recognizer = best->recognizer;
      report << "Pick (lowest CPU p50 among the rows meeting the accuracy and boxes goals): **"
             << best->size << " / " << best->recognizer << "**.\n\n";
    } else {
      report << "No row meets the goals; (b) and (c) use " << fleet_size << " / "
             << fleet_recognizer << ".\n\n";
    }
  }
  if (!f.fleet_config.empty()) {
    const std::vector<std::string> parts = absl::StrSplit(f.fleet_config, '/');
    fleet_size = parts.at(0), fleet_recognizer = parts.at(1);
  }
  std::vector<FleetResult> fleet;
  if (absl::StrContains(f.phases, 'b')) {
    fleet.push_back(
        RunFleet(f, frames, fleet_size, fleet_recognizer, f.robots, f.duration_s, "b fleet", dir,
                 f.fleet_workers));
  }
  if (absl::StrContains(f.phases, 'c')) {
    fleet.push_back(RunFleet(f, frames, fleet_size, fleet_recognizer, f.overload_robots,
                             f.overload_duration_s, "c overload", dir, f.fleet_workers));
  }
  if (!fleet.empty()) {
    report << "## (b, c) Fleet: " << fleet_size << " / " << fleet_recognizer
           << ", --workers=" << f.fleet_workers << " on all CPUs, queue_capacity "
           << (f.queue_capacity < 0 ? std::string("default") : absl::StrCat(f.queue_capacity))
           << "\n\nEach robot: its own channel and TCP connection, one frame every " << f.period_s
           << " s at a random phase, deadline " << f.deadline_ms
           << " ms, one call in flight. Goal (b): p99 < 1000 ms, no errors; (c): rejections "
              "are RESOURCE_EXHAUSTED, fast, not DEADLINE_EXCEEDED.\n\n"
           << FleetTable(fleet, f) << "\n";
  }
  if (absl::StrContains(f.phases, 'm')) {
    std::vector<FleetResult> memory;
    for (const absl::string_view w : absl::StrSplit(f.memory_workers, ',', absl::SkipEmpty())) {
      for (const absl::string_view look :
           absl::StrSplit(f.memory_second_look, ',', absl::SkipEmpty())) {
        const int workers = w == "default" ? 0 : std::stoi(std::string(w));
        memory.push_back(RunFleet(f, frames, fleet_size, fleet_recognizer, f.memory_robots,
                                  f.memory_duration_s, "m memory", dir, workers,
                                  {absl::StrCat("--db_second_look=", std::string(look))}));
      }
    }
    report << "## (m) Memory: " << fleet_size << " / " << fleet_recognizer
           << ", resident set of the service (/proc/<pid>/status)\n\nStart-up = when the port "
              "file appears (every worker's engines loaded and warmed); warm-up = after 2 calls "
              "per worker; burst = "
           << f.memory_robots << " robots, one frame every " << f.period_s << " s each, for "
           << f.memory_duration_s << " s. Service default --workers is the pool's (2).\n\n"
           << MemoryTable(memory) << "\n";
  }
  std::cout << report.str();
  if (!f.out.empty()) std::ofstream(f.out) << report.str();
  return 0;
}
