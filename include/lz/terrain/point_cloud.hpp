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
};

}  // namespace lz::terrain
