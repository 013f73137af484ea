// The whole graph (issue 7): the real PipelineRunner in deterministic mode (one arena slot, each
// event pushed and the graph drained before the next, no deadlines) on the built-in simulated
// descent at 640x480, 1280x720 and 2208x1242, both cues, BM with 64 disparities, the rest at the
// built-in defaults. The focal length scales with the width (700 px at 1280) so every resolution
// sees the same field of view; the first 12 frames of the descent are its hover at 6 m.
// The frames are rendered once per resolution (a SimSource drained into memory) and replayed from
// memory by a small Source, so neither rendering nor graph construction is timed: the time is
// RunResult::elapsed_s (first event to last decision, graph teardown included), via manual timing.
// OpenCV's own parallel loops (remap, BM, LK) still use the machine's cores inside a stage.
// Counters: ms/frame (the manual time per frame), frames/s, decisions (per run, must be = frames), and
// the monitor's mean latency per node (rectify_ms ... decide_ms) and its capture-to-decision p50
// (e2e_p50_ms; unlike the mean, not moved by the first frame's buffer allocations) from the last run.
// Run: build/perf/lz_graph_bench --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lz/capture/source.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/latency_monitor.hpp"
#include "lz/pipeline/runner.hpp"

namespace {

constexpr int kFrames = 12;

lz::pipeline::GraphConfig graphConfig(int w, int h) {
  const std::vector<std::string> sets = {
      "sim.rig.width=" + std::to_string(w),
      "sim.rig.height=" + std::to_string(h),
      "sim.rig.focal_px=" + std::to_string(700.0 * w / 1280.0),
      "matcher.type=bm",
      "matcher.num_disparities=64",
      "runtime.deterministic=true",
      "source.realtime=false",
      "source.max_frames=" + std::to_string(kFrames),
      "outputs.print_config=false",
      "runtime.stats_period_ms=0",
  };
  lz::pipeline::GraphConfig cfg = lz::pipeline::parseGraphConfig("{}", "(built-in)", sets);
  lz::pipeline::finalizeGraphConfig(cfg);
  return cfg;
}

/// A source's events, recorded once.
struct Recording {
  lz::StereoCalibration calib;
  std::vector<lz::capture::SourceEvent> events;
  size_t frames = 0;
};

const Recording& recordingAt(const lz::pipeline::GraphConfig& cfg) {
  static std::map<std::pair<int, int>, Recording> cache;
  const auto key = std::make_pair(cfg.sim.rig.width, cfg.sim.rig.height);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  auto src = lz::pipeline::makeSource(cfg);
  Recording rec;
  rec.calib = src->calibration();
  lz::capture::SourceEvent ev;
  while (src->next(ev)) {
    rec.frames += ev.kind == lz::capture::SourceEvent::Kind::Frame;
    rec.events.push_back(ev);
  }
  return cache.emplace(key, std::move(rec)).first->second;
}

/// Replays a recording (the images are shared, not copied).
class ReplaySource : public lz::capture::Source {
 public:
  explicit ReplaySource(const Recording& rec) : rec_(rec) {}
  bool next(lz::capture::SourceEvent& ev) override {
    if (i_ >= rec_.events.size()) return false;
    ev = rec_.events[i_++];
    return true;
  }
  const lz::StereoCalibration& calibration() const override { return rec_.calib; }
  size_t frameCount() const override { return rec_.frames; }
  std::string describe() const override { return "recorded simulator frames"; }

 private:
  const Recording& rec_;
  size_t i_ = 0;
};

void BM_Graph(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = static_cast<int>(st.range(1));
  const lz::pipeline::GraphConfig cfg = graphConfig(w, h);
  const Recording& rec = recordingAt(cfg);
  double total_s = 0;
  int64_t decisions = 0;
  std::map<std::string, double> node_ms;
  for (auto _ : st) {
    ReplaySource src(rec);
    lz::pipeline::PipelineRunner runner(cfg);
    decisions = 0;
    const lz::pipeline::RunResult r =
        runner.run(src, [&](const lz::pipeline::DecisionRecord& d) { decisions += d.seq >= 0; }, nullptr);
    st.SetIterationTime(r.elapsed_s);
    total_s += r.elapsed_s;
    using lz::pipeline::Stage;
    for (Stage s : {Stage::Rectify, Stage::Match, Stage::Cloud, Stage::Grid, Stage::Homography, Stage::Decide}) {
      node_ms[std::string(lz::pipeline::stageName(s)) + "_ms"] = runner.monitor().stage(s).mean_ms;
    }
    node_ms["e2e_p50_ms"] = runner.monitor().endToEnd().p50_ms;
  }
  const double frames = static_cast<double>(rec.frames) * static_cast<double>(st.iterations());
  st.counters["ms/frame"] = frames > 0 ? 1e3 * total_s / frames : 0.0;
  st.counters["frames/s"] = total_s > 0 ? frames / total_s : 0.0;
  st.counters["decisions"] = static_cast<double>(decisions);
  for (const auto& [k, v] : node_ms) st.counters[k] = v;
  st.SetLabel(std::to_string(rec.frames) + " frames/run, deterministic, both cues, bm 64");
}

BENCHMARK(BM_Graph)
    ->ArgNames({"w", "h"})
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Args({2208, 1242})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
