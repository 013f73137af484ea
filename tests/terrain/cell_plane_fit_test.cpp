#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "lz/terrain/cell_plane_fit.hpp"

namespace {

using lz::terrain::CellPlaneFit;
using lz::terrain::PlaneFitResult;

constexpr double kDeg = M_PI / 180.0;

struct PlaneCase {
  double slope_deg;
  double azimuth_deg;  // direction of steepest ascent in x, y
  double sigma_m;      // noise along the normal
  Eigen::Vector3d origin;
};

/// Points of the plane through origin with the given slope, cell-sized spread, noise along the normal.
CellPlaneFit fitPlane(const PlaneCase& pc, int n, uint64_t seed, Eigen::Vector3d* normal_out = nullptr) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  std::normal_distribution<double> g(0.0, 1.0);
  const double s = std::tan(pc.slope_deg * kDeg);
  const double a = s * std::cos(pc.azimuth_deg * kDeg), b = s * std::sin(pc.azimuth_deg * kDeg);
  const Eigen::Vector3d normal = Eigen::Vector3d(-a, -b, 1).normalized();
  if (normal_out) *normal_out = normal;
  CellPlaneFit fit;
  for (int i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    const Eigen::Vector3d p = pc.origin + Eigen::Vector3d(x, y, a * x + b * y) + normal * (pc.sigma_m * g(rng));
    fit.add(p.x(), p.y(), p.z());
  }
  return fit;
}

TEST(CellPlaneFit, RecoversSlopeAndRoughnessOfNoisyTiltedPlanes) {
  const PlaneCase cases[] = {
      {0.0, 0.0, 0.01, {0.0, 0.0, -3.0}},   {5.0, 30.0, 0.005, {0.7, -0.2, -2.0}},
      {20.0, 135.0, 0.02, {-1.2, 0.3, -5.0}}, {35.0, -60.0, 0.01, {0.2, 1.1, -1.5}},
      {12.0, 200.0, 0.03, {250.0, -180.0, 40.0}},  // far from the origin: precision of the moments
  };
  uint64_t seed = 1;
  for (const PlaneCase& pc : cases) {
    Eigen::Vector3d normal;
    const CellPlaneFit acc = fitPlane(pc, 2000, seed++, &normal);
    const PlaneFitResult r = acc.fit();
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.count, 2000u);
    EXPECT_NEAR(r.slope_deg, pc.slope_deg, 0.5) << "slope case " << pc.slope_deg;
    EXPECT_NEAR(r.roughness_m, pc.sigma_m, 0.15 * pc.sigma_m) << "slope case " << pc.slope_deg;
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
    EXPECT_GE(r.normal.z(), 0.0);
    EXPECT_LT(std::acos(std::min(1.0, r.normal.dot(normal))) / kDeg, 0.5);
    EXPECT_NEAR(r.mean_z_m, pc.origin.z(), 0.05);
    EXPECT_NEAR(r.heightAt(r.centroid_m.x() + 0.1, r.centroid_m.y()),
                r.centroid_m.z() - 0.1 * r.normal.x() / r.normal.z(), 1e-12);
  }
}

TEST(CellPlaneFit, ExactPlaneHasZeroRoughness) {
  CellPlaneFit f;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      const double x = 0.05 * i, y = 0.05 * j;
      f.add(x, y, -2.0 + 0.3 * x - 0.1 * y);
    }
  }
  const PlaneFitResult r = f.fit();
  ASSERT_TRUE(r.ok);
  EXPECT_LT(r.roughness_m, 1e-6);
  EXPECT_NEAR(r.slope_deg, std::atan(std::hypot(0.3, 0.1)) / kDeg, 1e-6);
  EXPECT_NEAR(r.heightAt(1.0, 2.0), -2.0 + 0.3 - 0.2, 1e-9);
}

TEST(CellPlaneFit, TooFewOrCollinearPointsDoNotFit) {
  CellPlaneFit empty;
  EXPECT_FALSE(empty.fit().ok);
  EXPECT_EQ(empty.fit().count, 0u);

  CellPlaneFit two;
  two.add(0, 0, -1);
  two.add(0.1, 0.2, -1);
  EXPECT_FALSE(two.fit().ok);
  EXPECT_EQ(two.fit().count, 2u);

  CellPlaneFit line;  // many points on one 3D line
  for (int i = 0; i < 100; ++i) line.add(0.3 + 0.01 * i, -0.2 + 0.02 * i, -3.0 + 0.005 * i);
  EXPECT_FALSE(line.fit().ok);
  EXPECT_EQ(line.fit().count, 100u);

  CellPlaneFit same;  // one spot in x, y (a vertical line)
  for (int i = 0; i < 10; ++i) same.add(0.1, 0.1, -3.0 + 0.01 * i);
  EXPECT_FALSE(same.fit().ok);

  line.add(0.3, 0.5, -3.0);  // one point off the line makes it a plane
  EXPECT_TRUE(line.fit().ok);
}

void expectSameFit(const PlaneFitResult& a, const PlaneFitResult& b) {
  ASSERT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.count, b.count);
  EXPECT_NEAR(a.slope_deg, b.slope_deg, 1e-9);
  EXPECT_NEAR(a.roughness_m, b.roughness_m, 1e-9);
  EXPECT_NEAR(a.mean_z_m, b.mean_z_m, 1e-9);
  EXPECT_LT((a.normal - b.normal).norm(), 1e-9);
  EXPECT_LT((a.centroid_m - b.centroid_m).norm(), 1e-9);
}

TEST(CellPlaneFit, MergeEqualsFittingTheUnion) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  std::normal_distribution<double> g(0.0, 0.02);
  CellPlaneFit a, b(Eigen::Vector3d(0.9, -0.4, -2.5)), all, empty;
  for (int i = 0; i < 500; ++i) {
    // Two halves of one rough surface with different reference points.
    const double x = u(rng), y = u(rng);
    const double z = -3.0 + 0.2 * x + 0.05 * y + g(rng) + (i % 2 ? 0.03 : -0.03);
    (i < 200 ? a : b).add(x + 0.5, y - 0.2, z);
    all.add(x + 0.5, y - 0.2, z);
  }
  CellPlaneFit ab = a;
  ab.merge(b);
  expectSameFit(ab.fit(), all.fit());
  CellPlaneFit ba = b;
  ba.merge(a);
  expectSameFit(ba.fit(), all.fit());
  // Merging into or from an empty accumulator.
  CellPlaneFit e = empty;
  e.merge(all);
  expectSameFit(e.fit(), all.fit());
  CellPlaneFit f = all;
  f.merge(empty);
  expectSameFit(f.fit(), all.fit());
  EXPECT_EQ(ab.count(), 500u);
}

}  // namespace
