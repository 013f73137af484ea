#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lz/terrain/footprint.hpp"
#include "lz/terrain/terrain_grid.hpp"
#include "terrain/terrain_test_util.hpp"

namespace {

using lz::terrain::CellSafety;
using lz::terrain::evaluateFootprint;
using lz::terrain::FootprintConfig;
using lz::terrain::GridConfig;
using lz::terrain::GridResult;
using lz::terrain::PointCloud;
using lz::terrain::StereoVerdict;
using lz::terrain::TerrainGrid;
using lz::terrain::test::makeCloud;

constexpr double kDeg = M_PI / 180.0;
constexpr double kDensity = 1600;  // points per m^2: 400 per 0.5 m cell

StereoVerdict evaluate(const PointCloud& cloud, const FootprintConfig& fc = {}, GridResult* grid_out = nullptr) {
  const GridResult g = TerrainGrid(GridConfig{}).evaluate(cloud);
  if (grid_out) *grid_out = g;
  return evaluateFootprint(g, fc);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(Footprint, FootprintIsTheCellsWhoseCentresAreWithinHalfTheSize) {
  GridResult g;
  const StereoVerdict v = evaluate(makeCloud([](double, double) { return -3.0; }, kDensity, 0.01, 1), {}, &g);
  ASSERT_EQ(v.in_footprint.size(), g.cells.size());
  ASSERT_EQ(v.cells.size(), g.cells.size());
  int n_in = 0;
  for (size_t i = 0; i < g.cells.size(); ++i) {
    const auto& c = g.cells[i];
    const double cx = c.x0_m + 0.25, cy = c.y0_m + 0.25;
    EXPECT_EQ(v.in_footprint[i], std::abs(cx) < 0.5 && std::abs(cy) < 0.5);
    n_in += v.in_footprint[i] ? 1 : 0;
  }
  EXPECT_EQ(n_in, 4);
  EXPECT_TRUE(v.in_footprint[static_cast<size_t>(2 * 6 + 2)] && v.in_footprint[static_cast<size_t>(3 * 6 + 3)]);

  // A 2 m footprint covers the 4 x 4 cells in the middle.
  FootprintConfig big;
  big.size_m = 2.0;
  const StereoVerdict vb = evaluateFootprint(g, big);
  int n_big = 0;
  for (bool b : vb.in_footprint) n_big += b ? 1 : 0;
  EXPECT_EQ(n_big, 16);
}

TEST(Footprint, FlatGroundIsSafe) {
  const StereoVerdict v = evaluate(makeCloud([](double, double) { return -3.0; }, kDensity, 0.01, 2));
  EXPECT_EQ(v.safety, CellSafety::Safe) << v.reason;
  EXPECT_EQ(v.reason, "ok");
  EXPECT_LT(v.worst_slope_deg, 3.0);
  EXPECT_GT(v.worst_roughness_m, 0.007);
  EXPECT_LT(v.worst_roughness_m, 0.013);
  for (CellSafety c : v.cells) EXPECT_EQ(c, CellSafety::Safe);
}

TEST(Footprint, TwentyDegreePlaneIsUnsafeAndTheSlopeIsNamed) {
  const double t = std::tan(20.0 * kDeg);
  const StereoVerdict v = evaluate(makeCloud([&](double x, double y) { return -3.0 + t * (0.8 * x + 0.6 * y); },
                                             kDensity, 0.01, 3));
  EXPECT_EQ(v.safety, CellSafety::Unsafe);
  EXPECT_NEAR(v.worst_slope_deg, 20.0, 0.5);
  EXPECT_TRUE(contains(v.reason, "slope")) << v.reason;
  EXPECT_TRUE(contains(v.reason, "> 10.0")) << v.reason;
  const double named = std::stod(v.reason.substr(v.reason.find("slope ") + 6));
  EXPECT_NEAR(named, 20.0, 0.5) << v.reason;
  for (CellSafety c : v.cells) EXPECT_EQ(c, CellSafety::Unsafe);

  // With a looser limit the same ground is safe.
  FootprintConfig loose;
  loose.max_slope_deg = 25.0;
  EXPECT_EQ(evaluate(makeCloud([&](double x, double y) { return -3.0 + t * (0.8 * x + 0.6 * y); }, kDensity, 0.01, 3),
                     loose)
                .safety,
            CellSafety::Safe);
}

TEST(Footprint, BoxBumpInOneFootprintCellIsUnsafe) {
  // A 0.3 m high, 0.2 m wide box centred in footprint cell (3,2): x in [0, 0.5], y in [-0.5, 0].
  const auto height = [](double x, double y) {
    const bool on_box = std::abs(x - 0.25) < 0.1 && std::abs(y + 0.25) < 0.1;
    return on_box ? -2.7 : -3.0;
  };
  GridResult g;
  const StereoVerdict v = evaluate(makeCloud(height, kDensity, 0.01, 4), {}, &g);
  EXPECT_EQ(v.safety, CellSafety::Unsafe);
  EXPECT_TRUE(contains(v.reason, "cell (3,2)")) << v.reason;
  EXPECT_TRUE(contains(v.reason, "roughness")) << v.reason;
  EXPECT_GT(v.worst_roughness_m, 0.05);
  for (size_t i = 0; i < v.cells.size(); ++i) {
    const bool box_cell = g.cells[i].ix == 3 && g.cells[i].iy == 2;
    EXPECT_EQ(v.cells[i], box_cell ? CellSafety::Unsafe : CellSafety::Safe) << g.cells[i].ix << "," << g.cells[i].iy;
  }
}

TEST(Footprint, UnsafeCellOutsideTheFootprintDoesNotDecide) {
  // A 20-degree ramp only in the outer ring of cells.
  const double t = std::tan(20.0 * kDeg);
  const auto height = [&](double x, double y) { return x > 1.0 ? -3.0 + t * (x - 1.0) : -3.0 + 0 * y; };
  GridResult g;
  const StereoVerdict v = evaluate(makeCloud(height, kDensity, 0.01, 5), {}, &g);
  EXPECT_EQ(v.safety, CellSafety::Safe) << v.reason;
  EXPECT_LT(v.worst_slope_deg, 3.0);
  EXPECT_EQ(v.cells[static_cast<size_t>(2 * 6 + 5)], CellSafety::Unsafe);
  EXPECT_FALSE(v.in_footprint[static_cast<size_t>(2 * 6 + 5)]);
}

TEST(Footprint, EmptyFootprintCellIsUnknown) {
  const auto keep = [](double x, double y) { return !(x < 0 && x > -0.5 && y > 0 && y < 0.5); };  // cell (2,3)
  const StereoVerdict v =
      evaluate(makeCloud([](double, double) { return -3.0; }, kDensity, 0.01, 6, 1.5, keep));
  EXPECT_EQ(v.safety, CellSafety::Unknown);
  EXPECT_TRUE(contains(v.reason, "too few points")) << v.reason;
  EXPECT_TRUE(contains(v.reason, "cell (2,3)")) << v.reason;
  EXPECT_EQ(v.cells[static_cast<size_t>(3 * 6 + 2)], CellSafety::Unknown);
  EXPECT_EQ(v.min_coverage, 0.0);  // a cell without points has no coverage
}

TEST(Footprint, CollinearPointsInAFootprintCellAreUnknown) {
  // Cell (2,3) only has points on one line (e.g. a single valid disparity row).
  const auto keep = [](double x, double y) { return !(x < 0 && x > -0.5 && y > 0 && y < 0.5); };
  PointCloud cloud = makeCloud([](double, double) { return -3.0; }, kDensity, 0.01, 10, 1.5, keep);
  for (int i = 0; i < 100; ++i) cloud.points_level.emplace_back(-0.45f + 0.004f * static_cast<float>(i), 0.2f, -3.0f);
  GridResult g;
  const StereoVerdict v = evaluate(cloud, {}, &g);
  EXPECT_EQ(g.at(2, 3).fit.count, 100u);
  EXPECT_EQ(v.safety, CellSafety::Unknown);
  EXPECT_TRUE(contains(v.reason, "degenerate")) << v.reason;
  EXPECT_TRUE(contains(v.reason, "cell (2,3)")) << v.reason;
}

TEST(Footprint, FootprintCellNotSeenToItsEdgeIsUnknown) {
  // A table top under the drone whose edge lies 0.1 m inside the footprint: the ground beyond the
  // edge is hidden from the camera, so the cells along it end 0.1 m short of the footprint's edge.
  const auto table = [](double, double y) { return y < 0.4; };
  const StereoVerdict v = evaluate(makeCloud([](double, double) { return -1.25; }, kDensity, 0.005, 11, 1.5, table));
  EXPECT_EQ(v.safety, CellSafety::Unknown) << v.reason;
  EXPECT_TRUE(contains(v.reason, "not seen to its edge")) << v.reason;
  EXPECT_TRUE(contains(v.reason, "0.10 m short")) << v.reason;
  EXPECT_TRUE(contains(v.reason, ",3)")) << "a cell of the footprint's +y row: " << v.reason;
  // A 1 cm sliver is within the limit (and within the sample spacing of a real cloud).
  const auto sliver = [](double, double y) { return y < 0.49; };
  const StereoVerdict ok = evaluate(makeCloud([](double, double) { return -1.25; }, kDensity, 0.005, 11, 1.5, sliver));
  EXPECT_EQ(ok.safety, CellSafety::Safe) << ok.reason;
  // The limit is a config value...
  FootprintConfig strict;
  strict.max_edge_gap_m = 0.005;
  EXPECT_EQ(evaluate(makeCloud([](double, double) { return -1.25; }, kDensity, 0.005, 11, 1.5, sliver), strict).safety,
            CellSafety::Unknown);
  // ... and grows to three sample spacings when the cloud is sparse (here 0.1 m apart).
  PointCloud sparse = makeCloud([](double, double) { return -6.0; }, 100, 0.005, 12, 1.5, table);
  sparse.expected_density_k = 100 * 36.0;
  const StereoVerdict far = evaluate(sparse);
  EXPECT_FALSE(contains(far.reason, "not seen to its edge")) << far.reason;
}

TEST(Footprint, UnsafeWinsOverUnknown) {
  const double t = std::tan(20.0 * kDeg);
  const auto height = [&](double x, double) { return -3.0 + t * x; };
  const auto keep = [](double x, double y) { return !(x < 0 && x > -0.5 && y > 0 && y < 0.5); };
  const StereoVerdict v = evaluate(makeCloud(height, kDensity, 0.01, 7, 1.5, keep));
  EXPECT_EQ(v.safety, CellSafety::Unsafe) << v.reason;
}

TEST(Footprint, SparseCloudIsUnknownByCoverage) {
  const double depth = 3.0;
  PointCloud cloud = makeCloud([&](double, double) { return -depth; }, kDensity, 0.01, 8);
  // A full map would give 10x more points than we have.
  cloud.expected_density_k = 10.0 * kDensity * depth * depth;
  const StereoVerdict v = evaluate(cloud);
  EXPECT_EQ(v.safety, CellSafety::Unknown);
  EXPECT_TRUE(contains(v.reason, "coverage")) << v.reason;
  EXPECT_TRUE(contains(v.reason, "< 0.30")) << v.reason;
  EXPECT_NEAR(v.min_coverage, 0.1, 0.03);

  // At a full density the same ground is safe with coverage ~1.
  cloud.expected_density_k = kDensity * depth * depth;
  const StereoVerdict full = evaluate(cloud);
  EXPECT_EQ(full.safety, CellSafety::Safe) << full.reason;
  EXPECT_GT(full.min_coverage, 0.8);
  EXPECT_LT(full.min_coverage, 1.2);
}

TEST(Footprint, FewPointsBelowTheMinimumIsUnknown) {
  // 200 points per m^2 = 50 per cell on average; require 80.
  FootprintConfig fc;
  fc.min_points_per_cell = 80;
  const StereoVerdict v = evaluate(makeCloud([](double, double) { return -3.0; }, 200, 0.01, 9), fc);
  EXPECT_EQ(v.safety, CellSafety::Unknown);
  EXPECT_TRUE(contains(v.reason, "< 80")) << v.reason;
  EXPECT_TRUE(std::isnan(v.min_coverage));  // density unknown
}

TEST(Footprint, RoughnessWithinTheDepthNoiseIsUnknownAndResolvesLowerDown) {
  // f*B = 84 px m (the simulated ZED-like rig) and sigma_d = 0.25 px: the depth noise is
  // h^2 * 0.25 / 84 = 0.107 m at 6 m, 0.012 m at 2 m. The same 7 cm of roughness then reads:
  lz::terrain::DepthNoise kFb;
  kFb.fb_px_m = 84.0;  // no focal length: one window per point, so no tilt noise to speak of
  const auto at = [](double h_m) { return makeCloud([h_m](double, double) { return -h_m; }, kDensity, 0.07, 11); };
  const GridResult high = TerrainGrid(GridConfig{}).evaluate(at(6.0));
  const GridResult low = TerrainGrid(GridConfig{}).evaluate(at(2.0));
  const FootprintConfig fc;
  // at 6 m within the noise: neither unsafe nor safe, and resolving;
  const StereoVerdict v6 = evaluateFootprint(high, fc, {}, kFb);
  EXPECT_EQ(v6.safety, CellSafety::Unknown) << v6.reason;
  EXPECT_TRUE(v6.resolving);
  EXPECT_TRUE(contains(v6.reason, "roughness 0.07")) << v6.reason;
  EXPECT_TRUE(contains(v6.reason, "within depth noise (0.107 m, tilt")) << v6.reason;
  EXPECT_TRUE(contains(v6.reason, "at 6.0 m)")) << v6.reason;
  EXPECT_TRUE(contains(v6.reason, "descend to resolve")) << v6.reason;
  // at 2 m beyond it: unsafe, as without a noise model;
  const StereoVerdict v2 = evaluateFootprint(low, fc, {}, kFb);
  EXPECT_EQ(v2.safety, CellSafety::Unsafe) << v2.reason;
  EXPECT_FALSE(v2.resolving);
  EXPECT_TRUE(contains(v2.reason, "roughness")) << v2.reason;
  // without f*B or with sigma_d = 0 there is no noise model: unsafe at 6 m too.
  EXPECT_EQ(evaluateFootprint(high, fc).safety, CellSafety::Unsafe);
  FootprintConfig strict;
  strict.disparity_noise_px = 0;
  EXPECT_EQ(evaluateFootprint(high, strict, {}, kFb).safety, CellSafety::Unsafe);
  // Roughness above even the noise is unsafe at 6 m: 0.2 m is not explained by 0.107 m.
  const GridResult very = TerrainGrid(GridConfig{}).evaluate(
      makeCloud([](double, double) { return -6.0; }, kDensity, 0.2, 12));
  EXPECT_EQ(evaluateFootprint(very, fc, {}, kFb).safety, CellSafety::Unsafe);
  // Within the limit is safe however high: noise only adds roughness.
  const GridResult smooth = TerrainGrid(GridConfig{}).evaluate(
      makeCloud([](double, double) { return -6.0; }, kDensity, 0.02, 13));
  const StereoVerdict vs = evaluateFootprint(smooth, fc, {}, kFb);
  EXPECT_EQ(vs.safety, CellSafety::Safe) << vs.reason;
  EXPECT_FALSE(vs.resolving);
}

TEST(Footprint, AnotherUnknownCellIsNotResolving) {
  // A footprint cell without points next to cells within the depth noise: what lower down cannot
  // fix by itself (nothing seen) names the verdict, and it is not resolving.
  const PointCloud cloud = makeCloud([](double, double) { return -6.0; }, kDensity, 0.07, 14, 1.5,
                                     [](double x, double y) { return !(x > 0 && x < 0.5 && y > 0 && y < 0.5); });
  lz::terrain::DepthNoise noise;
  noise.fb_px_m = 84.0;
  const StereoVerdict v = evaluateFootprint(TerrainGrid(GridConfig{}).evaluate(cloud), FootprintConfig{}, {}, noise);
  EXPECT_EQ(v.safety, CellSafety::Unknown);
  EXPECT_FALSE(v.resolving);
  EXPECT_TRUE(contains(v.reason, "too few points")) << v.reason;
}

TEST(Footprint, ATiltWithinTheNoiseOfFewMatchingWindowsIsUnknownAndAStepIsNot) {
  // The rig at 6 m: f = 700 px, f*B = 84 px m, 15 px windows: a window spans 0.13 m of ground, so a
  // 0.5 m cell holds 15 independent ones; depth noise 0.107 m tilts its plane by ~10.8 deg per axis.
  lz::terrain::DepthNoise rig;
  rig.fb_px_m = 84.0;
  rig.focal_px = 700.0;
  rig.window_px = 15;
  const FootprintConfig fc;
  const double t14 = std::tan(14.0 * kDeg), t45 = std::tan(45.0 * kDeg);
  const auto tilted = [](double t, double h) {
    return TerrainGrid(GridConfig{}).evaluate(makeCloud([t, h](double x, double) { return -h + t * x; }, kDensity, 0.01, 21));
  };
  // 14 deg at 6 m: within the tilt noise.
  const StereoVerdict v14 = evaluateFootprint(tilted(t14, 6.0), fc, {}, rig);
  EXPECT_EQ(v14.safety, CellSafety::Unknown) << v14.reason;
  EXPECT_TRUE(v14.resolving);
  EXPECT_TRUE(contains(v14.reason, "slope 14.") && contains(v14.reason, "within depth noise")) << v14.reason;
  // 45 deg at 6 m (a chair's backrest): beyond three times it.
  const StereoVerdict v45 = evaluateFootprint(tilted(t45, 6.0), fc, {}, rig);
  EXPECT_EQ(v45.safety, CellSafety::Unsafe) << v45.reason;
  EXPECT_TRUE(contains(v45.reason, "slope 45.")) << v45.reason;
  // 14 deg at 2.5 m: the tilt noise fell as h^3 (to ~0.8 deg), so it is unsafe.
  const StereoVerdict v3 = evaluateFootprint(tilted(t14, 2.5), fc, {}, rig);
  EXPECT_EQ(v3.safety, CellSafety::Unsafe) << v3.reason;
  // A pass matched at 1/2 doubles both the disparity noise and the window in full-res pixels.
  lz::terrain::DepthNoise half = rig;
  half.step_px = 2;
  EXPECT_EQ(evaluateFootprint(tilted(t14, 2.5), fc, {}, rig).safety, CellSafety::Unsafe);
  EXPECT_EQ(evaluateFootprint(tilted(t14, 2.5), fc, {}, half).safety, CellSafety::Unknown);
}

}  // namespace
