// HomographyCue::process (issue 4): one frame of the monocular cue (pyramid of the new frame, LK
// tracking of the grid, homography fit, residuals) on two successive frames of the simulated flat
// descent, fed alternately, at 640x480, 1280x720 and 2208x1242 (ZED 2K), grid 20 px; least squares
// (the paper) vs RANSAC; and once with OpenCV limited to one thread (cv::setNumThreads(1)), since
// calcOpticalFlowPyrLK and the pyramid use OpenCV's parallel_for_.
// Counters: points = grid points, tracked = tracked fraction, e_px = mean residual.
// Run: build/perf/lz_homography_bench.
#include <benchmark/benchmark.h>

#include <map>
#include <opencv2/core.hpp>
#include <utility>

#include "lz/mono/homography_cue.hpp"
#include "lz/sim/simulator.hpp"

namespace {

using Frames = std::pair<cv::Mat, cv::Mat>;

const Frames& framesAt(int w, int h) {
  static std::map<std::pair<int, int>, Frames> cache;
  const auto key = std::make_pair(w, h);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  lz::sim::SimConfig cfg;
  cfg.scene.type = "flat";
  cfg.rig.width = w;
  cfg.rig.height = h;
  cfg.rig.focal_px = 700.0 * w / 1280.0;  // same field of view at every size
  const lz::sim::Simulator sim(cfg);
  Frames f{sim.renderFrame(30).left, sim.renderFrame(31).left};  // descending, after the hover
  return cache.emplace(key, std::move(f)).first->second;
}

void BM_HomographyCue(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
  const bool ransac = st.range(2) != 0;
  const bool one_thread = st.range(3) != 0;
  const Frames& f = framesAt(w, h);
  lz::mono::HomographyCueConfig cfg;
  cfg.grid_step_px = 20;
  cfg.fit = ransac ? "ransac" : "least_squares";
  lz::mono::HomographyCue cue(cfg);
  const int threads_before = cv::getNumThreads();
  if (one_thread) cv::setNumThreads(1);
  int64_t t_ns = 0;
  cue.process(f.first, t_ns);  // first frame: pyramid only
  bool second = true;
  double sum_e = 0, sum_tracked = 0;
  int points = 0;
  for (auto _ : st) {
    t_ns += 50'000'000;
    const lz::mono::HomographyResult r = cue.process(second ? f.second : f.first, t_ns);
    second = !second;
    benchmark::DoNotOptimize(r.e_px);
    sum_e += r.e_px;
    sum_tracked += r.tracked_fraction;
    points = r.grid_points;
  }
  if (one_thread) cv::setNumThreads(threads_before);
  const double n = static_cast<double>(st.iterations());
  st.counters["points"] = points;
  st.counters["tracked"] = n > 0 ? sum_tracked / n : 0.0;
  st.counters["e_px"] = n > 0 ? sum_e / n : 0.0;
  st.SetLabel(cfg.fit + (one_thread ? ", 1 OpenCV thread" : ""));
}

BENCHMARK(BM_HomographyCue)
    ->ArgNames({"w", "h", "ransac", "one_thread"})
    ->Args({640, 480, 0, 0})
    ->Args({640, 480, 1, 0})
    ->Args({1280, 720, 0, 0})
    ->Args({1280, 720, 1, 0})
    ->Args({1280, 720, 0, 1})
    ->Args({2208, 1242, 0, 0})
    ->Args({2208, 1242, 1, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
