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
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  ///< mean point; the plane passes through it
  /// Height of the fitted plane at (x, y) (meaningful when ok).
  double heightAt(double x, double y) const {
    return centroid_m.z() - (normal.x() * (x - centroid_m.x()) + normal.y() * (y - centroid_m.y())) / normal.z();
  }
};

class CellPlaneFit {
 public:
  /// Moments are taken about the first point added.
  CellPlaneFit() = default;
  /// Moments are taken about a fixed reference (e.g. the cell centre) to keep precision.
  explicit CellPlaneFit(const Eigen::Vector3d& reference);
  void add(double x, double y, double z);
  /// Adds the points of another accumulator (any reference point): the result equals fitting the union.
  void merge(const CellPlaneFit& other);
  size_t count() const { return n_; }
  PlaneFitResult fit() const;

 private:
  size_t n_ = 0;
  // Sums of (p - ref) terms, taken about ref to keep precision.
  bool has_ref_ = false;
  double rx_ = 0, ry_ = 0, rz_ = 0;
  double sx_ = 0, sy_ = 0, sz_ = 0, sxx_ = 0, syy_ = 0, sxy_ = 0, sxz_ = 0, syz_ = 0, szz_ = 0;
};

}  // namespace lz::terrain
