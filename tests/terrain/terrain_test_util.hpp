#pragma once
// Synthetic level-frame clouds for the terrain tests.
#include <Eigen/Core>
#include <functional>
#include <random>

#include "lz/terrain/point_cloud.hpp"

namespace lz::terrain::test {

/// Uniform random points over [-half, half]^2 at density points_per_m2, z = height(x, y) + noise.
/// keep(x, y) == false drops a point.
inline PointCloud makeCloud(const std::function<double(double, double)>& height, double points_per_m2,
                            double noise_sigma_m, uint64_t seed, double half_m = 1.5,
                            const std::function<bool(double, double)>& keep = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-half_m, half_m);
  std::normal_distribution<double> g(0.0, noise_sigma_m > 0 ? noise_sigma_m : 1.0);
  PointCloud c;
  const auto n = static_cast<size_t>(points_per_m2 * 4.0 * half_m * half_m);
  c.points_level.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    if (keep && !keep(x, y)) continue;
    const double z = height(x, y) + (noise_sigma_m > 0 ? g(rng) : 0.0);
    c.points_level.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  }
  return c;
}

}  // namespace lz::terrain::test
