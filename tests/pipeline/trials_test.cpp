// Issue 4 acceptance: landing trials as in the paper (descend, stop at the first danger) over ten
// seeds per surface, fused cues, through the real graph (deterministic mode).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "lz/pipeline/trial.hpp"
#include "test_support.hpp"

namespace {

using lz::pipeline::TrialOutcome;

constexpr int kSeeds = 10;

std::vector<TrialOutcome> trials(const std::string& scene, const std::vector<std::string>& extra = {}) {
  std::vector<TrialOutcome> out;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    // The default ZED-like rig (1280x720; at half resolution grass blades alias and stereo cannot
    // vouch for it), 10 fps, a 2 m -> 1 m descent at 0.5 m/s with a short hover: the downwash
    // region, in about 30 frames (the suite must stay short; grass renders at ~0.65 s a pair).
    std::vector<std::string> sets = {"runtime.deterministic=true",
                                     "sim.fps=10",
                                     "sim.trajectory.start_alt_m=2",
                                     "sim.trajectory.end_alt_m=1",
                                     "sim.trajectory.hover_start_s=0.3",
                                     "sim.trajectory.hover_end_s=0",
                                     "sim.scene.type=" + scene,
                                     "sim.seed=" + std::to_string(seed)};  // texture, placement, noise, IMU
    sets.insert(sets.end(), extra.begin(), extra.end());
    const auto run = lz::test::runPipeline(lz::test::graphFrom("{}", sets));
    out.push_back(lz::pipeline::evaluateTrial(run.decisions));
    const TrialOutcome& o = out.back();
    std::printf("[trial] %-11s seed %2d: %s%s\n", scene.c_str(), seed,
                o.landed ? "LAND" : lz::toString(o.stop_decision),
                o.landed ? "" : (" at " + std::to_string(o.stop_altitude_m).substr(0, 4) + " m: " + o.stop_reason).c_str());
  }
  return out;
}

int landed(const std::vector<TrialOutcome>& t) {
  int n = 0;
  for (const auto& o : t) n += o.landed;
  return n;
}

TEST(Trials, FlatGroundLands) {
  const auto t = trials("flat");
  EXPECT_GE(landed(t), 10) << "at least 95% of 10 trials";
}

TEST(Trials, ShortGrassLands) {
  const auto t = trials("grass");
  EXPECT_GE(landed(t), 10) << "at least 95% of 10 trials";
}

TEST(Trials, FallenLeavesRateIsReported) {
  // Leaves are safe ground (truth) that downwash blows away: the paper's monocular cue stopped on
  // them (67% success). Reported, and the descent must never stop for a reason other than a cue.
  const auto t = trials("leaves");
  int ok = 0;
  for (const auto& o : t) {
    ok += o.landed;
    EXPECT_EQ(o.truth_safe_at_stop, 1);
    if (!o.landed) {
      EXPECT_TRUE(o.stop_reason.rfind("mono:", 0) == 0 || o.stop_reason.rfind("stereo:", 0) == 0) << o.stop_reason;
    }
  }
  std::printf("[trial] leaves: %d of %d trials landed (%.0f%%; the paper's mono cue: 67%%)\n", ok, kSeeds,
              100.0 * ok / kSeeds);
}

TEST(Trials, TexturelessGroundNeverLands) {
  const auto t = trials("textureless", {"sim.scene.textureless_half_m=6"});
  EXPECT_EQ(landed(t), 0);
  for (const auto& o : t) EXPECT_NE(o.stop_reason.find("stereo:"), std::string::npos) << o.stop_reason;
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
  expectStopBefore(t, 1.5);
  // Stereo sees flat ground here; it is the monocular cue that stops the descent.
  for (const auto& o : t) EXPECT_NE(o.stop_reason.find("mono: non-rigid"), std::string::npos) << o.stop_reason;
}

TEST(Trials, TreesAbortBeforeOneAndAHalfMetres) { expectStopBefore(trials("trees"), 1.5); }

}  // namespace
