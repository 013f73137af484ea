#pragma once
// Time helpers. All lz timestamps are int64 nanoseconds.
//  - t_ns on graph payloads: std::chrono::steady_clock at capture (host clock).
//  - t_sensor_ns: the sensor's own clock (simulator time, EuRoC stamps); used for IMU lookup.
#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>

namespace lz {

/// steady_clock now, in nanoseconds.
inline int64_t steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// CPU time consumed by the calling thread so far, in nanoseconds (CLOCK_THREAD_CPUTIME_ID; 0 if
/// the clock is unavailable).
inline int64_t threadCpuNs() {
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0;
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// CPU time consumed by the whole process so far (every thread), in nanoseconds
/// (CLOCK_PROCESS_CPUTIME_ID; 0 if the clock is unavailable).
inline int64_t processCpuNs() {
  timespec ts{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0) return 0;
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Page faults taken by the calling thread so far, minor and major (getrusage RUSAGE_THREAD; -1 if
/// unavailable). On a VM a minor fault costs microseconds: a stage that touches memory it has not
/// touched before pays them on the critical path.
inline int64_t threadPageFaults() {
  rusage ru{};
  if (getrusage(RUSAGE_THREAD, &ru) != 0) return -1;
  return static_cast<int64_t>(ru.ru_minflt) + static_cast<int64_t>(ru.ru_majflt);
}

/// The calling thread's kernel id (what perf, ftrace and /proc/<pid>/task show; cached per thread).
inline int64_t osThreadId() {
  static thread_local const int64_t tid = static_cast<int64_t>(syscall(SYS_gettid));
  return tid;
}

constexpr int64_t msToNs(double ms) { return static_cast<int64_t>(ms * 1e6); }
constexpr double nsToMs(int64_t ns) { return static_cast<double>(ns) * 1e-6; }
constexpr double nsToS(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace lz
