// Acceptance: simulated descents through the real graph (deterministic mode) decide the right way,
// and the stereo height agrees with ground truth.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace {

using lz::Decision;

struct Tally {
  size_t frames = 0, land = 0, abort = 0, unknown = 0;
  std::string first_bad;
};

// Decisions after the warm-up (the first second).
Tally tally(const lz::test::Run& run, double fps, Decision bad) {
  Tally t;
  for (const auto& d : run.decisions) {
    if (d.seq < static_cast<int64_t>(fps)) continue;
    ++t.frames;
    t.land += d.decision == Decision::Land;
    t.abort += d.decision == Decision::Abort;
    t.unknown += d.decision == Decision::Unknown;
    if (d.decision == bad && t.first_bad.empty()) {
      t.first_bad = lz::pipeline::toJsonLine(d);
    }
  }
  return t;
}

lz::pipeline::GraphConfig descent(const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"runtime.deterministic=true", "sim.fps=8"};
  all.insert(all.end(), sets.begin(), sets.end());
  return lz::test::graphFrom("{}", all);
}

void expectLand(const std::vector<std::string>& sets) {
  const auto cfg = descent(sets);
  const auto run = lz::test::runPipeline(cfg);
  const Tally t = tally(run, cfg.sim.fps, Decision::Abort);
  ASSERT_GT(t.frames, 50u);
  const double land = static_cast<double>(t.land) / static_cast<double>(t.frames);
  std::printf("LAND on %.1f%% of %zu frames (ABORT %zu, UNKNOWN %zu)\n", 100 * land, t.frames, t.abort, t.unknown);
  EXPECT_GE(land, 0.95) << "first non-LAND: " << t.first_bad;
  for (const auto& d : run.decisions) {
    ASSERT_EQ(d.truth.footprint_safe, 1) << "the simulator says this scene is safe";
  }
}

/// ABORT on every frame once the camera has come down fusion.resolving_max_descent from the top:
/// above that, a slope read within the depth noise may be UNKNOWN (resolving), never LAND.
void expectAbortEveryFrame(const std::vector<std::string>& sets) {
  const auto cfg = descent(sets);
  const auto run = lz::test::runPipeline(cfg);
  const Tally t = tally(run, cfg.sim.fps, Decision::Land);
  ASSERT_GT(t.frames, 50u);
  std::printf("ABORT on %zu of %zu frames (LAND %zu, UNKNOWN %zu)\n", t.abort, t.frames, t.land, t.unknown);
  EXPECT_EQ(t.land, 0u) << "first LAND: " << t.first_bad;
  // 0.05 m for the stereo height's own error where the run began.
  const double resolved_below_m = (1.0 - cfg.fusion.resolving_max_descent) * cfg.sim.trajectory.start_alt_m - 0.05;
  size_t low = 0;
  for (const auto& d : run.decisions) {
    if (d.seq < static_cast<int64_t>(cfg.sim.fps)) continue;
    if (d.decision == Decision::Unknown) {
      EXPECT_TRUE(d.resolving) << "only a resolving UNKNOWN: " << lz::pipeline::toJsonLine(d);
    }
    if (d.truth.altitude_m < resolved_below_m) {
      ++low;
      EXPECT_EQ(d.decision, Decision::Abort) << "below " << resolved_below_m << " m: " << lz::pipeline::toJsonLine(d);
    }
  }
  EXPECT_GT(low, t.frames * 3 / 4) << "most of the descent is below that";
  for (const auto& d : run.decisions) {
    ASSERT_EQ(d.truth.footprint_safe, 0) << "the simulator says this scene is unsafe";
    EXPECT_NE(d.decision, Decision::Land) << "not even during warm-up: " << lz::pipeline::toJsonLine(d);
  }
}

TEST(Descent, FlatGroundLands) { expectLand({"sim.scene.type=flat", "sim.scene.slope_deg=0"}); }
TEST(Descent, ThreeDegreeGroundLands) { expectLand({"sim.scene.type=flat", "sim.scene.slope_deg=3"}); }
TEST(Descent, TwentyDegreeSlopeAborts) { expectAbortEveryFrame({"sim.scene.type=slope", "sim.scene.slope_deg=20"}); }
TEST(Descent, StepsAbort) { expectAbortEveryFrame({"sim.scene.type=steps"}); }
TEST(Descent, BoxUnderTheDroneAborts) { expectAbortEveryFrame({"sim.scene.type=box"}); }

TEST(Descent, TexturelessPatchNeverLands) {
  const auto cfg = descent({"sim.scene.type=textureless"});
  const auto run = lz::test::runPipeline(cfg);
  ASSERT_GT(run.decisions.size(), 50u);
  size_t unknown = 0;
  for (const auto& d : run.decisions) {
    EXPECT_NE(d.decision, Decision::Land) << lz::pipeline::toJsonLine(d);
    unknown += d.decision == Decision::Unknown;
  }
  std::printf("UNKNOWN on %zu of %zu frames\n", unknown, run.decisions.size());
  EXPECT_GT(unknown, run.decisions.size() / 2) << "textureless ground should read as 'cannot see', not danger";
}

TEST(Descent, StereoHeightAtThreeMetresWithinTwoPercent) {
  const auto cfg = descent({"sim.trajectory.start_alt_m=3", "sim.trajectory.end_alt_m=3", "sim.trajectory.hover_start_s=3",
                            "sim.trajectory.hover_end_s=0"});
  const auto run = lz::test::runPipeline(cfg);
  ASSERT_GT(run.decisions.size(), 10u);
  double worst = 0;
  for (const auto& d : run.decisions) {
    ASSERT_TRUE(std::isfinite(d.height_m)) << lz::pipeline::toJsonLine(d);
    ASSERT_TRUE(std::isfinite(d.truth.altitude_m));
    const double err = std::abs(d.height_m - d.truth.altitude_m) / d.truth.altitude_m;
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.02) << lz::pipeline::toJsonLine(d);
  }
  std::printf("worst footprint height error at 3 m: %.3f%%\n", 100 * worst);
}

}  // namespace
