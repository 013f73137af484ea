// lz_wake_bench: how late the second oneTBB worker joins a two-chunk loop after the arena has been
// idle for a frame period (rectify's two remaps at 30 fps), with the graph's thread pinning and
// without it (runtime.pin_threads, lz/pipeline/thread_pinning.hpp).
//
//   BM_SecondChunk/pin:0   no observer: the kernel places the threads
//   BM_SecondChunk/pin:1   ArenaPinning: slot i on CPU i; a worker keeps its CPU while it sleeps
//   BM_SecondChunk/pin:2   the same pin, but every thread gets its whole mask back when it leaves
//                          the arena (what ArenaPinning did before 4e7039e): the sleeping worker is
//                          woken wherever the kernel likes, and on a vCPU-packing kernel that is the
//                          busy vCPU, behind the thread that spawned the chunk
//
// One iteration = one frame: the producer (the benchmark's thread, outside the arena, as the
// graph's camera thread) sleeps idle_ms, enqueues a task that runs a two-chunk parallel loop (each
// chunk busy chunk_ms), and waits for it. Counters: late = share of frames whose second chunk
// started more than half a chunk after the first (one thread did both, or the second came late);
// gap_p50_us, gap_p99_us = the start-to-start gap. Compare the rows of one run: the machine's
// noise moves all of them together.
// Run: build/perf/lz_wake_bench [--benchmark_filter=BM_SecondChunk]
#include <benchmark/benchmark.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

#include "lz/pipeline/thread_pinning.hpp"

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kIdleMs = 33.0;  // 30 fps: the arena's threads fall asleep between frames
constexpr double kChunkMs = 1.2;  // one remap of a 1280x720 frame on one thread

double msBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

void busyFor(double ms) {
  const auto t0 = Clock::now();
  while (msBetween(t0, Clock::now()) < ms) {
  }
}

// Pins like ArenaPinning and gives every thread its whole mask back on exit (the old behaviour).
class RestoringPinning : public tbb::task_scheduler_observer {
 public:
  explicit RestoringPinning(tbb::task_arena& a) : tbb::task_scheduler_observer(a), cpus_(lz::pipeline::allowedCpus()) {
    CPU_ZERO(&whole_);
    for (int c : cpus_) CPU_SET(c, &whole_);
    observe(true);
  }
  ~RestoringPinning() override { observe(false); }
  void on_scheduler_entry(bool) override {
    const int cpu = lz::pipeline::cpuForSlot(tbb::this_task_arena::current_thread_index(), cpus_);
    if (cpu < 0) return;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    sched_setaffinity(0, sizeof(one), &one);
  }
  void on_scheduler_exit(bool) override { sched_setaffinity(0, sizeof(whole_), &whole_); }

 private:
  std::vector<int> cpus_;
  cpu_set_t whole_{};
};

void BM_SecondChunk(benchmark::State& st) {
  const int pin = static_cast<int>(st.range(0));
  if (lz::pipeline::allowedCpus().size() < 2) {
    st.SkipWithError("needs two CPUs");
    return;
  }
  // As the live runner with runtime.threads 2: two arena slots, both for workers, one spare worker.
  tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 4);
  tbb::task_arena arena(2, 0);
  std::unique_ptr<tbb::task_scheduler_observer> observer;
  if (pin == 1) observer = std::make_unique<lz::pipeline::ArenaPinning>(arena);
  if (pin == 2) observer = std::make_unique<RestoringPinning>(arena);
  std::vector<double> gaps_ms;
  for (auto _ : st) {
    st.PauseTiming();
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(kIdleMs));
    st.ResumeTiming();
    std::atomic<bool> done{false};
    Clock::time_point start[2];
    arena.enqueue([&] {
      tbb::parallel_for(
          0, 2,
          [&](int k) {
            start[k] = Clock::now();
            busyFor(kChunkMs);
          },
          tbb::simple_partitioner());
      done.store(true);
    });
    while (!done.load()) std::this_thread::sleep_for(std::chrono::microseconds(100));
    gaps_ms.push_back(std::abs(msBetween(start[0], start[1])));
  }
  observer.reset();
  std::sort(gaps_ms.begin(), gaps_ms.end());
  const size_t n = gaps_ms.size();
  if (n == 0) return;
  const auto late = std::count_if(gaps_ms.begin(), gaps_ms.end(), [](double g) { return g > 0.5 * kChunkMs; });
  st.counters["late"] = static_cast<double>(late) / static_cast<double>(n);
  st.counters["gap_p50_us"] = 1e3 * gaps_ms[n / 2];
  st.counters["gap_p99_us"] = 1e3 * gaps_ms[std::min(n - 1, n * 99 / 100)];
  st.SetLabel(pin == 0 ? "unpinned" : pin == 1 ? "ArenaPinning (workers keep their CPU)" : "pinned, mask restored on exit");
}
BENCHMARK(BM_SecondChunk)->ArgName("pin")->Arg(0)->Arg(1)->Arg(2)->Iterations(200)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
