// Acceptance for the runtime: decision deadline under an injected delay, bounded in-flight frames,
// counted drops and flat memory under a source twice as fast as the pipeline.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "lz/capture/sim_source.hpp"
#include "pipeline/test_support.hpp"

namespace {

using lz::Decision;

// A small rig keeps rendering cheap; the runtime behaviour does not depend on resolution.
const std::vector<std::string> kSmallRig = {"sim.rig.width=320", "sim.rig.height=240", "sim.rig.focal_px=175",
                                            "matcher.num_disparities=32", "matcher.block_size=9",
                                            "runtime.stats_period_ms=0"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(Runtime, InjectedDelayGivesDeadlineAbortsOnTime) {
  const auto cfg = lz::test::graphFrom(
      "{}", with(kSmallRig, {"matcher.inject_delay_ms=200", "runtime.decision_deadline_ms=100", "sim.fps=20",
                             "source.max_frames=60", "runtime.heartbeat_ms=1000", "runtime.max_in_flight=4"}));
  const auto run = lz::test::runPipeline(cfg);
  size_t frames = 0;
  bool seen_land = false;
  for (const auto& d : run.decisions) {
    seen_land |= d.decision == Decision::Land;
    if (d.seq < 0) continue;
    ++frames;
    EXPECT_EQ(d.decision, Decision::Abort) << lz::pipeline::toJsonLine(d);
    EXPECT_EQ(d.reason.rfind("deadline", 0), 0u) << lz::pipeline::toJsonLine(d);
    // On time: the watchdog's margin is a scheduler's under a sanitizer on a loaded machine.
    EXPECT_LE(d.latency_ms, cfg.runtime.decision_deadline_ms + 100) << lz::pipeline::toJsonLine(d);
    EXPECT_GE(d.latency_ms, cfg.runtime.decision_deadline_ms - 1) << lz::pipeline::toJsonLine(d);
  }
  EXPECT_FALSE(seen_land) << "no LAND may follow late";
  // Every frame offered is decided or superseded; the late results were dropped.
  EXPECT_EQ(frames + run.dropped, run.offered);
  EXPECT_GT(run.late, 0u);
  EXPECT_GT(frames, 10u) << "frames are decided, not all superseded (how many is the machine's)";
  std::printf("%zu frames, all ABORT deadline; %lu late results dropped, %lu superseded\n", frames,
              static_cast<unsigned long>(run.late), static_cast<unsigned long>(run.dropped));
}

long residentKb() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

TEST(Runtime, OverloadKeepsInFlightBoundedDropsCountedMemoryFlat) {
  // The matching node is held to ~40 ms a frame (about 25 Hz); the source runs at 50 Hz for 20 s.
  const auto cfg = lz::test::graphFrom(
      "{}", with(kSmallRig, {"matcher.inject_delay_ms=40", "sim.fps=50", "runtime.max_in_flight=2",
                             "runtime.decision_deadline_ms=500", "sim.trajectory.hover_start_s=1",
                             "sim.trajectory.descent_mps=0.27", "sim.trajectory.hover_end_s=0.5"}));
  auto src = lz::pipeline::makeSource(cfg);
  ASSERT_GE(src->frameCount(), 1000u) << "need 20 s of frames";
  std::atomic<bool> stop{false};
  std::vector<long> rss;
  std::thread sampler([&] {
    while (!stop.load()) {
      rss.push_back(residentKb());
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  });
  const auto run = lz::test::runPipeline(cfg, *src);
  stop.store(true);
  sampler.join();

  const double decided_rate = static_cast<double>(run.decisions.size()) / run.result.elapsed_s;
  const double offered_rate = static_cast<double>(run.offered) / run.result.elapsed_s;
  std::printf("offered %.1f Hz, decided %.1f Hz, admitted %lu, dropped %lu, max in flight %d (in graph %d) over %.1f s\n",
              offered_rate, decided_rate, static_cast<unsigned long>(run.admitted),
              static_cast<unsigned long>(run.dropped), run.max_in_flight_seen, run.max_in_graph_seen,
              run.result.elapsed_s);
  EXPECT_GE(run.result.elapsed_s, 19.0);
  EXPECT_GE(offered_rate, 1.8 * decided_rate) << "the source must run at about twice the pipeline's rate";
  EXPECT_LE(run.max_in_flight_seen, cfg.runtime.max_in_flight);
  // Counted by the node adapters, independently of the limiter: frames between rectify and sink.
  EXPECT_LE(run.max_in_graph_seen, cfg.runtime.max_in_flight);
  EXPECT_GE(run.max_in_graph_seen, 1);
  EXPECT_GT(run.dropped, run.offered / 3);
  EXPECT_EQ(run.dropped + run.decisions.size(), run.offered) << "every frame is decided or counted as dropped";
  // Memory after warm-up (the first 3 s) stays within 10%.
  ASSERT_GT(rss.size(), 40u);
  long lo = rss[12], hi = rss[12];
  for (size_t i = 12; i < rss.size(); ++i) {
    lo = std::min(lo, rss[i]);
    hi = std::max(hi, rss[i]);
  }
  std::printf("RSS after warm-up: %ld..%ld kB (growth %ld kB)\n", lo, hi, hi - lo);
  EXPECT_LE(static_cast<double>(hi), 1.10 * static_cast<double>(lo));
  // Most of the RSS is the pre-rendered frames; what the graph itself adds must not grow either.
  EXPECT_LT(hi - lo, 16 * 1024) << "more than 16 MB of growth after warm-up";
}

}  // namespace
