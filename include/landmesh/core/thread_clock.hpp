// The calling thread's CPU time, for the per-stage thread-seconds that
// report.json and the benchmarks print (wall time would count waiting).
#pragma once

#include <time.h>

namespace landmesh {

// Seconds of CPU the calling thread has used.
inline double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace landmesh
