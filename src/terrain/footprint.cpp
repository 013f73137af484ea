#include "lz/terrain/footprint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace lz::terrain {

namespace {

enum class Why { None, FewPoints, Coverage, EdgeGap, DepthNoise, Slope, Roughness };

struct CellEval {
  CellSafety safety = CellSafety::Unknown;
  Why why = Why::None;
  double coverage = std::numeric_limits<double>::quiet_NaN();  // NaN: unknown
  double severity = 0;  // Unsafe: value / limit; Unknown: how far below the limit (higher = worse)
  double edge_gap_m = 0, edge_gap_limit_m = 0;  // Why::EdgeGap
  double depth_noise_m = 0, tilt_noise_deg = 0, height_m = 0;  // Why::DepthNoise
};

/// What depth noise alone does to a cell's fit (DepthNoise in footprint.hpp): the roughness it
/// shows (sigma_z) and the tilt of its plane per axis (sigma_t, as tan); h is the camera's height
/// over the cell's points (level frame, camera at the origin). Zero without a noise model.
struct CellNoise {
  double h_m = 0, sigma_z_m = 0, sigma_t = 0;
};

CellNoise cellNoise(const Cell& c, double s, const FootprintConfig& cfg, const DepthNoise& dn) {
  CellNoise n;
  n.h_m = std::max(0.0, -c.fit.centroid_m.z());
  if (!(dn.fb_px_m > 0) || !(cfg.disparity_noise_px > 0) || !(s > 0)) return n;
  const double step = std::max(dn.step_px, 1e-9);
  n.sigma_z_m = n.h_m * n.h_m * cfg.disparity_noise_px * step / dn.fb_px_m;
  // Independent windows in the cell: its side over a window's ground size, squared; at least one,
  // at most one per point.
  const double window_m = dn.focal_px > 0 ? dn.window_px * step * n.h_m / dn.focal_px : 0.0;
  double windows = window_m > 0 ? (s / window_m) * (s / window_m) : static_cast<double>(c.fit.count);
  windows = std::clamp(windows, 1.0, std::max(1.0, static_cast<double>(c.fit.count)));
  n.sigma_t = n.sigma_z_m * std::sqrt(12.0) / (s * std::sqrt(windows));
  return n;
}

/// How far the cell's points stop short of its edges (m), over the edges whose unseen strip is in
/// view (its middle, at the fitted plane's height); 0 if none is.
double edgeGap(const Cell& c, double s, const InView& in_view) {
  const double xc = c.x0_m + 0.5 * s, yc = c.y0_m + 0.5 * s;
  struct Strip {
    double gap, x, y;
  };
  const Strip strips[] = {{c.x_min_m - c.x0_m, 0.5 * (c.x0_m + c.x_min_m), yc},
                          {c.x0_m + s - c.x_max_m, 0.5 * (c.x_max_m + c.x0_m + s), yc},
                          {c.y_min_m - c.y0_m, xc, 0.5 * (c.y0_m + c.y_min_m)},
                          {c.y0_m + s - c.y_max_m, xc, 0.5 * (c.y_max_m + c.y0_m + s)}};
  double worst = 0;
  for (const Strip& st : strips) {
    if (!(st.gap > worst)) continue;
    if (in_view && !in_view(st.x, st.y, c.fit.ok ? c.fit.heightAt(st.x, st.y) : c.fit.mean_z_m)) continue;
    worst = st.gap;
  }
  return worst;
}

CellEval classify(const Cell& c, const FootprintConfig& cfg, double s, const InView& in_view, const DepthNoise& dn) {
  CellEval e;
  if (c.expected_points > 0) {
    e.coverage = static_cast<double>(c.fit.count) / static_cast<double>(c.expected_points);
  } else if (c.fit.count == 0) {
    e.coverage = 0.0;
  }
  if (!c.fit.ok || c.fit.count < static_cast<size_t>(std::max(cfg.min_points_per_cell, 0))) {
    e.safety = CellSafety::Unknown;
    e.why = Why::FewPoints;
    e.severity = 1.0 / (1.0 + static_cast<double>(c.fit.count));
    return e;
  }
  if (c.expected_points > 0 && e.coverage < cfg.min_coverage) {
    e.safety = CellSafety::Unknown;
    e.why = Why::Coverage;
    e.severity = cfg.min_coverage - e.coverage;
    return e;
  }
  // Three sample spacings at the cell's expected density, or the configured limit if larger.
  const double spacing = c.expected_points > 0 ? s / std::sqrt(static_cast<double>(c.expected_points)) : 0.0;
  const double gap_limit = std::max(cfg.max_edge_gap_m, 3.0 * spacing);
  const double gap = edgeGap(c, s, in_view);
  const double slope_ratio = cfg.max_slope_deg > 0 ? c.fit.slope_deg / cfg.max_slope_deg
                                                   : std::numeric_limits<double>::infinity();
  const double rough_ratio = cfg.max_roughness_m > 0 ? c.fit.roughness_m / cfg.max_roughness_m
                                                     : std::numeric_limits<double>::infinity();
  bool steep = c.fit.slope_deg > cfg.max_slope_deg;
  bool rough = c.fit.roughness_m > cfg.max_roughness_m;
  bool within_noise = false;
  CellNoise noise;
  if (steep || rough) {
    // Over a limit: unsafe only by more than the depth noise at this height explains.
    noise = cellNoise(c, s, cfg, dn);
    constexpr double kDeg = M_PI / 180.0;
    const double t = std::tan(std::min(c.fit.slope_deg, 89.9) * kDeg), t_max = std::tan(cfg.max_slope_deg * kDeg);
    const double r = c.fit.roughness_m;
    const bool steep_beyond = steep && t - 3.0 * noise.sigma_t > t_max;
    const bool rough_beyond = rough && r * r - noise.sigma_z_m * noise.sigma_z_m > cfg.max_roughness_m * cfg.max_roughness_m;
    within_noise = !steep_beyond && !rough_beyond;
    steep = steep_beyond;
    rough = rough_beyond;
  }
  if (steep || rough) {
    e.safety = CellSafety::Unsafe;
    // Name the limit exceeded the most.
    if (steep && (!rough || slope_ratio >= rough_ratio)) {
      e.why = Why::Slope;
      e.severity = slope_ratio;
    } else {
      e.why = Why::Roughness;
      e.severity = rough_ratio;
    }
    return e;
  }
  if (gap > gap_limit) {
    e.safety = CellSafety::Unknown;
    e.why = Why::EdgeGap;
    e.edge_gap_m = gap;
    e.edge_gap_limit_m = gap_limit;
    e.severity = gap / std::max(gap_limit, 1e-9);
    return e;
  }
  if (within_noise) {
    e.safety = CellSafety::Unknown;
    e.why = Why::DepthNoise;
    e.depth_noise_m = noise.sigma_z_m;
    e.tilt_noise_deg = std::atan(noise.sigma_t) * 180.0 / M_PI;
    e.height_m = noise.h_m;
    e.severity = std::max(slope_ratio, rough_ratio);
    return e;
  }
  e.safety = CellSafety::Safe;
  return e;
}

std::string describe(const Cell& c, const CellEval& e, const FootprintConfig& cfg) {
  switch (e.why) {
    case Why::Slope:
      return fmt::format("slope {:.1f} deg > {:.1f} in cell ({},{})", c.fit.slope_deg, cfg.max_slope_deg, c.ix, c.iy);
    case Why::Roughness:
      return fmt::format("roughness {:.3f} m > {:.3f} in cell ({},{})", c.fit.roughness_m, cfg.max_roughness_m, c.ix,
                         c.iy);
    case Why::DepthNoise: {
      const bool slope = c.fit.slope_deg > cfg.max_slope_deg;
      const bool rough = c.fit.roughness_m > cfg.max_roughness_m;
      std::string over;
      if (slope) over = fmt::format("slope {:.1f} deg > {:.1f}", c.fit.slope_deg, cfg.max_slope_deg);
      if (rough) {
        over += fmt::format("{}roughness {:.3f} m > {:.3f}", slope ? ", " : "", c.fit.roughness_m, cfg.max_roughness_m);
      }
      return fmt::format("{} within depth noise ({:.3f} m, tilt {:.1f} deg at {:.1f} m) in cell ({},{}): descend to resolve",
                         over, e.depth_noise_m, e.tilt_noise_deg, e.height_m, c.ix, c.iy);
    }
    case Why::FewPoints:
      if (c.fit.count >= 3 && c.fit.count >= static_cast<size_t>(std::max(cfg.min_points_per_cell, 0))) {
        return fmt::format("degenerate points ({}, no plane) in cell ({},{})", c.fit.count, c.ix, c.iy);
      }
      return fmt::format("too few points ({} < {}) in cell ({},{})", c.fit.count, std::max(cfg.min_points_per_cell, 3),
                         c.ix, c.iy);
    case Why::Coverage:
      return fmt::format("coverage {:.2f} < {:.2f} in cell ({},{})", e.coverage, cfg.min_coverage, c.ix, c.iy);
    case Why::EdgeGap:
      return fmt::format("not seen to its edge: points stop {:.2f} m short (> {:.2f}; occluded?) in cell ({},{})",
                         e.edge_gap_m, e.edge_gap_limit_m, c.ix, c.iy);
    case Why::None:
      break;
  }
  return "ok";
}

}  // namespace

