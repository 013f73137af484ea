// Every injected fault gives ABORT or UNKNOWN with a reason naming it, on time, never
// LAND while it lasts; the pipeline recovers by itself (LAND again over the same flat ground) once
// the window is over, and the monitor counts the fault. Live mode (real arena, deadlines, pacing)
// on a small rig; the window is 1.0-1.8 s of sensor time in a 3.5 s hover over flat ground.
#include <gtest/gtest.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/pipeline/runner.hpp"
#include "pipeline/test_support.hpp"

namespace {

using lz::Decision;
using lz::pipeline::DecisionRecord;

constexpr double kFps = 20.0;
constexpr double kFrom = 1.0, kTo = 1.8;

struct FaultRun {
  std::vector<DecisionRecord> decisions;
  uint64_t injected_faults = 0, imu_nonfinite = 0, imu_not_increasing = 0, imu_time_jumps = 0, imu_clock_resets = 0,
           pair_skew = 0, pair_size = 0, clock_backwards = 0, bad_frames = 0, stage_errors = 0, deadline_aborts = 0;
  double deadline_ms = 0;
};

FaultRun runWith(const std::vector<std::string>& faults) {
  std::vector<std::string> sets = {"sim.rig.width=320", "sim.rig.height=240", "sim.rig.focal_px=175",
                                   "matcher.num_disparities=32", "matcher.block_size=9", "runtime.stats_period_ms=0",
                                   "sim.scene.type=flat", "sim.fps=20", "source.max_frames=70",
                                   // hover at 3 m the whole time: the same ground before, in and after the window
                                   "sim.trajectory.start_alt_m=3", "sim.trajectory.end_alt_m=3",
                                   "sim.trajectory.hover_start_s=4",
                                   "faults.from_s=" + std::to_string(kFrom), "faults.to_s=" + std::to_string(kTo)};
  sets.insert(sets.end(), faults.begin(), faults.end());
  const auto cfg = lz::test::graphFrom("{}", sets);
  FaultRun r;
  r.deadline_ms = cfg.runtime.decision_deadline_ms;
  lz::pipeline::PipelineRunner runner(cfg);
  auto src = lz::pipeline::makeSource(cfg);
  runner.run(*src, [&](const DecisionRecord& d) { r.decisions.push_back(d); }, nullptr);
  const auto& m = runner.monitor();
  r.injected_faults = m.injected_faults;
  r.imu_nonfinite = m.imu_nonfinite;
  r.imu_not_increasing = m.imu_not_increasing;
  r.imu_time_jumps = m.imu_time_jumps;
  r.imu_clock_resets = m.imu_clock_resets;
  r.pair_skew = m.pair_skew_rejects;
  r.pair_size = m.pair_size_rejects;
  r.clock_backwards = m.clock_backwards;
  r.bad_frames = m.bad_frames;
  r.deadline_aborts = m.deadline_aborts;
  for (int i = 0; i < static_cast<int>(lz::pipeline::Stage::kCount); ++i) {
    r.stage_errors += m.errors(static_cast<lz::pipeline::Stage>(i));
  }
  return r;
}

/// Seconds since the first frame's capture: the paced stream's clock (a skipped frame has no seq,
/// so seq / fps would not do; a fault's ABORT carries its emit time).
double frameTimeS(const DecisionRecord& d, int64_t t0_ns) { return 1e-9 * static_cast<double>(d.t_ns - t0_ns); }

/// The checks every fault shares. `reason` must appear in the decisions of the window.
void expectFaultHandled(const FaultRun& r, const std::string& reason, size_t min_in_window = 4) {
  ASSERT_FALSE(r.decisions.empty());
  int64_t t0_ns = 0;
  for (const auto& d : r.decisions) {
    if (d.seq == 0) t0_ns = d.t_ns;
  }
  ASSERT_NE(t0_ns, 0) << "frame 0 was decided";
  const double window_end_s = kTo;
  bool land_before = false, named = false, land_after = false;
  size_t in_window = 0;
  for (const auto& d : r.decisions) {
    const std::string line = lz::pipeline::toJsonLine(d);
    // On time: a frame's decision never comes later than its deadline. A result is emitted before
    // it or dropped; a deadline ABORT waits for the watchdog's wake-up, whose margin is the
    // scheduler's on a loaded machine under a sanitizer.
    if (d.seq >= 0) {
      const bool deadline_abort = d.reason.rfind("deadline", 0) == 0;
      EXPECT_LE(d.latency_ms, r.deadline_ms + (deadline_abort ? 100.0 : 30.0)) << line;
    }
    const double t = frameTimeS(d, t0_ns);
    const bool in = t >= kFrom + 0.1 && t < window_end_s;
    if (d.seq >= 0 && t < kFrom - 0.1) land_before |= d.decision == Decision::Land;
    if (in) {
      ++in_window;
      EXPECT_NE(d.decision, Decision::Land) << "LAND while the fault lasts: " << line;
    }
    if (in && d.decision != Decision::Land && d.reason.find(reason) != std::string::npos) named = true;
    if (d.seq >= 0 && t > window_end_s + 0.8) land_after |= d.decision == Decision::Land;
  }
  EXPECT_TRUE(land_before) << "the flat ground must land before the fault (the test's premise)";
  EXPECT_GE(in_window, min_in_window);
  EXPECT_TRUE(named) << "no decision in the window names the fault ('" << reason << "')";
  EXPECT_TRUE(land_after) << "no recovery: no LAND after the fault cleared";
  if (::testing::Test::HasFailure()) {
    // The timeline around the window, so that a failure on a CI machine can be read afterwards.
    std::string timeline;
    for (const auto& d : r.decisions) {
      const double t = frameTimeS(d, t0_ns);
      if (t >= kFrom - 0.3 && t <= window_end_s + 1.0) {
        timeline += "  t=" + std::to_string(t) + " " + lz::pipeline::toJsonLine(d) + "\n";
      }
    }
    std::cerr << "decisions from " << kFrom - 0.3 << " s to " << window_end_s + 1.0 << " s:\n" << timeline;
  }
}

TEST(Faults, ExceptionInTheMatchNodeIsCaughtCountedAndUnknown) {
  const auto r = runWith({"faults.stage=match"});
  expectFaultHandled(r, "injected fault");
  EXPECT_GT(r.injected_faults, 0u);  // how many frames reach the node in the window is the machine's
  EXPECT_EQ(r.stage_errors, r.injected_faults) << "every exception counted at its node";
}

TEST(Faults, ExceptionInTheHomographyNodeIsCaughtAndUnknown) {
  const auto r = runWith({"faults.stage=homography"});
  expectFaultHandled(r, "homography: injected fault");
  EXPECT_GT(r.injected_faults, 0u);
}

TEST(Faults, ExceptionInRectifyIsCaughtAndUnknown) {
  const auto r = runWith({"faults.stage=rectify"});
  expectFaultHandled(r, "rectify: injected fault");
}

TEST(Faults, StalledMatchNodeGivesDeadlineAbortsNamingIt) {
  // 250 ms a frame against the 150 ms deadline; frames that arrive meanwhile are superseded.
  const auto r = runWith({"faults.stage=match", "faults.stage_fault=stall", "faults.stall_ms=250"});
  expectFaultHandled(r, "deadline (match", 2);
  EXPECT_GT(r.deadline_aborts, 0u);
}

TEST(Faults, ImuStreamThatStopsIsUnknownNoAttitude) {
  const auto r = runWith({"faults.imu=stop"});
  expectFaultHandled(r, "no IMU sample for");
}

TEST(Faults, ImuTimeJumpIsUnknownAndTheClockResetRecovers) {
  const auto r = runWith({"faults.imu=jump", "faults.imu_jump_s=2"});
  // The frames in the window fall between the last sample on time and the first one 2 s ahead.
  expectFaultHandled(r, "ms gap in the IMU stream at the frame's time");
  EXPECT_GT(r.imu_time_jumps, 0u);
  EXPECT_GT(r.imu_clock_resets, 0u) << "back on time after the window: the attitude restarts";
}

TEST(Faults, RepeatedImuTimestampsAreRejectedAndUnknown) {
  const auto r = runWith({"faults.imu=repeat"});
  expectFaultHandled(r, "IMU timestamps not increasing");
  EXPECT_GT(r.imu_not_increasing, 10u);
}

TEST(Faults, NanImuSamplesAreRejectedAndUnknown) {
  const auto r = runWith({"faults.imu=nan"});
  expectFaultHandled(r, "not finite");
  EXPECT_GT(r.imu_nonfinite, 10u);
}

TEST(Faults, InfImuSamplesAreRejectedAndUnknown) {
  const auto r = runWith({"faults.imu=inf"});
  expectFaultHandled(r, "not finite");
  EXPECT_GT(r.imu_nonfinite, 10u);
}

TEST(Faults, MismatchedImageSizesAreBadFramesAndAbort) {
  const auto r = runWith({"faults.frame=size_mismatch"});
  expectFaultHandled(r, "bad frame: left 320x240, right 320x224");
  EXPECT_GT(r.pair_size, 3u);
  EXPECT_EQ(r.bad_frames, r.pair_size);
}

TEST(Faults, MismatchedPairTimesAreBadFramesAndAbort) {
  const auto r = runWith({"faults.frame=time_mismatch", "faults.time_mismatch_ms=40"});
  expectFaultHandled(r, "left and right 40.0 ms apart");
  EXPECT_GT(r.pair_skew, 3u);
}

TEST(Faults, ClockGoingBackwardsAbortsOnceAndRecovers) {
  // At 1.0 s the clock steps back 1 s, once; the stream goes on from there.
  const auto r = runWith({"faults.frame=clock_backwards", "faults.clock_backwards_s=1"});
  bool named = false, land_after = false;
  size_t abort_at = 0;
  for (size_t i = 0; i < r.decisions.size(); ++i) {
    const auto& d = r.decisions[i];
    if (d.reason.find("clock: frame sensor time went backwards by 0.9") != std::string::npos) {
      EXPECT_EQ(d.decision, Decision::Abort) << lz::pipeline::toJsonLine(d);
      if (!named) abort_at = i;
      named = true;
    }
    if (named && i > abort_at + 20 && d.decision == Decision::Land) land_after = true;
  }
  EXPECT_TRUE(named);
  EXPECT_EQ(r.clock_backwards, 1u);
  EXPECT_GT(r.imu_clock_resets, 0u) << "the IMU's clock went back with it: the attitude restarts";
  EXPECT_TRUE(land_after) << "no recovery after the clock step";
}

TEST(Faults, NodeExceptionsAreLoggedAtMostOnceASecondPerNode) {
  lz::pipeline::LatencyMonitor mon;
  std::vector<std::string> lines;
  mon.setLog([&](const std::string& m) { lines.push_back(m); });
  for (int i = 0; i < 100; ++i) mon.error(lz::pipeline::Stage::Match, "boom " + std::to_string(i));
  mon.error(lz::pipeline::Stage::Homography, "bang");
  EXPECT_EQ(mon.errors(lz::pipeline::Stage::Match), 100u) << "every one is counted";
  ASSERT_EQ(lines.size(), 2u) << "one line per node within the second";
  EXPECT_EQ(lines[0], "match failed: boom 0");
  EXPECT_EQ(lines[1], "homography failed: bang");
}

TEST(Faults, ConfigKeysAreCheckedAndNamed) {
  EXPECT_FALSE(lz::test::graphFrom("{}").faults.active()) << "no fault by default";
  try {
    lz::test::graphFrom("faults:\n  imu: sideways\n");
    FAIL() << "an unknown fault must be refused";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "faults.imu");
  }
  try {
    lz::test::graphFrom("faults:\n  stage: match\n  from_s: 2\n  to_s: 1\n");
    FAIL() << "an empty window must be refused";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "faults.to_s");
  }
}

}  // namespace
