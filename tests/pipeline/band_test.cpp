// The disparity band changes no decision on the simulated descents, and
// a wrong altitude hint falls back to the full range. Neither does matching the footprint
// region at full resolution and the rest of the image coarse (matcher.region), nor which thread
// runs the match's loops (runtime.branch_priority).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/core/parallel_for.hpp"
#include "lz/pipeline/latency_monitor.hpp"
#include "lz/pipeline/runner.hpp"
#include "lz/pipeline/trace_recorder.hpp"
#include "test_support.hpp"

namespace {

using lz::pipeline::DecisionRecord;

lz::pipeline::GraphConfig descent(const std::vector<std::string>& sets, bool band) {
  // The band acts on the stereo branch only; the stereo cue alone keeps these runs short. These
  // runs compare the matcher's passes, so the verdict's depth-noise model is off: it rightly reads a
  // pass matched below full resolution as noisier (footprint.disparity_noise_px), which would make
  // a difference that is not the matcher's.
  std::vector<std::string> all = {"runtime.deterministic=true", "sim.fps=8", "fusion.cues=stereo",
                                  std::string("matcher.band=") + (band ? "true" : "false"),
                                  "footprint.disparity_noise_px=0"};
  all.insert(all.end(), sets.begin(), sets.end());
  return lz::test::graphFrom("{}", all);
}

/// The reason without its figures: "stereo: slope 21.3 deg > 10.0 in cell (3,4)" -> "stereo: slope".
std::string reasonClass(const std::string& reason) {
  size_t end = reason.size();
  for (size_t i = 0; i < reason.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(reason[i])) || reason[i] == '(') {
      end = i;
      break;
    }
  }
  while (end > 0 && reason[end - 1] == ' ') --end;
  return reason.substr(0, end);
}

struct BandRun {
  std::vector<DecisionRecord> decisions;
  uint64_t warm_ups = 0, banded = 0, fallbacks = 0, region = 0, scaled = 0, bootstrap = 0, close = 0, mono_region = 0, mono_runs = 0, mono_thinned = 0;
};

BandRun run(const lz::pipeline::GraphConfig& cfg, lz::capture::Source& src) {
  BandRun r;
  lz::pipeline::PipelineRunner runner(cfg);
  runner.run(src, [&](const DecisionRecord& d) { r.decisions.push_back(d); }, nullptr);
  r.banded = runner.monitor().band_frames;
  r.fallbacks = runner.monitor().band_fallbacks;
  r.region = runner.monitor().region_frames;
  r.warm_ups = runner.monitor().warm_ups;
  r.scaled = runner.monitor().region_scaled_frames;
  r.bootstrap = runner.monitor().region_bootstrap_frames;
  r.close = runner.monitor().region_close_frames;
  r.mono_region = runner.monitor().mono_region_frames;
  r.mono_runs = runner.monitor().mono_runs;
  r.mono_thinned = runner.monitor().mono_region_thinned;
  return r;
}

/// Both configurations on the same frames, rendered once (they differ only in how frames are
/// processed: b's source settings are a's).
std::pair<BandRun, BandRun> runBoth(const lz::pipeline::GraphConfig& a, const lz::pipeline::GraphConfig& b) {
  auto src = lz::pipeline::makeSource(a);
  lz::test::RecordedSource rec(*src);
  BandRun ra = run(a, rec);
  rec.rewind();
  BandRun rb = run(b, rec);
  return {std::move(ra), std::move(rb)};
}

/// From frame `first` on (earlier ones: the region's coarse-only bootstrap, checked by the caller).
void expectSameDecisions(const BandRun& off, const BandRun& on, size_t first = 0) {
  ASSERT_EQ(off.decisions.size(), on.decisions.size());
  ASSERT_GT(off.decisions.size(), 30u);
  for (size_t i = first; i < off.decisions.size(); ++i) {
    const auto& a = off.decisions[i];
    const auto& b = on.decisions[i];
    ASSERT_EQ(a.seq, b.seq);
    EXPECT_EQ(a.decision, b.decision) << "frame " << a.seq << "\n off: " << lz::pipeline::toJsonLine(a)
                                      << "\n on:  " << lz::pipeline::toJsonLine(b);
    EXPECT_EQ(reasonClass(a.reason), reasonClass(b.reason))
        << "frame " << a.seq << ": '" << a.reason << "' vs '" << b.reason << "'";
  }
}

