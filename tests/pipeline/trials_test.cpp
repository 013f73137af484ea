// Issue 4 acceptance: landing trials as in the paper (descend, stop at the first danger) over ten
// seeds per surface, fused cues, through the real graph (deterministic mode, a small rig for speed).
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
    std::vector<std::string> sets = {"runtime.deterministic=true",
                                     "sim.fps=10",
                                     "sim.rig.width=640",
                                     "sim.rig.height=360",
                                     "sim.rig.focal_px=350",
                                     "matcher.num_disparities=64",
                                     "matcher.block_size=11",
                                     "sim.trajectory.start_alt_m=4",
                                     "sim.trajectory.end_alt_m=1",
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
