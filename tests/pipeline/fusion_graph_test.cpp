// The fused graph: fusion.cues picks the branches, the join pairs results by frame seq, and the
// reasons name the cue that decided. Simulated descents in deterministic mode.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lz/core/error.hpp"
#include "test_support.hpp"

namespace {

using lz::Decision;
using lz::pipeline::Stage;

struct Outcome {
  lz::test::Run run;
  uint64_t homography_runs = 0, match_runs = 0;
};

Outcome descend(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"runtime.deterministic=true", "sim.fps=8", "source.max_frames=24",
                                   "sim.scene.type=flat", "sim.scene.slope_deg=0"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  const auto cfg = lz::test::graphFrom("{}", sets);
  auto src = lz::pipeline::makeSource(cfg);
  Outcome o;
  lz::pipeline::PipelineRunner runner(cfg);
  o.run.result = runner.run(*src, [&](const lz::pipeline::DecisionRecord& d) { o.run.decisions.push_back(d); }, nullptr);
  o.homography_runs = runner.monitor().stage(Stage::Homography).count;
  o.match_runs = runner.monitor().stage(Stage::Match).count;
  return o;
}

size_t count(const lz::test::Run& r, Decision d) {
  size_t n = 0;
  for (const auto& x : r.decisions) n += x.decision == d;
  return n;
}

TEST(FusionGraph, BothCuesJoinBySeqAndLandOnFlatGround) {
  const Outcome o = descend({"fusion.cues=both"});
  ASSERT_EQ(o.run.decisions.size(), 24u);
  EXPECT_EQ(o.homography_runs, 24u);
  EXPECT_EQ(o.match_runs, 24u);
  // One decision per frame, in order, each carrying both cues' figures.
  for (size_t i = 0; i < o.run.decisions.size(); ++i) {
    const auto& d = o.run.decisions[i];
    EXPECT_EQ(d.seq, static_cast<int64_t>(i));
    EXPECT_TRUE(std::isfinite(d.slope_deg)) << lz::pipeline::toJsonLine(d);
    if (i > 0) {
      EXPECT_TRUE(std::isfinite(d.homography_error_px)) << lz::pipeline::toJsonLine(d);
    }
  }
  // The first frame has no previous one; then the mono cue warms up (3 valid frames) and vouches.
  EXPECT_EQ(o.run.decisions[0].decision, Decision::Unknown);
  EXPECT_EQ(o.run.decisions[0].reason, "mono: first frame");
  EXPECT_NE(o.run.decisions[1].reason.find("mono: warming up"), std::string::npos) << o.run.decisions[1].reason;
  for (size_t i = 3; i < o.run.decisions.size(); ++i) {
    const auto& d = o.run.decisions[i];
    EXPECT_EQ(d.decision, Decision::Land) << lz::pipeline::toJsonLine(d);
    EXPECT_EQ(d.reason, "stereo+mono: ok");
    EXPECT_LT(d.homography_error_px, 0.3) << "rigid flat ground fits one homography";
    EXPECT_GT(d.tracked_fraction, 0.9);
    // From the second frame on the homography node knows the footprint (the previous frame's height).
    EXPECT_TRUE(std::isfinite(d.homography_error_footprint_px)) << lz::pipeline::toJsonLine(d);
    EXPECT_LT(d.homography_error_footprint_px, 0.3);
    EXPECT_FALSE(d.hold);
  }
}

TEST(FusionGraph, EitherCueAloneReproducesThePapersSeparateTests) {
  const Outcome st = descend({"fusion.cues=stereo"});
  EXPECT_EQ(st.homography_runs, 0u) << "the mono branch is not built";
  EXPECT_GE(count(st.run, Decision::Land), 20u);
  for (const auto& d : st.run.decisions) {
    EXPECT_EQ(d.reason.rfind("stereo", 0), 0u) << d.reason;
    EXPECT_FALSE(std::isfinite(d.homography_error_px));
  }
  const Outcome mo = descend({"fusion.cues=mono"});
  EXPECT_EQ(mo.match_runs, 0u) << "the stereo branch is not built";
  EXPECT_EQ(mo.homography_runs, 24u);
  EXPECT_GE(count(mo.run, Decision::Land), 20u);
  for (const auto& d : mo.run.decisions) {
    EXPECT_EQ(d.reason.rfind("mono", 0), 0u) << d.reason;
    EXPECT_FALSE(std::isfinite(d.slope_deg));
  }
}

TEST(FusionGraph, TheRulesComeFromTheGraphFile) {
  // A homography-error limit below what rigid ground gives: the mono cue now vetoes every frame it
  // measures, and names itself; stereo alone would land.
  const Outcome o = descend({"fusion.cues=both", "fusion.mono_max_error_px=0.001", "fusion.nonrigid_hold_s=0"});
  size_t vetoes = 0;
  for (size_t i = 1; i < o.run.decisions.size(); ++i) {
    const auto& d = o.run.decisions[i];
    EXPECT_NE(d.decision, Decision::Land) << lz::pipeline::toJsonLine(d);
    vetoes += d.decision == Decision::Abort && d.reason.rfind("mono: non-rigid surface", 0) == 0;
  }
  EXPECT_EQ(vetoes, o.run.decisions.size() - 1);
  // With the hold (the default): the ground is level and rigid to stereo, so the "non-rigid" frames
  // are held (UNKNOWN, hold set), and since the error never falls the hold ends in ABORT after
  // nonrigid_clearing_s (0.5 s here: 4 frames at 8 fps), naming why.
  const Outcome h = descend({"fusion.mono_max_error_px=0.001", "fusion.nonrigid_clearing_s=0.5"});
  size_t held = 0, first_abort = 0;
  for (size_t i = 1; i < h.run.decisions.size(); ++i) {
    const auto& d = h.run.decisions[i];
    EXPECT_NE(d.decision, Decision::Land) << lz::pipeline::toJsonLine(d);
    if (d.hold) {
      ++held;
      EXPECT_EQ(d.decision, Decision::Unknown);
      EXPECT_NE(d.reason.find("holding"), std::string::npos) << d.reason;
    } else if (d.decision == Decision::Abort && first_abort == 0) {
      first_abort = i;
      EXPECT_NE(d.reason.find("not clearing"), std::string::npos) << d.reason;
    }
  }
  EXPECT_GE(held, 3u);
  EXPECT_GE(first_abort, 4u);
  EXPECT_LE(first_abort, 8u) << "the hold is bounded by the clearing test";
  // A longer warm-up keeps the mono cue from vouching for longer.
  const Outcome w = descend({"fusion.mono_warmup_frames=10"});
  EXPECT_EQ(w.run.decisions[9].decision, Decision::Unknown);
  EXPECT_EQ(w.run.decisions[11].decision, Decision::Land);
}

TEST(FusionGraph, TexturelessGroundIsUnknownFromBothCues) {
  const Outcome o = descend({"sim.scene.type=textureless", "sim.trajectory.start_alt_m=3", "sim.scene.textureless_half_m=4"});
  size_t both_named = 0;
  for (const auto& d : o.run.decisions) {
    EXPECT_NE(d.decision, Decision::Land) << lz::pipeline::toJsonLine(d);
    both_named += d.reason.find("stereo:") != std::string::npos && d.reason.find("mono: too little texture") != std::string::npos;
  }
  EXPECT_GT(both_named, o.run.decisions.size() / 2) << "both cues say they cannot see";
}

TEST(FusionGraph, BadFusionKeysNameTheKey) {
  try {
    lz::test::graphFrom("fusion: {cues: lidar}");
    FAIL();
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "fusion.cues");
    EXPECT_EQ(e.file(), "test.yaml");
  }
  try {
    lz::test::graphFrom("mono: {grid_step_px: 1}");
    FAIL();
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "mono.grid_step_px");
  }
  try {
    lz::test::graphFrom("fusion: {mono_max_error: 1}");
    FAIL();
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mono_max_error"), std::string::npos) << e.what();
  }
}

}  // namespace
