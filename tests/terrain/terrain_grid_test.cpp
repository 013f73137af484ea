#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lz/terrain/terrain_grid.hpp"
#include "terrain/terrain_test_util.hpp"

namespace {

using lz::terrain::GridConfig;
using lz::terrain::GridResult;
using lz::terrain::PointCloud;
using lz::terrain::TerrainGrid;

TEST(TerrainGrid, LayoutIsCentredUnderTheCamera) {
  for (const GridConfig cfg : {GridConfig{}, GridConfig{0.25, 8}, GridConfig{1.0, 2}}) {
    const GridResult g = TerrainGrid(cfg).evaluate(PointCloud{});
    const int n = cfg.cells_per_side;
    ASSERT_EQ(g.cells.size(), static_cast<size_t>(n * n));
    const double half = 0.5 * n * cfg.cell_size_m;
    for (int iy = 0; iy < n; ++iy) {
      for (int ix = 0; ix < n; ++ix) {
        const auto& c = g.at(ix, iy);
        EXPECT_EQ(c.ix, ix);
        EXPECT_EQ(c.iy, iy);
        EXPECT_DOUBLE_EQ(c.x0_m, -half + ix * cfg.cell_size_m);
        EXPECT_DOUBLE_EQ(c.y0_m, -half + iy * cfg.cell_size_m);
        EXPECT_FALSE(c.fit.ok);
        EXPECT_EQ(c.expected_points, 0u);
      }
    }
  }
}

TEST(TerrainGrid, BinsPointsByXYAndIgnoresOutsideOrInvalid) {
  const GridConfig cfg;  // 6 x 0.5 m: [-1.5, 1.5]
  PointCloud cloud;
  const auto put = [&](double x, double y, double z) {
    cloud.points_level.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  };
  // Three non-collinear points in cell (0,0) and in cell (3,2); stray points elsewhere.
  put(-1.4, -1.4, -3.0);
  put(-1.1, -1.3, -3.0);
  put(-1.3, -1.05, -3.0);
  put(0.1, -0.4, -2.0);
  put(0.4, -0.1, -2.0);
  put(0.2, -0.3, -2.0);
  put(1.6, 0.0, -3.0);   // outside in x
  put(0.0, -1.51, -3.0); // outside in y
  put(std::numeric_limits<float>::quiet_NaN(), 0.0, -3.0);
  put(0.0, 0.0, std::numeric_limits<float>::infinity());
  const GridResult g = TerrainGrid(cfg).evaluate(cloud);
  size_t total = 0;
  for (const auto& c : g.cells) total += c.fit.count;
  EXPECT_EQ(total, 6u);
  EXPECT_EQ(g.at(0, 0).fit.count, 3u);
  EXPECT_TRUE(g.at(0, 0).fit.ok);
  EXPECT_NEAR(g.at(0, 0).fit.mean_z_m, -3.0, 1e-6);
  EXPECT_EQ(g.at(3, 2).fit.count, 3u);
  EXPECT_NEAR(g.at(3, 2).fit.mean_z_m, -2.0, 1e-6);
}

TEST(TerrainGrid, ExpectedPointsFollowTheDensityModel) {
  const double depth = 2.5;
  PointCloud cloud = lz::terrain::test::makeCloud([&](double, double) { return -depth; }, 400, 0.005, 3);
  cloud.expected_density_k = 5000.0;
  const GridConfig cfg;
  const GridResult g = TerrainGrid(cfg).evaluate(cloud);
  const double expected = cloud.expected_density_k / (depth * depth) * cfg.cell_size_m * cfg.cell_size_m;
  for (const auto& c : g.cells) {
    ASSERT_TRUE(c.fit.ok);
    EXPECT_NEAR(static_cast<double>(c.expected_points), expected, 1.0);
    EXPECT_NEAR(static_cast<double>(c.fit.count), 400 * 0.25, 40.0);
    EXPECT_LT(c.fit.slope_deg, 2.0);
  }
  // Unknown density: no expectation.
  cloud.expected_density_k = 0;
  for (const auto& c : TerrainGrid(cfg).evaluate(cloud).cells) EXPECT_EQ(c.expected_points, 0u);
}

}  // namespace
