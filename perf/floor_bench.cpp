// lz_floor_bench: the p99 / critical-path ratio that the 720p graph's shape reaches on this machine
// when every frame's work is exactly the same: the floor under issue 7's "p99 within 1.3x the
// critical path" line.
//
// A oneTBB flow graph with the graph's shape (rectify -> {match -> cloud -> grid, homography} ->
// join on seq -> decide), in a 2-slot arena pinned as the live runner pins it (ArenaPinning, one
// spare worker), fed at 30 Hz by a producer thread outside the arena, as the camera thread feeds
// the real graph. Each node does a fixed amount of work (no allocation): a serial part on the
// node's thread, then a parallel part cut into chunks run with lz::parallelFor, as the real stages
// run their stripes. The defaults reproduce the 720p graph's stages as lz-profile measured them
// alone on 22 Dec 2026 (latency alone, and CPU per frame), in ms of this machine's fastest
// single-thread speed (calibrated at start):
//   rectify     0.3 serial + 4.8 in 8 chunks  (alone 2.72 ms: the two remaps' row stripes)
//   match       4.5 serial + 3.7 in 7 chunks  (alone 6.35 ms, CPU 8.2: resizes, speckles, stripes)
//   cloud       1.1 serial; grid 0.74 serial
//   homography  1.9 serial + 2.3 in 4 chunks  (alone 3.05 ms, CPU 4.2: pyramid, then LK chunks)
//
// As lz-profile: an alone pass first (each frame's nodes one at a time, back to back), whose stage
// means give the critical path (rectify + max(match + cloud + grid, homography)); then the live pass
// at 30 Hz. Counters, from one iteration of 300 frames:
//   cp_ms                the critical path of the alone means
//   p50_ms, p99_ms       capture-to-decision latency of the live pass
//   p99_over_cp          the ratio (the line is 1.3)
//   alone_p99_over_cp    the alone pass's per-frame path: its p99 over the path of the means
// Arguments: cues 2 = both branches, 1 = the stereo branch only (no homography beside it); mem 0 =
// integer chains (the vCPUs' availability alone), 1 = sweeps over a 4 MB buffer per thread (caches
// and memory shared with the other branch and the host).
// Run: build/perf/lz_floor_bench [--benchmark_repetitions=3]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <tbb/flow_graph.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "lz/core/parallel_for.hpp"
#include "lz/pipeline/thread_pinning.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace flow = tbb::flow;

constexpr int kFrames = 300;
constexpr double kPeriodMs = 1000.0 / 30.0;

double msBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A dependent chain of integer multiply-adds: a fixed count of operations, no memory traffic.
uint64_t spin(uint64_t units, uint64_t x) {
  for (uint64_t i = 0; i < units; ++i) x = x * 6364136223846793005ULL + 1442695040888963407ULL;
  return x;
}

std::atomic<uint64_t> g_sink{0};  // keeps the chains from being optimised away

// The memory-bound kind: a read-modify-write sweep over this thread's 4 MB buffer (a 1280x720
// image of 4-byte pixels, larger than a core's L2), one unit per 4-byte element.
uint64_t sweep(uint64_t units, uint64_t x) {
  thread_local std::vector<uint32_t> buf(size_t{1} << 20, 1u);
  const size_t n = buf.size();
  size_t j = static_cast<size_t>(x) % n;
  for (uint64_t i = 0; i < units; ++i) {
    buf[j] = buf[j] * 2654435761u + 1u;
    if (++j == n) j = 0;
  }
  return buf[j];
}

uint64_t work(bool memory, uint64_t units, uint64_t x) { return memory ? sweep(units, x) : spin(units, x); }

// Units per ms at this thread's fastest: the best of 20 one-millisecond-ish trials.
double unitsPerMs(bool memory) {
  constexpr uint64_t kTrial = 1u << 20;
  double best_ms = 1e9;
  g_sink.fetch_add(work(memory, kTrial, 0),
                   std::memory_order_relaxed);  // first touch of the buffer
  for (int i = 0; i < 20; ++i) {
    const auto t0 = Clock::now();
    g_sink.fetch_add(work(memory, kTrial, static_cast<uint64_t>(i)), std::memory_order_relaxed);
    best_ms = std::min(best_ms, msBetween(t0, Clock::now()));
  }
  return static_cast<double>(kTrial) / best_ms;
}

struct StageWork {
  double serial_ms;
  double parallel_ms;  // total, over `chunks`
  int chunks;
};

struct Shape {
  StageWork rectify{0.3, 4.8, 8};
  StageWork match{4.5, 3.7, 7};
  StageWork cloud{1.1, 0.0, 1};
  StageWork grid{0.74, 0.0, 1};
  StageWork homography{1.9, 2.3, 4};
};

class Worker {
 public:
  Worker(bool memory, double units_per_ms) : memory_(memory), upm_(units_per_ms) {}
  void run(const StageWork& w) const {
    g_sink.fetch_add(work(memory_, units(w.serial_ms), 1), std::memory_order_relaxed);
    if (w.parallel_ms <= 0.0) return;
    const uint64_t per_chunk = units(w.parallel_ms / w.chunks);
    lz::parallelFor(w.chunks, [&](int begin, int end) {
      for (int c = begin; c < end; ++c) {
        g_sink.fetch_add(work(memory_, per_chunk, static_cast<uint64_t>(c) * 99991u), std::memory_order_relaxed);
      }
    });
  }

