#pragma once
// A gravity-aligned point cloud in the level frame (metres, origin at the camera, z up).
#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace lz::terrain {

struct PointCloud {
  std::vector<Eigen::Vector3f> points_level;  ///< only from valid disparities
  /// Points per square metre that a fully valid map would give at height z below the camera:
  /// density(z) = expected_density_k / z^2 (pixels per m^2 at 1 m, divided by the stride^2).
  double expected_density_k = 0;
  /// Median height of the footprint's points below the camera (level frame, -z); NaN without points.
  double footprint_median_height_m = std::nan("");
  /// The footprint's points, and of those the ones at an end of the disparity range searched there
  /// (Disparity::search_*): within two search steps of its near end (d >= end - 2 steps: BM clamps
  /// anything nearer to end - 1), or within one of its far end when that end is above 0 (a band).
  /// Such a point may stand for ground the search cannot see; the verdict does not trust it.
  size_t footprint_points = 0;
  size_t footprint_near_edge = 0;
  size_t footprint_far_edge = 0;
  /// Where those points at an end lie (level frame x, y, metres): which cells they fall in.
  std::vector<Eigen::Vector2f> footprint_edge_xy_m;
  /// The range searched, full-resolution pixels: [search_min_px, search_end_px); end 0 = unknown.
  double search_min_px = 0;
  double search_end_px = 0;
  double search_step_px = 1;
};

}  // namespace lz::terrain
