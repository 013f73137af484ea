#include "lz/terrain/terrain_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lz::terrain {

TerrainGrid::TerrainGrid(const GridConfig& cfg) : cfg_(cfg) {
  if (!(cfg_.cell_size_m > 0) || cfg_.cells_per_side <= 0) {
    throw std::invalid_argument("TerrainGrid: cell_size_m must be > 0 and cells_per_side > 0");
  }
}

GridResult TerrainGrid::evaluate(const PointCloud& cloud) const {
  const int n = cfg_.cells_per_side;
  const double s = cfg_.cell_size_m;
  const double half = 0.5 * n * s;

  GridResult out;
  out.config = cfg_;
  out.cells.resize(static_cast<size_t>(n) * static_cast<size_t>(n));
  std::vector<CellPlaneFit> acc;
  acc.reserve(out.cells.size());
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      Cell& c = out.cells[static_cast<size_t>(iy * n + ix)];
      c.ix = ix;
      c.iy = iy;
      c.x0_m = -half + ix * s;
      c.y0_m = -half + iy * s;
      acc.emplace_back();  // reference: the cell's first point
    }
  }

  const double inv = 1.0 / s;
  for (const Eigen::Vector3f& p : cloud.points_level) {
    if (!p.allFinite()) continue;
    const double fx = (p.x() + half) * inv, fy = (p.y() + half) * inv;
    if (!(fx >= 0.0 && fx < n && fy >= 0.0 && fy < n)) continue;
    const int ix = std::min(static_cast<int>(fx), n - 1), iy = std::min(static_cast<int>(fy), n - 1);
    const size_t k = static_cast<size_t>(iy * n + ix);
    acc[k].add(p.x(), p.y(), p.z());
    Cell& c = out.cells[k];
    c.x_min_m = std::min(c.x_min_m, static_cast<double>(p.x()));
    c.x_max_m = std::max(c.x_max_m, static_cast<double>(p.x()));
    c.y_min_m = std::min(c.y_min_m, static_cast<double>(p.y()));
    c.y_max_m = std::max(c.y_max_m, static_cast<double>(p.y()));
  }

  const double area = s * s;
  for (size_t i = 0; i < out.cells.size(); ++i) {
    Cell& c = out.cells[i];
    c.fit = acc[i].fit();
    const double depth = std::abs(c.fit.mean_z_m);
    if (cloud.expected_density_k > 0 && c.fit.ok && depth > 1e-3) {
      c.expected_points = static_cast<size_t>(std::lround(cloud.expected_density_k / (depth * depth) * area));
    }
  }
  return out;
}

}  // namespace lz::terrain
