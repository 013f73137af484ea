#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "lz/core/geometry.hpp"

namespace {

Eigen::Matrix3d downCam() {
  Eigen::Matrix3d R;  // cam x = world x, cam y = world -y, cam z = world -z
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return R;
}

TEST(Geometry, LevelFrameRemovesTiltKeepsHeading) {
  const Eigen::Matrix3d tilt =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(-0.04, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Eigen::Matrix3d R_world_cam = tilt * downCam();
  const Eigen::Matrix3d R_level_cam = lz::levelFromWorldCam(R_world_cam);
  // A point straight down in the world lands straight down in the level frame.
  const Eigen::Vector3d down_world(0, 0, -1);
  const Eigen::Vector3d in_cam = R_world_cam.transpose() * down_world;
  const Eigen::Vector3d in_level = R_level_cam * in_cam;
  EXPECT_NEAR(in_level.z(), -1.0, 1e-12);
  // The level x axis is the camera x axis flattened: its y component in the level frame is zero.
  const Eigen::Vector3d camx_level = R_level_cam.col(0);
  EXPECT_NEAR(camx_level.y(), 0.0, 1e-12);
  EXPECT_GT(camx_level.x(), 0.9);
  EXPECT_NEAR(R_level_cam.determinant(), 1.0, 1e-12);
}

TEST(Geometry, TiltErrorIgnoresYaw) {
  const Eigen::Matrix3d a = downCam();
  const Eigen::Matrix3d b = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * a;
  EXPECT_NEAR(lz::tiltErrorDeg(a, b), 0.0, 1e-9);
  const Eigen::Matrix3d c = Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix() * a;
  EXPECT_NEAR(lz::tiltErrorDeg(a, c), 2.0, 1e-9);
}

}  // namespace
