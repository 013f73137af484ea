#include "lz/sim/ground_truth.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "lz/core/error.hpp"
#include "lz/core/geometry.hpp"

namespace lz::sim {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct CellFit {
  double slope_deg = 0;
  double roughness_m = 0;
};

/// Least-squares plane z = a x + b y + c (solved about the sample centroid for conditioning);
/// slope = angle of the normal from vertical, roughness = RMS perpendicular residual.
CellFit fitPlane(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d q = p - mean;
    A(0, 0) += q.x() * q.x();
    A(0, 1) += q.x() * q.y();
    A(1, 1) += q.y() * q.y();
    rhs += q.z() * q.head<2>();
  }
  A(1, 0) = A(0, 1);
  const Eigen::Vector2d ab = A.ldlt().solve(rhs);
  double ss = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = p - mean;
    const double r = q.z() - ab.dot(q.head<2>());
    ss += r * r;
  }
  const double norm = std::sqrt(1.0 + ab.squaredNorm());
  CellFit f;
  f.slope_deg = std::acos(1.0 / norm) * kRadToDeg;
  f.roughness_m = std::sqrt(ss / static_cast<double>(pts.size())) / norm;
  return f;
}

}  // namespace

FrameTruth footprintTruth(const HeightField& world, const Pose& T_world_cam0,
                          const FootprintSpec& spec) {
  if (!(spec.size_m > 0) || !(spec.cell_size_m > 0) || spec.cell_size_m > spec.size_m + 1e-12) {
    throw InputError("footprint", "sim.footprint.size_m", "size_m >= cell_size_m > 0");
  }
  if (spec.samples_per_cell < 2) {
    throw InputError("footprint", "sim.footprint.samples_per_cell", ">= 2");
  }
  const Eigen::Matrix3d& R_wc = T_world_cam0.R_world_body;
  const Eigen::Vector3d& c = T_world_cam0.p_world_body;
  // R_world_level = R_world_cam R_cam_level; its z column is world z, so level x-y map to world x-y.
  const Eigen::Matrix3d R_world_level = R_wc * levelFromWorldCam(R_wc).transpose();
  const Eigen::Matrix2d R_xy = R_world_level.topLeftCorner<2, 2>();

  const int n_cells = std::max(1, static_cast<int>(std::lround(spec.size_m / spec.cell_size_m)));
  const double cell = spec.size_m / n_cells;
  const int S = spec.samples_per_cell;

  FrameTruth truth;
  truth.altitude_m = c.z() - world.height(c.x(), c.y());
  double worst_slope = 0, worst_rough = 0;
  bool safe = true, textured = true, nonrigid = false;
  std::vector<Eigen::Vector3d> pts(static_cast<size_t>(S) * static_cast<size_t>(S));
  for (int ci = 0; ci < n_cells; ++ci) {
    for (int cj = 0; cj < n_cells; ++cj) {
      const double x0 = -0.5 * spec.size_m + ci * cell;
      const double y0 = -0.5 * spec.size_m + cj * cell;
      size_t k = 0;
      for (int a = 0; a < S; ++a) {
        for (int b = 0; b < S; ++b) {
          const Eigen::Vector2d xy_level(x0 + (a + 0.5) * cell / S, y0 + (b + 0.5) * cell / S);
          const Eigen::Vector2d xy_world = c.head<2>() + R_xy * xy_level;
          if (world.textureless(xy_world.x(), xy_world.y())) textured = false;
          if (world.nonrigid(xy_world.x(), xy_world.y())) nonrigid = true;
          // Level frame: origin at the camera, z up (same scale as world z).
          pts[k++] = Eigen::Vector3d(xy_level.x(), xy_level.y(),
                                     world.height(xy_world.x(), xy_world.y()) - c.z());
        }
      }
      const CellFit f = fitPlane(pts);
      worst_slope = std::max(worst_slope, f.slope_deg);
      worst_rough = std::max(worst_rough, f.roughness_m);
      if (f.slope_deg > spec.max_slope_deg || f.roughness_m > spec.max_roughness_m) safe = false;
    }
  }
  // A non-rigid surface (water, a tree crown) is unsafe whatever its geometry.
  truth.footprint_safe = safe && !nonrigid ? 1 : 0;
  truth.nonrigid = nonrigid ? 1 : 0;
  truth.max_slope_deg = worst_slope;
  truth.max_roughness_m = worst_rough;
  truth.textured = textured ? 1 : 0;
  return truth;
}

}  // namespace lz::sim
