// SimSource: rendered ahead or on demand, the same stream; on demand, a stop ends it early.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <vector>

#include "lz/capture/sim_source.hpp"

namespace {

using lz::capture::SimSource;
using lz::capture::SourceEvent;

lz::sim::SimConfig smallSim() {
  lz::sim::SimConfig c;
  c.scene.type = "box";
  c.rig.width = 320;
  c.rig.height = 192;
  c.rig.focal_px = 180;
  c.trajectory.start_alt_m = 2.0;
  c.trajectory.end_alt_m = 1.5;
  c.trajectory.hover_start_s = 0.2;
  c.trajectory.hover_end_s = 0.0;
  c.fps = 8.0;
  return c;
}

std::vector<SourceEvent> drain(SimSource& s) {
  std::vector<SourceEvent> out;
  for (SourceEvent ev; s.next(ev);) out.push_back(ev);
  return out;
}

TEST(SimSource, OnDemandGivesTheSameStreamAsRenderedAhead) {
  SimSource ahead(smallSim(), 6, true), lazy(smallSim(), 6, false);
  EXPECT_EQ(lazy.frameCount(), 6u);
  EXPECT_NE(lazy.describe().find("rendered on demand"), std::string::npos) << lazy.describe();
  const auto a = drain(ahead), b = drain(lazy);
  ASSERT_EQ(a.size(), b.size());
  int frames = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].kind, b[i].kind) << "event " << i;
    EXPECT_EQ(a[i].t_sensor_ns, b[i].t_sensor_ns) << "event " << i;
    if (a[i].kind != SourceEvent::Kind::Frame) continue;
    ++frames;
    ASSERT_TRUE(b[i].left && b[i].right);
    EXPECT_EQ(cv::norm(*a[i].left, *b[i].left, cv::NORM_INF), 0.0) << "event " << i;
    EXPECT_EQ(cv::norm(*a[i].right, *b[i].right, cv::NORM_INF), 0.0) << "event " << i;
    EXPECT_EQ(a[i].truth.footprint_safe, b[i].truth.footprint_safe);
    EXPECT_DOUBLE_EQ(a[i].truth.altitude_m, b[i].truth.altitude_m);
  }
  EXPECT_EQ(frames, 6);
}

TEST(SimSource, StopEndsTheStreamAndTheTruthAtTouchdownNeedsNoRendering) {
  SimSource lazy(smallSim(), 0, false);
  const size_t n = lazy.frameCount();
  ASSERT_GT(n, 4u);
  int frames = 0;
  SourceEvent ev;
  while (lazy.next(ev)) {
    if (ev.kind == SourceEvent::Kind::Frame && ++frames == 2) lazy.requestStop();
  }
  EXPECT_EQ(frames, 2);
  EXPECT_FALSE(lazy.next(ev)) << "stays stopped";
  // The last frame's truth, without rendering it, is the rendered frame's.
  const auto rendered = lazy.simulator().renderFrame(n - 1);
  const auto truth = lazy.simulator().frameTruth(n - 1);
  EXPECT_EQ(truth.footprint_safe, rendered.truth.footprint_safe);
  EXPECT_DOUBLE_EQ(truth.altitude_m, rendered.truth.altitude_m);
  EXPECT_DOUBLE_EQ(truth.max_slope_deg, rendered.truth.max_slope_deg);
  EXPECT_THROW(lazy.simulator().frameTruth(n), std::out_of_range);
}

}  // namespace
