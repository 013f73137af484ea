#include "lz/core/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace lz {

Eigen::Matrix3d levelFromWorldCam(const Eigen::Matrix3d& R_world_cam) {
  const Eigen::Vector3d z(0, 0, 1);
  Eigen::Vector3d x = R_world_cam.col(0);
  x.z() = 0;
  if (x.norm() < 1e-6) {
    x = R_world_cam.col(1);
    x.z() = 0;
  }
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R_world_level;
  R_world_level.col(0) = x;
  R_world_level.col(1) = y;
  R_world_level.col(2) = z;
  return R_world_level.transpose() * R_world_cam;
}

Eigen::Matrix3d levelFromRect(const Eigen::Quaterniond& q_world_cam0, const Eigen::Matrix3d& R_cam0_rect) {
  return levelFromWorldCam(q_world_cam0.normalized().toRotationMatrix()) * R_cam0_rect;
}

double tiltErrorDeg(const Eigen::Matrix3d& R_world_a, const Eigen::Matrix3d& R_world_b) {
  // Gravity "up" seen in each body frame.
  const Eigen::Vector3d up_a = R_world_a.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_b = R_world_b.transpose() * Eigen::Vector3d::UnitZ();
  const double c = std::clamp(up_a.dot(up_b), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

}  // namespace lz
