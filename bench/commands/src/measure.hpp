// measure.hpp — what the benchmarks read besides the wall clock: CPU time
// (on a shared machine a run's CPU time is what it costs, its wall time
// includes preemption) and the 1-minute load average printed beside every
// figure. Header-only: the Google Benchmark binaries (bench/) use it too.
#pragma once

#include <cstdlib>
#include <ctime>

namespace rubble::bench {

// CPU time (s) of the whole process, all threads.
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// CPU time (s) of the calling thread.
inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The 1-minute load average (0 when the system does not tell).
inline double load_average() {
  double load[1] = {0};
  return getloadavg(load, 1) == 1 ? load[0] : 0;
}

}  // namespace rubble::bench
