#pragma once
// The land/abort verdict of the stereo cue: the cells whose centres lie within the footprint
// (size_m square under the drone) decide. Any unsafe cell => Unsafe; otherwise any cell with too few
// points, too low coverage or not seen up to its edges => Unknown; otherwise Safe.
//
// Depth noise (DepthNoise): a disparity measured to +-sigma_d px puts a point at depth h to
// sigma_z = h^2 sigma_d / (f B), which adds to a cell's roughness in quadrature, and tilts its plane
// by sigma_t = sigma_z sqrt(12) / (s sqrt(n)) per axis (n: the independent matching windows in the
// cell of side s; disparities within one window are correlated). A cell over a limit by no more
// than that noise explains (roughness^2 - sigma_z^2 <= limit^2; tan(slope) - 3 sigma_t <=
// tan(limit), three standard errors, as a tilt is one noisy estimate while the RMS averages the
// cell's points) is neither unsafe nor safe: Unknown, "within depth noise", and
// StereoVerdict::resolving says so. The noise falls as h^2 (the tilt as h^3), so lower
// down the cell resolves; a cell within the limits is Safe however high (noise only adds).
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "lz/terrain/point_cloud.hpp"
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
  /// More of the footprint's points than this share at an end of the disparity range searched =>
  /// unknown: the ground may lie beyond what the search can measure (a clamped disparity reads as a
  /// step or a tilt, never as the truth).
  double max_range_edge_share = 0.02;
  /// The matcher's sub-pixel disparity noise (1 sigma, px): the roughness a flat cell shows at depth
  /// h is h^2 * this / (f B). 0 = no noise model (any roughness above the limit is unsafe).
  double disparity_noise_px = 0.25;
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
  /// Unknown only because footprint cells are rougher than the limit by less than the depth noise
  /// at their height: nothing else is wrong, and it resolves as the drone descends (the noise falls
  /// as h^2), so a controller may descend on. False for every other verdict.
  bool resolving = false;
  std::vector<CellSafety> cells;   ///< per grid cell (same order as GridResult::cells)
  std::vector<bool> in_footprint;  ///< per grid cell
};

/// in_view(x, y, z): true if the level-frame point can be measured at all (inside the image, away
/// from the matcher's blind strips). A strip a cell is not seen in only counts (max_edge_gap_m)
/// where it is in view: there a gap means something hides it; beyond the image it means nothing.
using InView = std::function<bool(double x_m, double y_m, double z_m)>;

/// What the matcher's disparity noise does to this frame's footprint (the caller knows the rig and
/// the pass that matched it). fb_px_m <= 0: no noise model.
struct DepthNoise {
  double fb_px_m = 0;    ///< rectified focal length (px) times baseline (m)
  double focal_px = 0;   ///< rectified focal length (px)
  double step_px = 1;    ///< full-resolution px per matched px (a pass matched at 1/2: 2)
  double window_px = 0;  ///< the matcher's window side, matched px (BM: block_size); 0 = one window per point
};

/// Footprint cells: those whose centres lie within +-size_m/2 of the point under the camera.
/// Every grid cell is classified (for the overlay); only footprint cells decide the verdict.
/// in_view empty: every point counts as in view. noise: the depth noise model (default: none, as
/// cfg.disparity_noise_px = 0).
StereoVerdict evaluateFootprint(const GridResult& grid, const FootprintConfig& cfg, const InView& in_view = {},
                                const DepthNoise& noise = {});

/// What limitToSearchRange did.
struct RangeLimit {
  bool applied = false;  ///< the verdict was made Unknown: the ground is beyond the range searched
  /// applied and the verdict was not Safe (its points could not vouch for the ground, so neither
  /// can their median): the height the range's end implies (f*B / end for ground nearer, f*B / min
  /// for farther), to stand for the next frames' last height so that the range keeps being named
  /// while the search cannot see (until a Safe footprint measures it inside again); NaN otherwise
  /// (the measured height stands).
  double implied_height_m = std::numeric_limits<double>::quiet_NaN();
};

/// The disparity range's say over a verdict. The ground is beyond the range searched when more than
/// cfg.max_range_edge_share of the footprint's points, and at least cfg.min_points_per_cell of
/// them, sit at an end of it (PointCloud::footprint_near_edge / far_edge), or when prior_height_m (the camera height the frames before found, NaN =
/// none) puts the ground's disparity f*B/h within two steps of the near end or one of the far one:
/// the ground cannot leave the range and come back inside it between two frames unseen, so a frame
/// after one at the range's end must show it inside again (points, none at an end) before it is
/// believed. Then v becomes Unknown, whatever its cells said, with a reason naming the range
/// ("ground nearer than the disparity range (needs d > 64; ...)"); its footprint cells too.
/// An Unsafe verdict stands when one of its unsafe footprint cells has at most that share of its own
/// points at an end: that cell measured the slope or the step inside the range (a 20 deg slope
/// whose near side has left the range is still a slope). grid: the cells v was made from.
/// fb_px_m: rectified focal length (px) times baseline (m). A cloud without a recorded range changes
/// nothing.
RangeLimit limitToSearchRange(StereoVerdict& v, const GridResult& grid, const PointCloud& cloud,
                              const FootprintConfig& cfg, double fb_px_m, double prior_height_m);

}  // namespace lz::terrain