/// expectSameDecisions, and every figure and reason of every decision the same (NaN = NaN).
void expectSameFigures(const BandRun& a, const BandRun& b, const char* a_name, const char* b_name) {
  expectSameDecisions(a, b);
  const auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  for (size_t i = 0; i < a.decisions.size() && i < b.decisions.size(); ++i) {
    const auto &x = a.decisions[i], &y = b.decisions[i];
    EXPECT_EQ(x.reason, y.reason) << "frame " << x.seq;
    EXPECT_TRUE(same(x.slope_deg, y.slope_deg) && same(x.roughness_m, y.roughness_m) && same(x.coverage, y.coverage) &&
                same(x.height_m, y.height_m) && same(x.homography_error_px, y.homography_error_px) &&
                same(x.homography_error_footprint_px, y.homography_error_footprint_px))
        << "frame " << x.seq << "\n " << a_name << ": " << lz::pipeline::toJsonLine(x) << "\n " << b_name << ": "
        << lz::pipeline::toJsonLine(y);
  }
}

void expectBandChangesNothing(const std::vector<std::string>& sets, bool expect_banded = true) {
  const auto [off, on] = runBoth(descent(sets, false), descent(sets, true));
  EXPECT_EQ(off.banded, 0u);
  EXPECT_EQ(off.fallbacks, 0u);
  std::printf("%zu frames: %llu banded, %llu fallbacks\n", on.decisions.size(),
              static_cast<unsigned long long>(on.banded), static_cast<unsigned long long>(on.fallbacks));
  if (expect_banded) {
    EXPECT_GT(on.banded, on.decisions.size() / 2) << "the band should be in use most of the descent";
  }
  expectSameDecisions(off, on);
}

TEST(Band, FlatDescentDecisionsUnchanged) { expectBandChangesNothing({"sim.scene.type=flat", "sim.scene.slope_deg=0"}); }
TEST(Band, TwentyDegreeSlopeDecisionsUnchanged) {
  expectBandChangesNothing({"sim.scene.type=slope", "sim.scene.slope_deg=20"});
}
TEST(Band, StepsDecisionsUnchanged) { expectBandChangesNothing({"sim.scene.type=steps"}); }
TEST(Band, BoxDecisionsUnchanged) { expectBandChangesNothing({"sim.scene.type=box"}); }
TEST(Band, TexturelessDecisionsUnchanged) { expectBandChangesNothing({"sim.scene.type=textureless"}, false); }

void expectFallbackOnWrongHint(double scale) {
  // The hint (previous frame's footprint height) multiplied by scale: 5 puts the ground at or above
  // the band's top (6 m seen as 30 m: band [0, 16), ground at 14 px); 0.25 puts it below the band's
  // bottom (6 m seen as 1.5 m: band [16, 96)). (0.5 is not wrong enough: 6 m seen as 3 m gives
  // [13, 61), which still holds the ground.)
  const std::vector<std::string> sets = {"sim.scene.type=flat", "sim.scene.slope_deg=0", "source.max_frames=40",
                                         "matcher.band_hint_scale=" + std::to_string(scale)};
  const auto [off, on] = runBoth(descent(sets, false), descent(sets, true));
  std::printf("hint x %.2f, %zu frames: %llu banded, %llu fallbacks\n", scale, on.decisions.size(),
              static_cast<unsigned long long>(on.banded), static_cast<unsigned long long>(on.fallbacks));
  EXPECT_GT(on.fallbacks, on.decisions.size() / 2);
  expectSameDecisions(off, on);
}

TEST(Band, HintTooHighFallsBackAndChangesNoDecision) { expectFallbackOnWrongHint(5.0); }
TEST(Band, HintTooLowFallsBackAndChangesNoDecision) { expectFallbackOnWrongHint(0.25); }

