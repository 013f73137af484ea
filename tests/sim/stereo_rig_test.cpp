#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/sim/renderer.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/stereo_rig.hpp"

namespace {

using namespace lz::sim;

Eigen::Matrix3d toEigen(const cv::Matx33d& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m(r, c);
  return e;
}

cv::Point2d project(const Eigen::Vector3d& X, const cv::Matx33d& R, const cv::Vec3d& T, const cv::Matx33d& K,
                    const cv::Mat& D) {
  cv::Vec3d rvec;
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point3d> obj{cv::Point3d(X.x(), X.y(), X.z())};
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, rvec, T, K, D, img);
  return img[0];
}

TEST(StereoRig, CalibrationGeometry) {
  RigConfig cfg;
  const lz::StereoCalibration c = rigCalibration(cfg);
  EXPECT_EQ(c.image_size, cv::Size(1280, 720));
  EXPECT_EQ(c.D1.type(), CV_64F);
  EXPECT_EQ(c.D1.cols, 5);
  EXPECT_EQ(c.D1.rows, 1);
  EXPECT_DOUBLE_EQ(c.D1.at<double>(0), cfg.k1);
  EXPECT_DOUBLE_EQ(c.K1(0, 0), 700.0);
  EXPECT_DOUBLE_EQ(c.K2(1, 1), 700.0);
  EXPECT_NE(c.K1(0, 2), c.K2(0, 2));  // principal points differ
  EXPECT_NEAR(std::abs(c.K1(0, 2) - 639.5), 4.0, 1e-12);
  EXPECT_NEAR(c.baseline_m(), 0.12, 1e-12);

  const Eigen::Matrix3d R = toEigen(c.R);
  EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(R).angle() * 180 / M_PI, 0.3, 1e-9);
  // cam1 centre: X_cam1 = R X_cam0 + T = 0  =>  X_cam0 = -R^T T = (baseline, 0, 0).
  const Eigen::Vector3d c1 = -R.transpose() * Eigen::Vector3d(c.T[0], c.T[1], c.T[2]);
  EXPECT_NEAR((c1 - Eigen::Vector3d(0.12, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(StereoRig, BadConfigThrows) {
  RigConfig cfg;
  cfg.focal_px = 0;
  EXPECT_THROW(rigCalibration(cfg), lz::InputError);
  cfg = RigConfig{};
  cfg.baseline_m = -1;
  EXPECT_THROW(rigCalibration(cfg), lz::InputError);
}

TEST(StereoRig, RendererRaysMatchProjectPoints) {
  const lz::StereoCalibration c = rigCalibration(RigConfig{});
  const HeightField world(SceneConfig{});
  const StereoRenderer renderer(c, world, RenderConfig{});
  const cv::Matx33d I = cv::Matx33d::eye();
  const cv::Vec3d zero(0, 0, 0);

  // Pixel -> ray -> point -> projectPoints gives back the pixel, in both cameras (incl. corners).
  const std::vector<cv::Point> pixels{{0, 0}, {1279, 0}, {0, 719}, {1279, 719}, {640, 360}, {100, 600}, {1000, 50}};
  for (const cv::Point& px : pixels) {
    const Eigen::Vector3d r0 = renderer.pixelRay(0, px.x, px.y);
    EXPECT_NEAR(r0.norm(), 1.0, 1e-6);
    const cv::Point2d p0 = project(2.7 * r0, I, zero, c.K1, c.D1);
    EXPECT_NEAR(p0.x, px.x, 2e-3);
    EXPECT_NEAR(p0.y, px.y, 2e-3);

    // cam1's ray, taken to cam0 coordinates, projects through the calibration (R, T, K2, D2).
    const Eigen::Vector3d r1 = renderer.pixelRay(1, px.x, px.y);
    const Eigen::Vector3d X1 = 3.1 * r1;
    const Eigen::Matrix3d R = toEigen(c.R);
    const Eigen::Vector3d T(c.T[0], c.T[1], c.T[2]);
    const Eigen::Vector3d X0 = R.transpose() * (X1 - T);
    const cv::Point2d p1 = project(X0, c.R, c.T, c.K2, c.D2);
    EXPECT_NEAR(p1.x, px.x, 2e-3);
    EXPECT_NEAR(p1.y, px.y, 2e-3);
  }

  // A random point in front of the rig: projectPoints' pixel in cam0 has a ray pointing at it.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> xy(-1.2, 1.2), z(2.0, 5.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d X(xy(rng), 0.55 * xy(rng), z(rng));
    const cv::Point2d p = project(X, I, zero, c.K1, c.D1);
    const int u = static_cast<int>(std::lround(p.x)), v = static_cast<int>(std::lround(p.y));
    if (u < 0 || v < 0 || u >= 1280 || v >= 720) continue;
    const double ang = std::acos(std::min(1.0, renderer.pixelRay(0, u, v).dot(X.normalized())));
    EXPECT_LT(ang, 0.75 / 700.0);  // within a pixel's half-diagonal
  }
}

}  // namespace
