// The footprint as a polygon in the rectified image: a nadir camera sees a centred square of side
// f * size / height; a tilted one sees it shifted the other way, and behind the camera it is empty.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "lz/terrain/footprint_region.hpp"

namespace {

using lz::terrain::footprintRegion;

// Level frame z up; rectified camera z forward. Looking straight down: rect z = -level z, and
// rect x = level x, rect y = -level y (a right-handed flip about x).
Eigen::Matrix3d nadir() { return Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix(); }

const cv::Matx33d kK(700, 0, 640, 0, 700, 360, 0, 0, 1);

TEST(FootprintRegion, NadirCameraSeesACentredSquare) {
  const auto q = footprintRegion(kK, nadir(), 2.0, 0.5);
  ASSERT_EQ(q.size(), 4u);
  float u0 = 1e9f, u1 = -1e9f, v0 = 1e9f, v1 = -1e9f;
  for (const auto& p : q) {
    u0 = std::min(u0, p.x);
    u1 = std::max(u1, p.x);
    v0 = std::min(v0, p.y);
    v1 = std::max(v1, p.y);
  }
  EXPECT_NEAR(u1 - u0, 700.0 * 1.0 / 2.0, 1e-3);  // f * side / height
  EXPECT_NEAR(v1 - v0, 350.0, 1e-3);
  EXPECT_NEAR(0.5 * (u0 + u1), 640.0, 1e-3);
  EXPECT_NEAR(0.5 * (v0 + v1), 360.0, 1e-3);
  // Half the height, twice the size.
  const auto lower = footprintRegion(kK, nadir(), 1.0, 0.5);
  ASSERT_EQ(lower.size(), 4u);
  EXPECT_NEAR(std::abs(lower[1].x - lower[0].x), 700.0, 1e-3);
}

TEST(FootprintRegion, TiltMovesTheSquareAndNonsenseGivesNothing) {
  // Camera rolled 10 degrees about its x axis: the ground point under it moves in image v.
  const Eigen::Matrix3d tilt = nadir() * Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto q = footprintRegion(kK, tilt, 2.0, 0.5);
  ASSERT_EQ(q.size(), 4u);
  const double vc = 0.25 * (q[0].y + q[1].y + q[2].y + q[3].y);
  EXPECT_GT(std::abs(vc - 360.0), 100.0);  // ~ f tan(10 deg) = 123 px
  EXPECT_TRUE(footprintRegion(kK, nadir(), 0.0, 0.5).empty());
  EXPECT_TRUE(footprintRegion(kK, nadir(), std::nan(""), 0.5).empty());
  EXPECT_TRUE(footprintRegion(kK, nadir(), 2.0, -1.0).empty());
  // Looking up (identity: rect z = level z, the ground is behind the camera).
  EXPECT_TRUE(footprintRegion(kK, Eigen::Matrix3d::Identity(), 2.0, 0.5).empty());
}

}  // namespace
