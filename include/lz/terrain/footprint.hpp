#pragma once
// The land/abort verdict of the stereo cue: the cells whose centres lie within the footprint
// (size_m square under the drone) decide. Any unsafe cell => Unsafe; otherwise any cell with too few
// points, too low coverage or not seen up to its edges => Unknown; otherwise Safe.
#include <functional>
#include <string>
#include <vector>

#include "lz/terrain/terrain_grid.hpp"

namespace lz::terrain {

struct FootprintConfig {
  double size_m = 1.0;             ///< side of the square under the drone
  double max_slope_deg = 10.0;     ///< a cell steeper than this is unsafe
  double max_roughness_m = 0.05;   ///< a cell rougher than this is unsafe
  int min_points_per_cell = 50;    ///< fewer => the cell is unknown
  double min_coverage = 0.3;       ///< valid/expected points below this => unknown
  /// A cell whose points stop farther than this short of one of its edges is unknown: a strip the
  /// camera cannot see (occluded by a table top, say) may hide a drop. The limit grows to three
  /// sample spacings when the points are sparser (high altitude).
  double max_edge_gap_m = 0.03;
};

enum class CellSafety { Safe, Unsafe, Unknown };

struct StereoVerdict {
  CellSafety safety = CellSafety::Unknown;
  double worst_slope_deg = 0;      ///< over footprint cells with a fit
  double worst_roughness_m = 0;
  /// Lowest valid/expected ratio over footprint cells (a cell without points counts as 0; cells
  /// without an expected count are skipped); NaN when no footprint cell has one.
  double min_coverage = 0;
  std::string reason;              ///< e.g. "slope 21.3 deg > 10", "coverage 0.05 < 0.3"
  std::vector<CellSafety> cells;   ///< per grid cell (same order as GridResult::cells)
  std::vector<bool> in_footprint;  ///< per grid cell
};

/// in_view(x, y, z): true if the level-frame point can be measured at all (inside the image, away
/// from the matcher's blind strips). A strip a cell is not seen in only counts (max_edge_gap_m)
/// where it is in view: there a gap means something hides it; beyond the image it means nothing.
using InView = std::function<bool(double x_m, double y_m, double z_m)>;

/// Footprint cells: those whose centres lie within +-size_m/2 of the point under the camera.
/// Every grid cell is classified (for the overlay); only footprint cells decide the verdict.
/// in_view empty: every point counts as in view.
StereoVerdict evaluateFootprint(const GridResult& grid, const FootprintConfig& cfg, const InView& in_view = {});

}  // namespace lz::terrain