/// band: the region together with the disparity band, which then narrows the whole-image matches
/// low down (where the region covers more than region_max_share of the image).
void expectRegionChangesNothing(const std::string& scene, bool band) {
  // 4 m -> 1.2 m: the region is a small part of the image high up and most of it low down.
  std::vector<std::string> sets = {"sim.scene.type=" + scene, "sim.trajectory.start_alt_m=4",
                                   "sim.trajectory.end_alt_m=1.2"};
  const auto cfg_off = descent(sets, false);
  sets.push_back("matcher.region=true");
  const auto [off, on] = runBoth(cfg_off, descent(sets, band));
  std::printf("%s: %zu frames, %llu with the footprint region at full resolution, %llu banded whole, %llu fallbacks\n",
              scene.c_str(), on.decisions.size(), static_cast<unsigned long long>(on.region),
              static_cast<unsigned long long>(on.banded), static_cast<unsigned long long>(on.fallbacks));
  EXPECT_EQ(off.region, 0u);
  if (band) {
    EXPECT_GT(on.banded, 3u) << "the band should narrow the whole-image matches low down";
    // Each frame is one of: the bootstrap, a region frame, a banded or fallen-back whole frame, or the
    // first whole frame (full range: the band's reference).
    EXPECT_LE(on.bootstrap + on.region + on.banded + on.fallbacks + 1, on.decisions.size());
  } else {
    EXPECT_EQ(on.banded, 0u);
  }
  EXPECT_GT(on.region, on.decisions.size() / 2) << "the region should be in use most of the descent";
  // Before a height is known (the first frame) only the coarse pass runs, and that frame is UNKNOWN.
  ASSERT_EQ(on.bootstrap, 1u);
  EXPECT_EQ(on.decisions.front().decision, lz::Decision::Unknown);
  EXPECT_NE(on.decisions.front().reason.find("bootstrap"), std::string::npos) << on.decisions.front().reason;
  expectSameDecisions(off, on, on.bootstrap);
}

TEST(Region, FlatDescentDecisionsUnchanged) { expectRegionChangesNothing("flat", false); }
TEST(Region, WithTheBandBoxDecisionsUnchanged) { expectRegionChangesNothing("box", true); }

/// region_close_min_box_px: low down, the coarse pass alone decides, and nothing changes.
void expectCloseCoarseChangesNothing(const std::string& scene) {
  // 4 m -> 1.2 m: 180 coarse px = the 1.5 m box (footprint plus margins) at 2.9 m on the default rig.
  std::vector<std::string> sets = {"sim.scene.type=" + scene, "sim.trajectory.start_alt_m=4",
                                   "sim.trajectory.end_alt_m=1.2"};
  const auto cfg_off = descent(sets, false);
  sets.insert(sets.end(), {"matcher.region=true", "matcher.region_close_min_box_px=180"});
  const auto [off, on] = runBoth(cfg_off, descent(sets, false));
  std::printf("%s: %zu frames: %llu region, %llu close (coarse alone), %llu bootstrap\n", scene.c_str(),
              on.decisions.size(), static_cast<unsigned long long>(on.region), static_cast<unsigned long long>(on.close),
              static_cast<unsigned long long>(on.bootstrap));
  EXPECT_EQ(off.close, 0u);
  EXPECT_GT(on.close, on.decisions.size() / 3) << "the lower part of the descent should be coarse alone";
  EXPECT_GT(on.region, on.decisions.size() / 4) << "and the upper part the region at full resolution";
  ASSERT_EQ(on.bootstrap, 1u);
  expectSameDecisions(off, on, on.bootstrap);
}

TEST(Region, CloseToTheGroundBoxDecisionsUnchanged) { expectCloseCoarseChangesNothing("box"); }
TEST(Region, CloseToTheGroundStepsDecisionsUnchanged) { expectCloseCoarseChangesNothing("steps"); }

