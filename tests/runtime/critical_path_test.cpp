// The per-frame critical path from a deterministic pass's trace: the longer branch counts, missing
// stages count 0, frames without a decision are left out, and the cues drop their branch.
#include <gtest/gtest.h>

#include <vector>

#include "lz/pipeline/critical_path.hpp"
#include "lz/pipeline/latency_monitor.hpp"

namespace {

using lz::pipeline::criticalPathPerFrameMs;
using lz::pipeline::Stage;
using lz::pipeline::TraceRecorder;

TraceRecorder::Slice slice(Stage s, int64_t seq, double ms) {
  return {static_cast<int>(s), 0, static_cast<int64_t>(ms * 1e6), seq, -1};
}

TEST(CriticalPath, EachFrameTakesItsLongerBranch) {
  std::vector<TraceRecorder::Slice> t;
  // seq 0: stereo 2 + 3 + 1 = 6 beats mono 4.
  for (auto [s, ms] : {std::pair{Stage::Rectify, 1.0}, {Stage::Match, 2.0}, {Stage::Cloud, 3.0}, {Stage::Grid, 1.0},
                       {Stage::Homography, 4.0}, {Stage::Decide, 0.5}, {Stage::Sink, 0.25}}) {
    t.push_back(slice(s, 0, ms));
  }
  // seq 1 (slices out of order, one of another frame between): mono 9 beats stereo 5; no grid slice.
  t.push_back(slice(Stage::Homography, 1, 9.0));
  t.push_back(slice(Stage::Rectify, 2, 100.0));  // seq 2 never decided: left out
  t.push_back(slice(Stage::Match, 1, 5.0));
  t.push_back(slice(Stage::Rectify, 1, 2.0));
  t.push_back(slice(Stage::Decide, 1, 1.0));
  t.push_back(slice(Stage::Imu, -1, 50.0));  // no frame
  // seq 3: two match slices are summed.
  t.push_back(slice(Stage::Match, 3, 2.0));
  t.push_back(slice(Stage::Match, 3, 3.0));
  t.push_back(slice(Stage::Decide, 3, 0.0));

  const auto both = criticalPathPerFrameMs(t, true, true);
  ASSERT_EQ(both.size(), 3u);
  EXPECT_NEAR(both[0], 1.0 + 6.0 + 0.5 + 0.25, 1e-9);
  EXPECT_NEAR(both[1], 2.0 + 9.0 + 1.0, 1e-9);
  EXPECT_NEAR(both[2], 5.0, 1e-9);

  const auto stereo = criticalPathPerFrameMs(t, true, false);
  ASSERT_EQ(stereo.size(), 3u);
  EXPECT_NEAR(stereo[1], 2.0 + 5.0 + 1.0, 1e-9);
  const auto mono = criticalPathPerFrameMs(t, false, true);
  ASSERT_EQ(mono.size(), 3u);
  EXPECT_NEAR(mono[0], 1.0 + 4.0 + 0.5 + 0.25, 1e-9);
  EXPECT_NEAR(mono[2], 0.0, 1e-9);
  EXPECT_TRUE(criticalPathPerFrameMs({}, true, true).empty());
}

TEST(CriticalPath, OfStageTimesNamesItsBranches) {
  lz::pipeline::StageMs ms{};
  ms[static_cast<size_t>(Stage::Rectify)] = 1.0;
  ms[static_cast<size_t>(Stage::Match)] = 2.0;
  ms[static_cast<size_t>(Stage::Cloud)] = 0.5;
  ms[static_cast<size_t>(Stage::Homography)] = 3.0;
  ms[static_cast<size_t>(Stage::Sink)] = 0.25;
  ms[static_cast<size_t>(Stage::Imu)] = 100.0;  // not on the path
  const auto both = lz::pipeline::criticalPath(ms, true, true);
  EXPECT_DOUBLE_EQ(both.stereo_ms, 2.5);
  EXPECT_DOUBLE_EQ(both.mono_ms, 3.0);
  EXPECT_DOUBLE_EQ(both.total_ms, 1.0 + 3.0 + 0.25);
  const auto stereo = lz::pipeline::criticalPath(ms, true, false);
  EXPECT_DOUBLE_EQ(stereo.mono_ms, 0.0);
  EXPECT_DOUBLE_EQ(stereo.total_ms, 1.0 + 2.5 + 0.25);
}

}  // namespace