 private:
  uint64_t units(double ms) const { return static_cast<uint64_t>(ms * upm_); }
  bool memory_;
  double upm_;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

void BM_FloorGraph(benchmark::State& st) {
  const int cues = static_cast<int>(st.range(0));
  const bool memory = st.range(1) != 0;
  if (lz::pipeline::allowedCpus().size() < 2) {
    st.SkipWithError("needs two CPUs");
    return;
  }
  const Shape shape;
  // As the live runner with runtime.threads 2: two slots for workers, one spare worker, pinned.
  tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 4);
  tbb::task_arena arena(2, 0);
  lz::pipeline::ArenaPinning pinning(arena);
  const Worker w(memory, unitsPerMs(memory));

  for (auto _ : st) {
    // The alone pass: each frame's stages one at a time, back to back.
    std::vector<double> a_rect, a_match, a_cloud, a_grid, a_homo, a_path;
    arena.execute([&] {
      for (int i = 0; i < kFrames; ++i) {
        auto timed = [&](const StageWork& s, std::vector<double>& out) {
          const auto t0 = Clock::now();
          w.run(s);
          out.push_back(msBetween(t0, Clock::now()));
          return out.back();
        };
        const double r = timed(shape.rectify, a_rect);
        const double stereo = timed(shape.match, a_match) + timed(shape.cloud, a_cloud) + timed(shape.grid, a_grid);
        const double mono = cues == 2 ? timed(shape.homography, a_homo) : 0.0;
        a_path.push_back(r + std::max(stereo, mono));
      }
    });
    const double cp =
        mean(a_rect) + std::max(mean(a_match) + mean(a_cloud) + mean(a_grid), cues == 2 ? mean(a_homo) : 0.0);

    // The live pass.
    std::vector<Clock::time_point> t_in(kFrames);
    std::vector<double> e2e(kFrames, 0.0);
    std::atomic<int> decided{0};
    std::unique_ptr<flow::graph> g;
    using Joined = std::tuple<int, int>;
    std::unique_ptr<flow::function_node<int, int>> rect, match, cloud, grid, homo;
    std::unique_ptr<flow::join_node<Joined, flow::key_matching<int>>> join;
    std::unique_ptr<flow::function_node<Joined, flow::continue_msg>> decide;
    std::unique_ptr<flow::function_node<int, flow::continue_msg>> decide_stereo;
    auto finish = [&](int seq) {
      e2e[static_cast<size_t>(seq)] = msBetween(t_in[static_cast<size_t>(seq)], Clock::now());
      decided.fetch_add(1);
    };
    arena.execute([&] {
      g = std::make_unique<flow::graph>();
      auto stage = [&](const StageWork& s) {
        return std::make_unique<flow::function_node<int, int>>(*g, flow::serial, [&w, s](int seq) {
          w.run(s);
          return seq;
        });
      };
      rect = stage(shape.rectify);
      match = stage(shape.match);
      cloud = stage(shape.cloud);
      grid = stage(shape.grid);
      flow::make_edge(*rect, *match);
      flow::make_edge(*match, *cloud);
      flow::make_edge(*cloud, *grid);
      if (cues == 2) {
        homo = stage(shape.homography);
        join = std::make_unique<flow::join_node<Joined, flow::key_matching<int>>>(
            *g, [](int s) { return s; }, [](int s) { return s; });
        decide =
            std::make_unique<flow::function_node<Joined, flow::continue_msg>>(*g, flow::serial, [&](const Joined& j) {
              finish(std::get<0>(j));
              return flow::continue_msg();
            });
        flow::make_edge(*rect, *homo);
        flow::make_edge(*grid, flow::input_port<0>(*join));
        flow::make_edge(*homo, flow::input_port<1>(*join));
        flow::make_edge(*join, *decide);
      } else {
        decide_stereo = std::make_unique<flow::function_node<int, flow::continue_msg>>(*g, flow::serial, [&](int seq) {
          finish(seq);
          return flow::continue_msg();
        });
        flow::make_edge(*grid, *decide_stereo);
      }
    });
    const auto start = Clock::now();
    for (int i = 0; i < kFrames; ++i) {
      std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double, std::milli>(kPeriodMs * i)));
      t_in[static_cast<size_t>(i)] = Clock::now();
      arena.enqueue([&, i] { rect->try_put(i); });
    }
    while (decided.load() < kFrames) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    arena.execute([&] { g->wait_for_all(); });

    st.counters["cp_ms"] = cp;
    st.counters["p50_ms"] = percentile(e2e, 0.50);
    st.counters["p99_ms"] = percentile(e2e, 0.99);
    st.counters["max_ms"] = percentile(e2e, 1.0);
    st.counters["p99_over_cp"] = percentile(e2e, 0.99) / cp;
    st.counters["p50_over_cp"] = percentile(e2e, 0.50) / cp;
    st.counters["alone_p99_over_cp"] = percentile(a_path, 0.99) / cp;
    arena.execute([&] {
      decide.reset();
      decide_stereo.reset();
      join.reset();
      homo.reset();
      grid.reset();
      cloud.reset();
      match.reset();
      rect.reset();
      g.reset();
    });
  }
  st.SetLabel(std::string(cues == 2 ? "both branches" : "stereo branch only") +
              (memory ? ", memory sweeps" : ", integer chains"));
}
BENCHMARK(BM_FloorGraph)
    ->ArgNames({"cues", "mem"})
    ->Args({2, 0})
    ->Args({1, 0})
    ->Args({2, 1})
    ->Args({1, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
