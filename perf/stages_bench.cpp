// Per-stage benchmarks of the stereo cue on a simulated 1280x720 frame at 3 m (BM, 64 and 96
// disparities). Run: build/perf/lz_stages_bench. Compare stages against each other in one run.
#include <benchmark/benchmark.h>

#include "lz/core/geometry.hpp"
#include "lz/sim/simulator.hpp"
#include "lz/stereo/block_matcher.hpp"
#include "lz/stereo/cloud_builder.hpp"
#include "lz/stereo/rectifier.hpp"
#include "lz/terrain/footprint.hpp"
#include "lz/terrain/terrain_grid.hpp"

namespace {

struct Fixture {
  lz::sim::SimConfig cfg;
  std::unique_ptr<lz::sim::Simulator> sim;
  lz::sim::SimFrame frame;
  std::unique_ptr<lz::stereo::Rectifier> rect;
  cv::Mat l, r;
  Eigen::Matrix3d R_level_rect;
  Fixture() {
    cfg.trajectory.start_alt_m = 3;
    cfg.trajectory.end_alt_m = 3;
    sim = std::make_unique<lz::sim::Simulator>(cfg);
    frame = sim->renderFrame(0);
    rect = std::make_unique<lz::stereo::Rectifier>(sim->calibration());
    rect->rectify(frame.left, frame.right, l, r);
    R_level_rect = lz::levelFromWorldCam(frame.T_world_cam0.R_world_body) * rect->geometry().R_cam0_rect();
  }
};

Fixture& fx() {
  static Fixture f;
  return f;
}

void BM_Rectify(benchmark::State& st) {
  auto& f = fx();
  cv::Mat l, r;
  for (auto _ : st) {
    f.rect->rectify(f.frame.left, f.frame.right, l, r);
    benchmark::DoNotOptimize(l.data);
  }
}
BENCHMARK(BM_Rectify)->Unit(benchmark::kMillisecond);

void BM_BlockMatch(benchmark::State& st) {
  auto& f = fx();
  lz::stereo::MatcherConfig mc;
  mc.num_disparities = static_cast<int>(st.range(0));
  lz::stereo::BlockMatcher bm(mc);
  for (auto _ : st) {
    auto d = bm.compute(f.l, f.r);
    benchmark::DoNotOptimize(d.disp_px.data);
  }
}
BENCHMARK(BM_BlockMatch)->Arg(64)->Arg(96)->Unit(benchmark::kMillisecond);

void BM_CloudAndGrid(benchmark::State& st) {
  auto& f = fx();
  lz::stereo::MatcherConfig mc;
  lz::stereo::BlockMatcher bm(mc);
  const auto d = bm.compute(f.l, f.r);
  lz::stereo::CloudBuilder cb(f.rect->geometry(), lz::stereo::CloudConfig{});
  lz::terrain::TerrainGrid grid(lz::terrain::GridConfig{});
  for (auto _ : st) {
    const auto cloud = cb.build(d, f.R_level_rect);
    const auto g = grid.evaluate(cloud);
    const auto v = lz::terrain::evaluateFootprint(g, lz::terrain::FootprintConfig{});
    benchmark::DoNotOptimize(v.worst_slope_deg);
  }
}
BENCHMARK(BM_CloudAndGrid)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
