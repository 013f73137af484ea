#include "lz/terrain/cell_plane_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace lz::terrain {

CellPlaneFit::CellPlaneFit(const Eigen::Vector3d& reference)
    : has_ref_(true), rx_(reference.x()), ry_(reference.y()), rz_(reference.z()) {}

void CellPlaneFit::add(double x, double y, double z) {
  if (!has_ref_) {
    has_ref_ = true;
    rx_ = x;
    ry_ = y;
    rz_ = z;
  }
  const double dx = x - rx_, dy = y - ry_, dz = z - rz_;
  ++n_;
  sx_ += dx;
  sy_ += dy;
  sz_ += dz;
  sxx_ += dx * dx;
  syy_ += dy * dy;
  sxy_ += dx * dy;
  sxz_ += dx * dz;
  syz_ += dy * dz;
  szz_ += dz * dz;
}

void CellPlaneFit::merge(const CellPlaneFit& o) {
  if (o.n_ == 0) return;
  if (!has_ref_) {
    // Adopt the other's reference (and sums) when this accumulator has neither.
    *this = o;
    return;
  }
  // Re-express the other's sums about our reference: p - r = (p - r_o) + d, d = r_o - r.
  const double dx = o.rx_ - rx_, dy = o.ry_ - ry_, dz = o.rz_ - rz_;
  const double m = static_cast<double>(o.n_);
  sx_ += o.sx_ + m * dx;
  sy_ += o.sy_ + m * dy;
  sz_ += o.sz_ + m * dz;
  sxx_ += o.sxx_ + 2 * dx * o.sx_ + m * dx * dx;
  syy_ += o.syy_ + 2 * dy * o.sy_ + m * dy * dy;
  sxy_ += o.sxy_ + dx * o.sy_ + dy * o.sx_ + m * dx * dy;
  sxz_ += o.sxz_ + dx * o.sz_ + dz * o.sx_ + m * dx * dz;
  syz_ += o.syz_ + dy * o.sz_ + dz * o.sy_ + m * dy * dz;
  szz_ += o.szz_ + 2 * dz * o.sz_ + m * dz * dz;
  n_ += o.n_;
}

PlaneFitResult CellPlaneFit::fit() const {
  PlaneFitResult r;
  r.count = n_;
  if (n_ == 0) return r;
  const double n = static_cast<double>(n_);
  const double mx = sx_ / n, my = sy_ / n, mz = sz_ / n;
  r.mean_z_m = rz_ + mz;
  r.centroid_m = Eigen::Vector3d(rx_ + mx, ry_ + my, rz_ + mz);
  if (n_ < 3) return r;

  // Centred moments: the normal equations of z = a x + b y + c reduce to a 2x2 system once the
  // centroid is removed (c then follows from the centroid).
  const double cxx = sxx_ - sx_ * mx, cyy = syy_ - sy_ * my, cxy = sxy_ - sx_ * my;
  const double cxz = sxz_ - sx_ * mz, cyz = syz_ - sy_ * mz, czz = szz_ - sz_ * mz;
  Eigen::Matrix2d A;
  A << cxx, cxy, cxy, cyy;
  const double det = cxx * cyy - cxy * cxy;
  const double tr = cxx + cyy;
  // Degenerate: all points (nearly) on a line or at one spot in x, y.
  if (!(tr > 0) || !(det > 1e-10 * tr * tr) || !std::isfinite(det)) return r;
  const Eigen::Vector2d ab = A.ldlt().solve(Eigen::Vector2d(cxz, cyz));
  const double a = ab.x(), b = ab.y();
  if (!std::isfinite(a) || !std::isfinite(b)) return r;

  const double rss = std::max(0.0, czz - a * cxz - b * cyz);  // vertical residual sum of squares
  const double g = std::sqrt(1.0 + a * a + b * b);
  r.normal = Eigen::Vector3d(-a, -b, 1.0) / g;
  r.slope_deg = std::atan(std::sqrt(a * a + b * b)) * 180.0 / M_PI;
  r.roughness_m = std::sqrt(rss / n) / g;  // vertical RMS * cos(slope) = perpendicular RMS
  r.ok = true;
  return r;
}

}  // namespace lz::terrain