/// region_max_box_px: between the box's first reaching the cap and the coarse pass's taking over,
/// the region is matched below full resolution, and nothing changes.
void expectScaledRegionChangesNothing(const std::string& scene) {
  // 4 m -> 1.2 m: the 1.5 m box spans 262 px at 4 m on the default rig, 360 at 2.9 m (180 coarse).
  std::vector<std::string> sets = {"sim.scene.type=" + scene, "sim.trajectory.start_alt_m=4",
                                   "sim.trajectory.end_alt_m=1.2"};
  const auto cfg_off = descent(sets, false);
  sets.insert(sets.end(), {"matcher.region=true", "matcher.region_close_min_box_px=180", "matcher.region_max_box_px=180"});
  const auto [off, on] = runBoth(cfg_off, descent(sets, false));
  std::printf("%s: %zu frames: %llu region (%llu below full resolution), %llu close, %llu bootstrap\n", scene.c_str(),
              on.decisions.size(), static_cast<unsigned long long>(on.region), static_cast<unsigned long long>(on.scaled),
              static_cast<unsigned long long>(on.close), static_cast<unsigned long long>(on.bootstrap));
  EXPECT_EQ(off.scaled, 0u);
  EXPECT_GT(on.scaled, on.decisions.size() / 4) << "the upper part of the descent should be matched scaled";
  EXPECT_EQ(on.scaled, on.region) << "from 4 m down every region box is over 180 px";
  EXPECT_GT(on.close, on.decisions.size() / 3) << "and the lower part coarse alone";
  ASSERT_EQ(on.bootstrap, 1u);
  expectSameDecisions(off, on, on.bootstrap);
}

TEST(Region, ScaledBoxBoxDecisionsUnchanged) { expectScaledRegionChangesNothing("box"); }
TEST(Region, ScaledBoxStepsDecisionsUnchanged) { expectScaledRegionChangesNothing("steps"); }

/// runtime.warm_up "always" (lz-profile's alone pass) runs the heavy stages once before a
/// deterministic run too; it must leave no state behind: every figure of every decision is the same.
TEST(Runtime, WarmUpInDeterministicModeChangesNoFigure) {
  const std::vector<std::string> sets = {"runtime.deterministic=true", "sim.fps=8", "fusion.cues=both",
                                         "sim.scene.type=box", "sim.trajectory.start_alt_m=4",
                                         "sim.trajectory.end_alt_m=1.2", "matcher.region=true"};
  auto cold = sets, warm = sets;
  cold.push_back("runtime.warm_up=live");  // the default: no warm-up in deterministic mode
  warm.push_back("runtime.warm_up=always");
  const auto [a, b] = runBoth(lz::test::graphFrom("{}", cold), lz::test::graphFrom("{}", warm));
  EXPECT_EQ(a.warm_ups, 0u);
  EXPECT_EQ(b.warm_ups, 1u);
  expectSameFigures(a, b, "cold", "warm");
  try {
    (void)lz::test::graphFrom("{}", {"runtime.warm_up=sometimes"});
    ADD_FAILURE() << "runtime.warm_up=sometimes must be rejected";
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("runtime.warm_up"), std::string::npos) << e.what();
  }
}

/// runtime.branch_priority "stereo" in a live run: the homography's thread runs items of the
/// match's loops (BM stripes, OpenCV's loops) between its own chunks. Whichever thread runs an
/// item, every figure of every decision must be the deterministic run's.
TEST(Runtime, BranchPriorityLiveChangesNoFigure) {
  const std::vector<std::string> sets = {"sim.fps=8",          "fusion.cues=both",
                                         "sim.scene.type=box", "sim.trajectory.start_alt_m=4",
                                         "sim.trajectory.end_alt_m=1.2", "matcher.region=true",
                                         "source.realtime=false", "runtime.decision_deadline_ms=60000"};
  auto det = sets, live = sets;
  det.push_back("runtime.deterministic=true");
  live.push_back("runtime.deterministic=false");
  live.push_back("runtime.threads=2");
  live.push_back("runtime.branch_priority=stereo");
  const auto helped_before = lz::highItemsHelped();
  const auto [a, b] = runBoth(lz::test::graphFrom("{}", det), lz::test::graphFrom("{}", live));
  std::cout << "items of the match's loops run by the homography's thread: " << lz::highItemsHelped() - helped_before
            << std::endl;
  expectSameFigures(a, b, "deterministic", "live");
  try {
    (void)lz::test::graphFrom("{}", {"runtime.branch_priority=mono"});
    ADD_FAILURE() << "runtime.branch_priority=mono must be rejected";
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("runtime.branch_priority"), std::string::npos) << e.what();
  }
  EXPECT_EQ(lz::test::graphFrom("{}", {}).runtime.branch_priority, "stereo");
}