StereoVerdict evaluateFootprint(const GridResult& grid, const FootprintConfig& cfg, const InView& in_view,
                                const DepthNoise& noise) {
  StereoVerdict v;
  const size_t n = grid.cells.size();
  v.cells.assign(n, CellSafety::Unknown);
  v.in_footprint.assign(n, false);
  const double s = grid.config.cell_size_m;
  const double half = 0.5 * cfg.size_m + 1e-9;

  std::vector<CellEval> evals(n);
  bool any_footprint = false;
  double min_cov = std::numeric_limits<double>::infinity();
  int worst_unsafe = -1, worst_unknown = -1;
  for (size_t i = 0; i < n; ++i) {
    const Cell& c = grid.cells[i];
    evals[i] = classify(c, cfg, s, in_view, noise);
    v.cells[i] = evals[i].safety;
    const double cx = c.x0_m + 0.5 * s, cy = c.y0_m + 0.5 * s;
    const bool in = std::abs(cx) <= half && std::abs(cy) <= half;
    v.in_footprint[i] = in;
    if (!in) continue;
    any_footprint = true;
    if (c.fit.ok) {
      v.worst_slope_deg = std::max(v.worst_slope_deg, c.fit.slope_deg);
      v.worst_roughness_m = std::max(v.worst_roughness_m, c.fit.roughness_m);
    }
    if (std::isfinite(evals[i].coverage)) min_cov = std::min(min_cov, evals[i].coverage);
    const CellEval& e = evals[i];
    if (e.safety == CellSafety::Unsafe) {
      if (worst_unsafe < 0 || e.severity > evals[static_cast<size_t>(worst_unsafe)].severity) {
        worst_unsafe = static_cast<int>(i);
      }
    } else if (e.safety == CellSafety::Unknown) {
      // Too few points is worse than low coverage, which is worse than depth noise (the one that
      // resolves lower down); within a kind, the larger severity.
      const auto rank = [](const CellEval& x) { return x.why == Why::FewPoints ? 2 : x.why == Why::DepthNoise ? 0 : 1; };
      if (worst_unknown < 0) {
        worst_unknown = static_cast<int>(i);
      } else {
        const CellEval& w = evals[static_cast<size_t>(worst_unknown)];
        if (rank(e) > rank(w) || (rank(e) == rank(w) && e.severity > w.severity)) worst_unknown = static_cast<int>(i);
      }
    }
  }
  v.min_coverage = std::isfinite(min_cov) ? min_cov : std::numeric_limits<double>::quiet_NaN();

  if (!any_footprint) {
    v.safety = CellSafety::Unknown;
    v.reason = "no grid cell centre within the footprint";
  } else if (worst_unsafe >= 0) {
    const auto i = static_cast<size_t>(worst_unsafe);
    v.safety = CellSafety::Unsafe;
    v.reason = describe(grid.cells[i], evals[i], cfg);
  } else if (worst_unknown >= 0) {
    const auto i = static_cast<size_t>(worst_unknown);
    v.safety = CellSafety::Unknown;
    v.reason = describe(grid.cells[i], evals[i], cfg);
    v.resolving = evals[i].why == Why::DepthNoise;  // the worst unknown: so every one is depth noise
  } else {
    v.safety = CellSafety::Safe;
    v.reason = "ok";
  }
  return v;
}

