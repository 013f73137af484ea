#include "lz/terrain/footprint_region.hpp"

#include <cmath>

namespace lz::terrain {

std::vector<cv::Point2f> footprintRegion(const cv::Matx33d& K_rect, const Eigen::Matrix3d& R_level_rect, double height_m,
                                         double half_side_m) {
  std::vector<cv::Point2f> out;
  if (!(std::isfinite(height_m) && height_m > 0 && std::isfinite(half_side_m) && half_side_m > 0)) return out;
  const Eigen::Matrix3d R_rect_level = R_level_rect.transpose();
  const double a = half_side_m;
  const Eigen::Vector3d corners[4] = {{-a, -a, -height_m}, {a, -a, -height_m}, {a, a, -height_m}, {-a, a, -height_m}};
  for (const Eigen::Vector3d& c : corners) {
    const Eigen::Vector3d p = R_rect_level * c;
    if (!(p.z() > 1e-3)) return {};
    const double u = K_rect(0, 0) * p.x() / p.z() + K_rect(0, 1) * p.y() / p.z() + K_rect(0, 2);
    const double v = K_rect(1, 1) * p.y() / p.z() + K_rect(1, 2);
    if (!(std::abs(u) < 1e6 && std::abs(v) < 1e6)) return {};
    out.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  return out;
}

}  // namespace lz::terrain