/// Live with one worker: the thread that rectified a frame runs its match next, and the homography
/// waits in the deque for a thread (lz/pipeline/stereo_graph.cpp, where the two edges are made).
/// With the match's edge made first, oneTBB ran the homography first on that thread, and the match
/// waited behind it in every frame of this test.
TEST(Runtime, RectifyThreadGoesOnWithTheMatch) {
  const auto cfg = lz::test::graphFrom(
      "{}", {"sim.fps=8", "fusion.cues=both", "sim.scene.type=box", "sim.trajectory.start_alt_m=4",
             "sim.trajectory.end_alt_m=1.2", "source.realtime=false", "runtime.decision_deadline_ms=60000",
             "runtime.deterministic=false", "runtime.threads=1"});
  auto src = lz::pipeline::makeSource(cfg);
  lz::pipeline::PipelineRunner runner(cfg);
  lz::pipeline::TraceRecorder trace(lz::pipeline::LatencyMonitor::traceTracks());
  runner.monitor().setTrace(&trace);
  size_t decisions = 0;
  runner.run(*src, [&](const DecisionRecord&) { ++decisions; }, nullptr);
  runner.monitor().setTrace(nullptr);
  using lz::pipeline::Stage;
  struct Starts {
    int64_t match = -1, grid_end = -1, homography = -1;
  };
  std::map<int64_t, Starts> frames;
  for (const auto& s : trace.slices()) {
    if (s.seq < 0) continue;
    Starts& f = frames[s.seq];
    if (s.track == static_cast<int>(Stage::Match)) f.match = s.start_ns;
    if (s.track == static_cast<int>(Stage::Grid)) f.grid_end = s.start_ns + s.dur_ns;
    if (s.track == static_cast<int>(Stage::Homography)) f.homography = s.start_ns;
  }
  // The last frame is left out: once the source has ended, the caller's thread waits for the graph
  // inside it and may take the homography beside the match.
  if (!frames.empty()) frames.erase(std::prev(frames.end()));
  size_t checked = 0;
  for (const auto& [seq, f] : frames) {
    if (f.match < 0 || f.grid_end < 0 || f.homography < 0) continue;
    ++checked;
    EXPECT_LT(f.match, f.homography) << "frame " << seq << ": the homography ran before the match";
    EXPECT_LE(f.grid_end, f.homography) << "frame " << seq << ": the stereo branch did not run to its end first";
  }
  std::cout << checked << " frames with both branches traced, " << decisions << " decisions" << std::endl;
  EXPECT_GE(checked, decisions / 2) << "too few frames had both branches in the trace";
  EXPECT_GT(checked, 10u);
}

void expectCoarseMonoGridChangesNoFusedDecision(const std::string& scene, lz::Decision expected_last) {
  // Both cues: the footprint region's homography error decides once a height is known, and
  // mono.outside_step_px only thins the grid outside that region (80 px, as both benchmark graphs).
  std::vector<std::string> sets = {"runtime.deterministic=true", "sim.fps=8",          "fusion.cues=both",
                                   "sim.scene.type=" + scene,    "sim.trajectory.start_alt_m=3",
                                   "sim.trajectory.end_alt_m=1.2"};
  const auto cfg_dense = lz::test::graphFrom("{}", sets);
  sets.push_back("mono.outside_step_px=80");
  const auto [dense, coarse] = runBoth(cfg_dense, lz::test::graphFrom("{}", sets));
  expectSameDecisions(dense, coarse);
  std::printf("%s: %zu frames, %llu of %llu homography runs with the coarse grid outside the footprint region\n",
              scene.c_str(), coarse.decisions.size(), static_cast<unsigned long long>(coarse.mono_region),
              static_cast<unsigned long long>(coarse.mono_runs));
  EXPECT_EQ(dense.mono_region, 0u);
  EXPECT_GT(coarse.mono_region, coarse.decisions.size() / 2) << "the coarse grid should be in use most of the descent";
  ASSERT_FALSE(coarse.decisions.empty());
  EXPECT_EQ(coarse.decisions.back().decision, expected_last) << lz::pipeline::toJsonLine(coarse.decisions.back());
}

TEST(MonoRegion, FlatDescentFusedDecisionsUnchanged) { expectCoarseMonoGridChangesNoFusedDecision("flat", lz::Decision::Land); }
TEST(MonoRegion, WaterFusedDecisionsUnchanged) { expectCoarseMonoGridChangesNoFusedDecision("water", lz::Decision::Abort); }