RangeLimit limitToSearchRange(StereoVerdict& v, const GridResult& grid, const PointCloud& cloud,
                              const FootprintConfig& cfg, double fb_px_m, double prior_height_m) {
  RangeLimit out;
  if (!(cloud.search_end_px > 0)) return out;
  if (v.safety == CellSafety::Unsafe) {
    // A cell that is unsafe on its own points inside the range is a real slope or step.
    const double side = grid.config.cell_size_m;
    for (size_t i = 0; i < grid.cells.size() && i < v.cells.size() && i < v.in_footprint.size(); ++i) {
      if (!v.in_footprint[i] || v.cells[i] != CellSafety::Unsafe) continue;
      const Cell& c = grid.cells[i];
      size_t at_end = 0;
      for (const auto& p : cloud.footprint_edge_xy_m) {
        at_end += (p.x() >= c.x0_m && p.x() < c.x0_m + side && p.y() >= c.y0_m && p.y() < c.y0_m + side) ? 1 : 0;
      }
      if (static_cast<double>(at_end) <= cfg.max_range_edge_share * static_cast<double>(c.fit.count)) return out;
    }
  }
  const auto enough = [&](size_t k) { return k >= static_cast<size_t>(std::max(0, cfg.min_points_per_cell)); };
  const double lo = cloud.search_min_px, end = cloud.search_end_px, step = cloud.search_step_px;
  const double n = static_cast<double>(cloud.footprint_points);
  const double near_share = n > 0 ? static_cast<double>(cloud.footprint_near_edge) / n : 0.0;
  const double far_share = n > 0 ? static_cast<double>(cloud.footprint_far_edge) / n : 0.0;
  const auto nearer = [&](const std::string& why) {
    return fmt::format("ground nearer than the disparity range (needs d > {:.0f}; {})", end, why);
  };
  const auto farther = [&](const std::string& why) {
    return fmt::format("ground farther than the disparity range (needs d < {:.0f}; {})", lo, why);
  };
  std::string reason;
  bool is_near = true;
  if (near_share > cfg.max_range_edge_share && enough(cloud.footprint_near_edge) && near_share >= far_share) {
    reason = nearer(fmt::format("{:.0f}% of the footprint's points at its near end", 100 * near_share));
  } else if (far_share > cfg.max_range_edge_share && enough(cloud.footprint_far_edge)) {
    reason = farther(fmt::format("{:.0f}% of the footprint's points at its far end", 100 * far_share));
    is_near = false;
  } else if (std::isfinite(prior_height_m) && prior_height_m > 0 && fb_px_m > 0) {
    const double d = fb_px_m / prior_height_m;
    if (d >= end - 2 * step) {
      reason = nearer(fmt::format("the last height {:.2f} m is d = {:.1f}", prior_height_m, d));
    } else if (lo > 0 && d <= lo + step) {
      reason = farther(fmt::format("the last height {:.2f} m is d = {:.1f}", prior_height_m, d));
      is_near = false;
    }
  }
  if (reason.empty()) return out;
  out.applied = true;
  // A Safe footprint was measured whole and inside the range (no points at an end): its own height
  // stands for the next frame. Anything else cannot place the ground: the range's end does.
  if (v.safety != CellSafety::Safe && fb_px_m > 0) {
    const double d_end = is_near ? end : lo;
    if (d_end > 0) out.implied_height_m = fb_px_m / d_end;
  }
  v.safety = CellSafety::Unknown;
  v.resolving = false;
  v.reason = std::move(reason);
  for (size_t i = 0; i < v.cells.size() && i < v.in_footprint.size(); ++i) {
    if (v.in_footprint[i]) v.cells[i] = CellSafety::Unknown;
  }
  return out;
}

}  // namespace lz::terrain
