// CPU time of the calling thread, for per-core cost figures on a shared
// machine (a thread's CPU time does not count the time it waited for a core,
// unlike wall time).
#pragma once

#include <ctime>

namespace signmap {

// CPU time consumed by the calling thread so far [ms]
// (CLOCK_THREAD_CPUTIME_ID).
inline double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

}  // namespace signmap