void expectRegionMaxPointsChangesNoFusedDecision(const std::string& scene, lz::Decision expected_last) {
  // mono.region_max_points thins the footprint region's grid once the region holds more points
  // (close to the ground): the region's error is then over fewer points, and must still decide the
  // same. 64, the least allowed, so that the grid is thinned over most of this 3 m -> 1.2 m descent.
  std::vector<std::string> sets = {"runtime.deterministic=true", "sim.fps=8",          "fusion.cues=both",
                                   "sim.scene.type=" + scene,    "sim.trajectory.start_alt_m=3",
                                   "sim.trajectory.end_alt_m=1.2", "mono.outside_step_px=80"};
  const auto cfg_dense = lz::test::graphFrom("{}", sets);
  sets.push_back("mono.region_max_points=64");
  const auto [dense, thin] = runBoth(cfg_dense, lz::test::graphFrom("{}", sets));
  expectSameDecisions(dense, thin);
  std::printf("%s: %zu frames, %llu of %llu homography runs with the footprint region's grid thinned\n", scene.c_str(),
              thin.decisions.size(), static_cast<unsigned long long>(thin.mono_thinned),
              static_cast<unsigned long long>(thin.mono_runs));
  EXPECT_EQ(dense.mono_thinned, 0u);
  EXPECT_GT(thin.mono_thinned, thin.decisions.size() / 2) << "the thinned region grid should be in use most of the descent";
  ASSERT_FALSE(thin.decisions.empty());
  EXPECT_EQ(thin.decisions.back().decision, expected_last) << lz::pipeline::toJsonLine(thin.decisions.back());
}

TEST(MonoRegion, FlatDescentThinnedRegionDecisionsUnchanged) {
  expectRegionMaxPointsChangesNoFusedDecision("flat", lz::Decision::Land);
}
TEST(MonoRegion, WaterThinnedRegionDecisionsUnchanged) {
  expectRegionMaxPointsChangesNoFusedDecision("water", lz::Decision::Abort);
}

TEST(Region, ConfigKeysAreBoundAndRangeChecked) {
  const auto cfg = lz::test::graphFrom("matcher:\n  region: true\n  region_margin_m: 0.4\n  region_coarse_scale: 4\n");
  EXPECT_TRUE(cfg.matcher.region.enabled);
  EXPECT_DOUBLE_EQ(cfg.matcher.region.margin_m, 0.4);
  EXPECT_EQ(cfg.matcher.region.coarse_scale, 4);
  EXPECT_FALSE(lz::test::graphFrom("{}").matcher.region.enabled) << "off by default";
  EXPECT_THROW(lz::test::graphFrom("matcher:\n  region_coarse_scale: 3\n"), lz::InputError);
  // Together, the band narrows the whole-image matches (Region.WithTheBandBoxDecisionsUnchanged).
  const auto both = lz::test::graphFrom("matcher:\n  region: true\n  band: true\n");
  EXPECT_TRUE(both.matcher.region.enabled && both.matcher.band.enabled);
}

TEST(Band, ConfigKeysAreBoundAndRangeChecked) {
  const auto cfg = lz::test::graphFrom(
      "matcher:\n  band: true\n  band_obstacle_m: 1.5\n  band_below_m: 0.5\n  band_margin_px: 12\n");
  EXPECT_TRUE(cfg.matcher.band.enabled);
  EXPECT_DOUBLE_EQ(cfg.matcher.band.obstacle_m, 1.5);
  EXPECT_DOUBLE_EQ(cfg.matcher.band.below_m, 0.5);
  EXPECT_EQ(cfg.matcher.band.margin_px, 12);
  EXPECT_FALSE(lz::test::graphFrom("{}").matcher.band.enabled) << "off by default";
  EXPECT_THROW(lz::test::graphFrom("matcher:\n  band_margin_px: -1\n"), lz::InputError);
  EXPECT_THROW(lz::test::graphFrom("matcher:\n  band_obstacle_m: 1000\n"), lz::InputError);
  EXPECT_THROW(lz::test::graphFrom("matcher:\n  band_hint_scale: 0\n"), lz::InputError);
}

}  // namespace
