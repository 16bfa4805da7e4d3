// ServiceProcess: a signmap-ocr-service (or any server binary that takes
// --listen_address and --port_file) run as a child process for benchmarks,
// with the CPU-time readings the benchmarks report.
//
// Thread safety: the accessors may be called from any thread; Stop() and the
// destructor from one thread.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace signmap::bench {

// Restricts the calling thread — and the threads and processes it creates
// afterwards — to CPU `cpu`, or allows every CPU for cpu < 0.
void PinTo(int cpu);

class ServiceProcess {
 public:
  // Forks, pins the child to `cpu` (< 0: all CPUs), sets OMP_THREAD_LIMIT=1,
  // sends its stdout and stderr to `dir`/service.log and executes
  // `binary` --listen_address=127.0.0.1:0 --port_file=`dir`/port `args`...
  // Then waits up to 120 s for the port file. started() is false when the
  // child exited or no port appeared; log() has the child's output.
  ServiceProcess(const std::string& binary, const std::vector<std::string>& args, int cpu,
                 const std::string& dir);
  ~ServiceProcess();  // Stop()
  ServiceProcess(const ServiceProcess&) = delete;
  ServiceProcess& operator=(const ServiceProcess&) = delete;

  bool started() const { return port_ > 0 && pid_ > 0; }
  std::string target() const;  // "127.0.0.1:<port>"
  std::string log() const;     // the child's output so far

  // SIGTERM and reap (the service shuts down gracefully). Idempotent.
  void Stop();

  // Run time [ns] of the child's live threads, from
  // /proc/<pid>/task/*/schedstat (nanosecond resolution): for the CPU cost
  // of a single call. A thread that exits between two readings takes its
  // time with it, so a delta can be too small.
  int64_t ThreadsCpuNs() const;
  // utime + stime [ns] of the whole child, exited threads included, from
  // /proc/<pid>/stat (clock-tick resolution, 10 ms): for whole runs.
  int64_t TotalCpuNs() const;

  // Resident memory of the child [KiB] from /proc/<pid>/status: VmRSS now
  // and VmHWM (the peak RSS since it started). -1 when unreadable.
  struct Memory {
    int64_t rss_kib = -1;
    int64_t hwm_kib = -1;
  };
  Memory ResidentMemory() const;

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_file_;
};

}  // namespace signmap::bench
