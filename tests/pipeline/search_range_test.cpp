// The stereo cue knows the disparity range it searched: a descent that goes below what a fixed range
// can see (ground nearer than f*B / (min_disparity + num_disparities)) gives UNKNOWN naming the range,
// never a slope or roughness read off clamped disparities (ABORT) and never LAND.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/terrain/footprint.hpp"
#include "test_support.hpp"

namespace {

using lz::Decision;

// 64 disparities at f = 700 px, B = 0.12 m reach down to 84 / 64 = 1.31 m. The descent ends well
// below that, at 0.9 m (d = 93), slowly enough for many frames on each side.
std::vector<std::string> belowTheRange(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"runtime.deterministic=true", "sim.fps=10", "sim.scene.type=flat",
                                   "sim.scene.slope_deg=0",      "matcher.num_disparities=64",
                                   "sim.trajectory.start_alt_m=2.2", "sim.trajectory.end_alt_m=0.9",
                                   "sim.trajectory.descent_mps=0.25"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sets;
}

void expectUnknownBelowTheRange(const std::vector<std::string>& extra) {
  const auto cfg = lz::test::graphFrom("{}", belowTheRange(extra));
  const auto run = lz::test::runPipeline(cfg);
  const double fb = 700.0 * 0.12;
  const double range_end_m = fb / 64.0;  // 1.31 m
  size_t below = 0, below_range_reason = 0, above = 0, above_land = 0;
  for (const auto& d : run.decisions) {
    const double h = d.truth.altitude_m;
    ASSERT_TRUE(std::isfinite(h));
    ASSERT_EQ(d.truth.footprint_safe, 1) << "flat ground: the simulator says safe";
    if (d.seq < static_cast<int64_t>(cfg.sim.fps)) continue;  // the cues' warm-up
    // Flat, level, textured ground: any ABORT is an artefact.
    EXPECT_NE(d.decision, Decision::Abort) << lz::pipeline::toJsonLine(d);
    if (h < range_end_m) {
      EXPECT_NE(d.decision, Decision::Land) << lz::pipeline::toJsonLine(d);
    }
    // Below 1.25 m the whole footprint (3 deg of sway: +-2.5 px) is past the range's end.
    if (h < 1.25) {
      ++below;
      EXPECT_EQ(d.decision, Decision::Unknown) << lz::pipeline::toJsonLine(d);
      if (d.reason.find("ground nearer than the disparity range (needs d > 64") != std::string::npos) {
        ++below_range_reason;
      } else {
        ADD_FAILURE() << "the reason must name the range: " << lz::pipeline::toJsonLine(d);
      }
    }
    if (h > 1.6) {
      ++above;
      above_land += d.decision == Decision::Land;
    }
  }
  std::printf("below 1.25 m: %zu frames, %zu UNKNOWN naming the range; above 1.6 m: %zu of %zu LAND\n", below,
              below_range_reason, above_land, above);
  ASSERT_GT(below, 10u);
  ASSERT_GT(above, 10u);
  // Not vacuous: inside the range the same graph lands.
  EXPECT_GE(static_cast<double>(above_land), 0.9 * static_cast<double>(above));
}

TEST(SearchRangeDescent, FixedRangeBelowItIsUnknownNamingTheRange) { expectUnknownBelowTheRange({}); }

TEST(SearchRangeDescent, RegionPassesBelowTheRangeAreUnknownNamingTheRange) {
  // The footprint region fine, scaled once the box is wide, and the coarse pass alone close to the
  // ground: each pass records its own range, in full-resolution pixels.
  expectUnknownBelowTheRange({"matcher.region=true", "matcher.region_max_box_px=180",
                              "matcher.region_close_min_box_px=180"});
}

// The built-in graph's sliding window (96 disparities from f*B/(2h) in a range of 160) over the
// same flat ground down to 0.6 m (d = 140, far past a fixed 96's 0.88 m): every frame after the
// warm-up LAND, none naming the range. The same graph with the window as wide as a fixed 96 names
// the range below 0.85 m: the window, not the ground, made the difference.
TEST(SearchRangeDescent, TheSlidingWindowSeesBelowWhereAFixedRangeOfItsWidthEnds) {
  const std::vector<std::string> sets = {"runtime.deterministic=true",     "sim.fps=10",
                                         "sim.trajectory.start_alt_m=1.6", "sim.trajectory.end_alt_m=0.6",
                                         "sim.trajectory.descent_mps=0.25"};
  const auto cfg = lz::pipeline::loadGraphConfigOrBuiltIn("", sets);
  ASSERT_TRUE(cfg.matcher.slides()) << "the built-in graph slides its search";
  const auto run = lz::test::runPipeline(cfg);
  size_t low = 0, low_land = 0;
  for (const auto& d : run.decisions) {
    if (d.seq < static_cast<int64_t>(cfg.sim.fps)) continue;
    EXPECT_EQ(d.decision, Decision::Land) << lz::pipeline::toJsonLine(d);
    EXPECT_EQ(d.reason.find("disparity range"), std::string::npos) << lz::pipeline::toJsonLine(d);
    if (d.truth.altitude_m < 0.8) {
      ++low;
      low_land += d.decision == Decision::Land;
    }
  }
  ASSERT_GT(low, 5u) << "frames below a fixed 96's reach";
  EXPECT_EQ(low_land, low);

  std::vector<std::string> fixed = sets;
  fixed.push_back("matcher.num_disparities=96");
  const auto fixed_cfg = lz::pipeline::loadGraphConfigOrBuiltIn("", fixed);
  ASSERT_FALSE(fixed_cfg.matcher.slides());
  const auto fixed_run = lz::test::runPipeline(fixed_cfg);
  size_t named = 0, below = 0;
  for (const auto& d : fixed_run.decisions) {
    if (d.seq < static_cast<int64_t>(cfg.sim.fps) || d.truth.altitude_m >= 0.8) continue;
    ++below;
    EXPECT_NE(d.decision, Decision::Land) << lz::pipeline::toJsonLine(d);
    named += d.reason.find("ground nearer than the disparity range (needs d > 96") != std::string::npos;
  }
  ASSERT_GT(below, 5u);
  EXPECT_EQ(named, below);
}

// The edge points lie in cell 0 (x, y in [0, 0.5) m) unless `in_cell` says 1 ([0.5, 1.0)).
lz::terrain::PointCloud cloudWith(size_t points, size_t near_edge, size_t far_edge, double lo, double end,
                                  int in_cell = 0) {
  lz::terrain::PointCloud c;
  c.footprint_edge_xy_m.assign(near_edge + far_edge, Eigen::Vector2f(0.1f + 0.5f * static_cast<float>(in_cell), 0.1f));
  c.footprint_points = points;
  c.footprint_near_edge = near_edge;
  c.footprint_far_edge = far_edge;
  c.search_min_px = lo;
  c.search_end_px = end;
  c.search_step_px = 1;
  return c;
}

TEST(SearchRange, VerdictRules) {
  lz::terrain::FootprintConfig cfg;  // max_range_edge_share 0.02
  const double fb = 84.0;
  lz::terrain::StereoVerdict unsafe;
  unsafe.safety = lz::terrain::CellSafety::Unsafe;
  unsafe.reason = "roughness 0.12 m > 0.05";
  unsafe.cells = {lz::terrain::CellSafety::Unsafe, lz::terrain::CellSafety::Safe};
  unsafe.in_footprint = {true, true};
  lz::terrain::GridResult grid;  // two 0.5 m cells side by side, 1000 points each
  grid.config.cell_size_m = 0.5;
  grid.cells.resize(2);
  grid.cells[1].x0_m = 0.5;
  for (auto& c : grid.cells) c.fit.count = 1000;

  // 10% of the footprint at the near end: UNKNOWN naming the range, the footprint's cells too.
  auto v = unsafe;
  EXPECT_TRUE(lz::terrain::limitToSearchRange(v, grid, cloudWith(1000, 100, 0, 0, 64), cfg, fb, NAN).applied);
  EXPECT_EQ(v.safety, lz::terrain::CellSafety::Unknown);
  EXPECT_NE(v.reason.find("ground nearer than the disparity range (needs d > 64; 10%"), std::string::npos) << v.reason;
  EXPECT_EQ(v.cells[0], lz::terrain::CellSafety::Unknown);
  EXPECT_EQ(v.cells[1], lz::terrain::CellSafety::Unknown);

  // The unsafe cell's own points are inside the range (the points at the end lie in the other
  // cell): a real slope, the ABORT stands.
  v = unsafe;
  EXPECT_FALSE(lz::terrain::limitToSearchRange(v, grid, cloudWith(1000, 100, 0, 0, 64, 1), cfg, fb, NAN).applied);
  EXPECT_EQ(v.safety, lz::terrain::CellSafety::Unsafe);

  // A few points at the end of a sparse footprint (textureless ground) are not the range.
  lz::terrain::StereoVerdict sparse;
  sparse.safety = lz::terrain::CellSafety::Unknown;
  EXPECT_FALSE(lz::terrain::limitToSearchRange(sparse, grid, cloudWith(100, 20, 0, 0, 64), cfg, fb, NAN).applied);

  // 1% is noise: the verdict stands.
  v = unsafe;
  EXPECT_FALSE(lz::terrain::limitToSearchRange(v, grid, cloudWith(1000, 10, 0, 0, 64), cfg, fb, NAN).applied);
  EXPECT_EQ(v.safety, lz::terrain::CellSafety::Unsafe);

  // A band's far end: the ground farther than it.
  v = unsafe;
  EXPECT_TRUE(lz::terrain::limitToSearchRange(v, grid, cloudWith(1000, 0, 300, 32, 96), cfg, fb, NAN).applied);
  EXPECT_NE(v.reason.find("ground farther than the disparity range (needs d < 32"), std::string::npos) << v.reason;

  // No footprint points, and the last height (1.0 m: d = 84) beyond the end: the range is named.
  lz::terrain::StereoVerdict none;
  none.safety = lz::terrain::CellSafety::Unknown;
  none.reason = "coverage 0.00 < 0.30";
  v = none;
  EXPECT_TRUE(lz::terrain::limitToSearchRange(v, grid, cloudWith(0, 0, 0, 0, 64), cfg, fb, 1.0).applied);
  EXPECT_NE(v.reason.find("needs d > 64; the last height 1.00 m is d = 84.0"), std::string::npos) << v.reason;
  // ... but a last height inside the range leaves the coverage reason.
  v = none;
  EXPECT_FALSE(lz::terrain::limitToSearchRange(v, grid, cloudWith(0, 0, 0, 0, 64), cfg, fb, 2.0).applied);
  EXPECT_EQ(v.reason, "coverage 0.00 < 0.30");
  // Unsafe from mismatches below the range: the range's end stands for the next frames' height.
  v = unsafe;
  auto lim = lz::terrain::limitToSearchRange(v, grid, cloudWith(1000, 100, 0, 0, 64), cfg, fb, NAN);
  EXPECT_DOUBLE_EQ(lim.implied_height_m, fb / 64);
  // A Safe footprint after a frame at the range's end: not believed yet (UNKNOWN), but its own
  // measured height stands for the next frame (implied height NaN), which then decides as usual.
  lz::terrain::StereoVerdict safe;
  safe.safety = lz::terrain::CellSafety::Safe;
  lim = lz::terrain::limitToSearchRange(safe, grid, cloudWith(1000, 0, 0, 0, 64), cfg, fb, fb / 64);
  EXPECT_TRUE(lim.applied);
  EXPECT_EQ(safe.safety, lz::terrain::CellSafety::Unknown);
  EXPECT_TRUE(std::isnan(lim.implied_height_m));
  safe.safety = lz::terrain::CellSafety::Safe;
  EXPECT_FALSE(lz::terrain::limitToSearchRange(safe, grid, cloudWith(1000, 0, 0, 0, 64), cfg, fb, 1.5).applied);
  EXPECT_EQ(safe.safety, lz::terrain::CellSafety::Safe);
  // No recorded range: nothing to say.
  v = unsafe;
  EXPECT_FALSE(lz::terrain::limitToSearchRange(v, grid, cloudWith(1000, 1000, 0, 0, 0), cfg, fb, 1.0).applied);
}

}  // namespace
