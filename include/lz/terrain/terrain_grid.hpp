#pragma once
// Cuts a level-frame cloud into square cells centred on the point under the drone and fits a plane
// per cell. Level frame: origin at the camera, z up (lz/core/geometry.hpp). No shared state:
// evaluate() is const and may run on several frames at once.
#include <limits>
#include <vector>

#include "lz/terrain/cell_plane_fit.hpp"
#include "lz/terrain/point_cloud.hpp"

namespace lz::terrain {

struct GridConfig {
  double cell_size_m = 0.5;     ///< cell side
  int cells_per_side = 6;       ///< even; the grid spans cells_per_side * cell_size_m, centred
};

struct Cell {
  int ix = 0, iy = 0;           ///< 0..cells_per_side-1, x then y
  double x0_m = 0, y0_m = 0;    ///< min corner in the level frame
  size_t expected_points = 0;   ///< points a fully valid disparity map would give (0 if unknown)
  PlaneFitResult fit;
  /// Extent of the cell's points in the level frame (x then y; +inf/-inf when it has none): how
  /// close to each of its edges the cell is seen.
  double x_min_m = std::numeric_limits<double>::infinity(), x_max_m = -std::numeric_limits<double>::infinity();
  double y_min_m = std::numeric_limits<double>::infinity(), y_max_m = -std::numeric_limits<double>::infinity();
};

struct GridResult {
  GridConfig config;
  std::vector<Cell> cells;      ///< row-major: index = iy * cells_per_side + ix
  const Cell& at(int ix, int iy) const { return cells[static_cast<size_t>(iy * config.cells_per_side + ix)]; }
};

class TerrainGrid {
 public:
  explicit TerrainGrid(const GridConfig& cfg);
  /// Fits every cell. expected_points per cell comes from cloud.expected_density (may be 0).
  GridResult evaluate(const PointCloud& cloud) const;
  const GridConfig& config() const { return cfg_; }

 private:
  GridConfig cfg_;
};

}  // namespace lz::terrain
