#pragma once
// Least-squares plane z = a x + b y + c over the points of one cell, from running moments
// (one pass, O(1) memory, Eigen fixed-size). Single-threaded; cheap to copy.
#include <Eigen/Core>
#include <cstddef>

namespace lz::terrain {

struct PlaneFitResult {
  bool ok = false;                         ///< false: fewer than 3 points or degenerate spread
  size_t count = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, z >= 0
  double slope_deg = 0;                    ///< angle between normal and vertical
  double roughness_m = 0;                  ///< RMS perpendicular residual
  double mean_z_m = 0;                     ///< mean height of the points
};

class CellPlaneFit {
 public:
  void add(double x, double y, double z);
  void merge(const CellPlaneFit& other);
  size_t count() const { return n_; }
  PlaneFitResult fit() const;

 private:
  size_t n_ = 0;
  // Sums are taken about the first point to keep precision.
  bool has_ref_ = false;
  double rx_ = 0, ry_ = 0, rz_ = 0;
  double sx_ = 0, sy_ = 0, sz_ = 0, sxx_ = 0, syy_ = 0, sxy_ = 0, sxz_ = 0, syz_ = 0, szz_ = 0;
};

}  // namespace lz::terrain
