// HomographyCue::process (issue 4): one frame of the monocular cue (pyramid of the new frame, LK
// tracking of the grid, homography fit, residuals) on two successive frames of the simulated flat
// descent, fed alternately, at 640x480, 1280x720 and 2208x1242 (ZED 2K), grid 20 px; least squares
// (the paper) vs RANSAC; and once with OpenCV limited to one thread (cv::setNumThreads(1)), since
// calcOpticalFlowPyrLK and the pyramid use OpenCV's parallel_for_.
// With region:1 the footprint region (the central 1.2 m square at 2 m, as the graph projects it) is
// fitted again (HomographyResult::e_region_px). BM_BlockMatchReference is the graph's block matcher
// (BM, 64 disparities, 1280x720) on the same run, for the ratio the issue asks for.
// Counters: points = grid points, tracked = tracked fraction, e_px = mean residual.
// Run: build/perf/lz_homography_bench.
#include <benchmark/benchmark.h>

#include <map>
#include <opencv2/core.hpp>
#include <utility>

#include "lz/mono/homography_cue.hpp"
#include "lz/sim/simulator.hpp"
#include "lz/stereo/matcher.hpp"

namespace {

using Frames = std::pair<cv::Mat, cv::Mat>;

lz::sim::SimFrame pairAt(int w, int h) {
  lz::sim::SimConfig cfg;
  cfg.scene.type = "flat";
  cfg.rig.width = w;
  cfg.rig.height = h;
  cfg.rig.focal_px = 700.0 * w / 1280.0;
  const lz::sim::Simulator sim(cfg);
  return sim.renderFrame(30);
}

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
  const bool region = st.range(4) != 0;
  const Frames& f = framesAt(w, h);
  // The footprint (1 m + 0.1 m margins) at about 5 m (the descent's altitude at frame 30), centred.
  const float half = static_cast<float>(700.0 * w / 1280.0 * 0.6 / 5.0);
  const float cx = 0.5f * static_cast<float>(w), cy = 0.5f * static_cast<float>(h);
  const std::vector<cv::Point2f> poly = {{cx - half, cy - half}, {cx + half, cy - half}, {cx + half, cy + half},
                                         {cx - half, cy + half}};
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
    const lz::mono::HomographyResult r = cue.process(second ? f.second : f.first, t_ns, region ? &poly : nullptr);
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
  st.SetLabel(cfg.fit + (one_thread ? ", 1 OpenCV thread" : "") + (region ? ", + footprint region" : ""));
}

void BM_BlockMatchReference(benchmark::State& st) {
  const lz::sim::SimFrame f = pairAt(1280, 720);  // unrectified, ideal rig: close enough for timing
  lz::stereo::MatcherConfig m;
  m.type = "bm";
  m.num_disparities = 64;
  auto matcher = lz::stereo::makeMatcher(m);
  for (auto _ : st) {
    const lz::stereo::Disparity d = matcher->compute(f.left, f.right);
    benchmark::DoNotOptimize(d);
  }
  st.SetLabel("bm, 64 disparities, 1280x720");
}
BENCHMARK(BM_BlockMatchReference)->Unit(benchmark::kMillisecond);

BENCHMARK(BM_HomographyCue)
    ->ArgNames({"w", "h", "ransac", "one_thread", "region"})
    ->Args({640, 480, 0, 0, 0})
    ->Args({640, 480, 1, 0, 0})
    ->Args({1280, 720, 0, 0, 0})
    ->Args({1280, 720, 0, 0, 1})
    ->Args({1280, 720, 1, 0, 0})
    ->Args({1280, 720, 0, 1, 0})
    ->Args({2208, 1242, 0, 0, 0})
    ->Args({2208, 1242, 1, 0, 0})
    ->Unit(benchmark::kMillisecond);

// LK cost knobs at 1280x720 (least squares, no region): pyramid levels, window side, forward-backward
// check on/off; one OpenCV thread so that the time is the CPU the node costs.
void BM_HomographyLk(benchmark::State& st) {
  const Frames& f = framesAt(1280, 720);
  lz::mono::HomographyCueConfig cfg;
  cfg.lk_levels = static_cast<int>(st.range(0));
  cfg.lk_window_px = static_cast<int>(st.range(1));
  cfg.fb_check_px = st.range(2) != 0 ? 1.0 : 0.0;
  cfg.lk_max_iter = static_cast<int>(st.range(3));
  lz::mono::HomographyCue cue(cfg);
  const int threads_before = cv::getNumThreads();
  cv::setNumThreads(1);
  int64_t t_ns = 0;
  cue.process(f.first, t_ns);
  bool second = true;
  double sum_e = 0, sum_tracked = 0;
  for (auto _ : st) {
    t_ns += 50'000'000;
    const lz::mono::HomographyResult r = cue.process(second ? f.second : f.first, t_ns);
    second = !second;
    sum_e += r.e_px;
    sum_tracked += r.tracked_fraction;
  }
  cv::setNumThreads(threads_before);
  const double n = static_cast<double>(st.iterations());
  st.counters["tracked"] = n > 0 ? sum_tracked / n : 0.0;
  st.counters["e_px"] = n > 0 ? sum_e / n : 0.0;
}
BENCHMARK(BM_HomographyLk)
    ->ArgNames({"levels", "win", "fb", "iter"})
    ->Args({3, 21, 1, 30})
    ->Args({2, 21, 1, 30})
    ->Args({1, 21, 1, 30})
    ->Args({3, 15, 1, 30})
    ->Args({3, 21, 0, 30})
    ->Args({3, 21, 1, 10})
    ->Args({2, 15, 1, 10})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
