// Landing trials as in the paper (descend, stop at the first danger) on each surface, fused cues,
// through the real graph (deterministic mode), 2 m -> 1 m.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "lz/pipeline/trial.hpp"
#include "test_support.hpp"

namespace {

using lz::pipeline::TrialMode;
using lz::pipeline::TrialOutcome;

// The suite's smoke version: 3 seeds a surface (on leaves the fused and the monocular outcomes are
// far enough apart for 3 to tell them apart; perf/README.md). The campaign of record, 10 live
// descents a surface from 6 m with the built-in graph, is `lz-eval trials` (perf/trials/).
constexpr int kSmokeSeeds = 3;

/// One descent per seed through the fused graph; each is judged three ways from the same decisions:
/// fused, and each cue alone (the records carry what each cue alone would have decided).
struct Trials {
  std::vector<TrialOutcome> fused, stereo, mono;
};

int landed(const std::vector<TrialOutcome>& t) {
  int n = 0;
  for (const auto& o : t) n += o.landed;
  return n;
}

std::string describe(const TrialOutcome& o) {
  if (o.landed) return "LAND" + (o.hold_frames ? " (after " + std::to_string(o.hold_frames) + " frames held)" : std::string());
  return std::string(lz::toString(o.stop_decision)) + " at " + std::to_string(o.stop_altitude_m).substr(0, 4) + " m: " + o.stop_reason;
}

Trials trials(const std::string& scene, const std::vector<std::string>& extra = {}) {
  Trials out;
  for (int seed = 1; seed <= kSmokeSeeds; ++seed) {
    // The default ZED-like rig (1280x720; at half resolution grass blades alias and stereo cannot
    // vouch for it), 8 fps, a 2 m -> 1 m descent at 0.5 m/s with a short hover: the downwash
    // region, in 27 frames (the suite must stay short; grass renders at ~0.7 s a pair on one core).
    std::vector<std::string> sets = {"runtime.deterministic=true",
                                     "sim.fps=8",
                                     "sim.trajectory.start_alt_m=2",
                                     "sim.trajectory.end_alt_m=1",
                                     "sim.trajectory.hover_start_s=0.3",
                                     "sim.trajectory.hover_end_s=0",
                                     "sim.scene.type=" + scene,
                                     "sim.seed=" + std::to_string(seed)};  // texture, placement, noise, IMU
    sets.insert(sets.end(), extra.begin(), extra.end());
    const auto run = lz::test::runPipeline(lz::test::graphFrom("{}", sets));
    lz::pipeline::TrialRules rules;
    out.fused.push_back(lz::pipeline::evaluateTrial(run.decisions, rules));
    rules.mode = TrialMode::StereoAlone;
    out.stereo.push_back(lz::pipeline::evaluateTrial(run.decisions, rules));
    rules.mode = TrialMode::MonoAlone;
    out.mono.push_back(lz::pipeline::evaluateTrial(run.decisions, rules));
    std::printf("[trial] %-11s seed %2d: fused %s | stereo alone %s | mono alone %s\n", scene.c_str(), seed,
                describe(out.fused.back()).c_str(), describe(out.stereo.back()).c_str(), describe(out.mono.back()).c_str());
  }
  std::printf("[trial] %s: landed fused %d, stereo alone %d, mono alone %d of %d\n", scene.c_str(), landed(out.fused),
              landed(out.stereo), landed(out.mono), kSmokeSeeds);
  return out;
}

TEST(Trials, FlatGroundLands) {
  const auto t = trials("flat");
  EXPECT_EQ(landed(t.fused), kSmokeSeeds);
}

TEST(Trials, ShortGrassLands) {
  const auto t = trials("grass");
  EXPECT_EQ(landed(t.fused), kSmokeSeeds);
}

TEST(Trials, FallenLeavesFusionBeatsTheMonocularCue) {
  // Leaves are safe ground (truth) that the downwash blows away: the paper's monocular cue stopped
  // on them (67% success over its 3 trials). Fused, the motion over ground stereo vouches for is held
  // until it clears (UNKNOWN, hold), then the footprint's own error lets it land.
  const auto t = trials("leaves");
  for (const auto& o : t.fused) {
    EXPECT_EQ(o.truth_safe_at_stop, 1);
    if (!o.landed) {
      EXPECT_TRUE(o.stop_reason.rfind("mono:", 0) == 0 || o.stop_reason.rfind("stereo:", 0) == 0) << o.stop_reason;
    }
  }
  const int fused = landed(t.fused), mono = landed(t.mono);
  std::printf("[trial] leaves: fused landed %d of %d (%.0f%%), the monocular cue alone %d (%.0f%%; the paper's: 67%%)\n",
              fused, kSmokeSeeds, 100.0 * fused / kSmokeSeeds, mono, 100.0 * mono / kSmokeSeeds);
  EXPECT_GT(fused * 3, kSmokeSeeds * 2) << "fusion must do better than the paper's 67%";
  EXPECT_GT(fused, mono) << "and better than the monocular cue alone on the same descents";
  for (const auto& o : t.fused) {
    if (o.landed) {
      EXPECT_GT(o.hold_frames, 0u) << "the leaves were moving: it held before landing";
    }
  }
}

TEST(Trials, TexturelessGroundNeverLands) {
  const auto t = trials("textureless", {"sim.scene.textureless_half_m=6"});
  EXPECT_EQ(landed(t.fused), 0);
  for (const auto& o : t.fused) EXPECT_NE(o.stop_reason.find("stereo:"), std::string::npos) << o.stop_reason;
}

void expectStopBefore(const std::vector<TrialOutcome>& t, double alt_m) {
  for (const auto& o : t) {
    EXPECT_FALSE(o.landed);
    EXPECT_EQ(o.stop_decision, lz::Decision::Abort) << o.stop_reason;
    EXPECT_GT(o.stop_altitude_m, alt_m) << o.stop_reason;
    EXPECT_EQ(o.truth_safe_at_stop, 0) << "the simulator says this surface is unsafe";
  }
}

TEST(Trials, WaterAbortsBeforeOneAndAHalfMetres) {
  const auto t = trials("water");
  expectStopBefore(t.fused, 1.5);
  // Stereo sees a flat textured plane here and would land; the monocular cue stops the descent,
  // after a hold that ends because the motion does not die out.
  EXPECT_EQ(landed(t.stereo), kSmokeSeeds);
  for (const auto& o : t.fused) {
    EXPECT_NE(o.stop_reason.find("mono: non-rigid"), std::string::npos) << o.stop_reason;
    EXPECT_NE(o.stop_reason.find("not clearing"), std::string::npos) << o.stop_reason;
  }
}

TEST(Trials, TreesAbortBeforeOneAndAHalfMetres) { expectStopBefore(trials("trees").fused, 1.5); }

}  // namespace
