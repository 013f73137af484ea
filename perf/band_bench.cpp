// Disparity band vs full range (issue 3, item 2): BM on a simulated 1280x720 frame at 3 m and 6 m,
// 96 disparities (the default graph), the band chosen from the true altitude with the default
// BandConfig (obstacles to 1 m, ground to 1 m below, 8 px margin). Both run in one process; the
// banded benchmark reports its time over the full range's as the counter "ratio".
// Run: build/perf/lz_band_bench.
#include <benchmark/benchmark.h>

#include <chrono>
#include <map>

#include "lz/sim/simulator.hpp"
#include "lz/stereo/block_matcher.hpp"
#include "lz/stereo/disparity_band.hpp"
#include "lz/stereo/rectifier.hpp"

namespace {

struct Pair {
  cv::Mat l, r;
  double fb = 0, altitude_m = 0;
};

const Pair& pairAt(int alt_m) {
  static std::map<int, Pair> cache;
  auto it = cache.find(alt_m);
  if (it != cache.end()) return it->second;
  lz::sim::SimConfig cfg;
  cfg.trajectory.start_alt_m = alt_m;
  cfg.trajectory.end_alt_m = alt_m;
  lz::sim::Simulator sim(cfg);
  const auto frame = sim.renderFrame(0);
  lz::stereo::Rectifier rect(sim.calibration());
  Pair p;
  rect.rectify(frame.left, frame.right, p.l, p.r);
  p.fb = rect.geometry().K(0, 0) * rect.geometry().baseline_m;
  p.altitude_m = frame.truth.altitude_m;
  return cache.emplace(alt_m, p).first->second;
}

// Mean ms per full-range match, by altitude (filled by BM_FullRange, read by BM_Band).
std::map<int, double>& fullMs() {
  static std::map<int, double> m;
  return m;
}

template <class F>
double timeIt(benchmark::State& st, F&& f) {
  double total_ms = 0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  return st.iterations() > 0 ? total_ms / static_cast<double>(st.iterations()) : 0.0;
}

void BM_FullRange(benchmark::State& st) {
  const int alt = static_cast<int>(st.range(0));
  const Pair& p = pairAt(alt);
  lz::stereo::MatcherConfig mc;  // 96 disparities from 0
  lz::stereo::BlockMatcher bm(mc);
  const double ms = timeIt(st, [&] { benchmark::DoNotOptimize(bm.compute(p.l, p.r).disp_px.data); });
  fullMs()[alt] = ms;
  st.counters["disparities"] = mc.num_disparities;
  st.counters["ms"] = ms;
}

void BM_Band(benchmark::State& st) {
  const int alt = static_cast<int>(st.range(0));
  const Pair& p = pairAt(alt);
  lz::stereo::MatcherConfig mc;
  lz::stereo::BlockMatcher bm(mc);
  lz::stereo::BandConfig bc;
  bc.enabled = true;
  const lz::stereo::DisparityBand band = lz::stereo::chooseBand(p.altitude_m, p.fb, mc, bc);
  const double ms =
      timeIt(st, [&] { benchmark::DoNotOptimize(bm.computeBand(p.l, p.r, band.min_disp, band.num_disp).disp_px.data); });
  st.counters["band_lo"] = band.min_disp;
  st.counters["disparities"] = band.num_disp;
  st.counters["ms"] = ms;
  const auto it = fullMs().find(alt);
  if (it != fullMs().end() && it->second > 0) st.counters["ratio"] = ms / it->second;
}

// Registered in this order: each altitude's full range runs before its band.
BENCHMARK(BM_FullRange)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Band)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
