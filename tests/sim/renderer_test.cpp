#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>

#include "lz/sim/renderer.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/stereo_rig.hpp"

namespace {

using namespace lz::sim;

Eigen::Matrix3d lookDown() {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return R;
}

Pose poseAt(double x, double y, double z, const Eigen::Matrix3d& tilt = Eigen::Matrix3d::Identity()) {
  Pose p;
  p.R_world_body = tilt * lookDown();
  p.p_world_body = Eigen::Vector3d(x, y, z);
  return p;
}

RigConfig smallRig() {
  RigConfig r;
  r.width = 320;
  r.height = 240;
  r.focal_px = 200;
  return r;
}

TEST(Renderer, DepthOfFlatGroundIsTheAltitude) {
  SceneConfig sc;
  sc.ground_z_m = 0.3;
  const HeightField world(sc);
  const lz::StereoCalibration c = rigCalibration(smallRig());
  const StereoRenderer r(c, world, RenderConfig{});
  const cv::Matx33d K(250, 0, 159.5, 0, 250, 119.5, 0, 0, 1);
  const double h = 2.5;
  const cv::Mat depth = r.renderDepth(poseAt(0.1, 0.2, 0.3 + h), K, cv::Matx33d::eye(), cv::Size(320, 240));
  ASSERT_EQ(depth.type(), CV_32F);
  EXPECT_NEAR(depth.at<float>(120, 160), h, 0.01 * h);
  EXPECT_NEAR(depth.at<float>(0, 0), h, 1e-4);  // a level camera over a level plane: z-depth is constant

  // Tilted camera: the depth along the optical axis is h / cos(tilt).
  const double tilt = 10 * M_PI / 180;
  const Eigen::Matrix3d Rt = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const cv::Mat d2 = r.renderDepth(poseAt(0, 0, 0.3 + h, Rt), cv::Matx33d(250, 0, 160, 0, 250, 120, 0, 0, 1),
                                   cv::Matx33d::eye(), cv::Size(321, 241));
  EXPECT_NEAR(d2.at<float>(120, 160), h / std::cos(tilt), 1e-4);

  // R_cam0_cam rotates the virtual camera: the same tilt expressed through R_cam0_cam.
  const Eigen::Matrix3d R_cam0_cam = lookDown().transpose() * Rt * lookDown();
  cv::Matx33d Rc;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Rc(i, j) = R_cam0_cam(i, j);
  const cv::Mat d3 = r.renderDepth(poseAt(0, 0, 0.3 + h), cv::Matx33d(250, 0, 160, 0, 250, 120, 0, 0, 1), Rc,
                                   cv::Size(321, 241));
  EXPECT_NEAR(d3.at<float>(120, 160), h / std::cos(tilt), 1e-4);
}

TEST(Renderer, DepthSeesTheBox) {
  SceneConfig sc;
  sc.type = "box";
  const HeightField world(sc);
  const StereoRenderer r(rigCalibration(smallRig()), world, RenderConfig{});
  const cv::Mat depth = r.renderDepth(poseAt(0, 0, 2.0), cv::Matx33d(200, 0, 159.5, 0, 200, 119.5, 0, 0, 1),
                                      cv::Matx33d::eye(), cv::Size(320, 240));
  EXPECT_NEAR(depth.at<float>(120, 160), 1.7, 1e-5);
  EXPECT_NEAR(depth.at<float>(120, 10), 2.0, 1e-5);
}

TEST(Renderer, ImagesAreDeterministicBySeedAndTextured) {
  const HeightField world(SceneConfig{});
  const lz::StereoCalibration c = rigCalibration(smallRig());
  const StereoRenderer r(c, world, RenderConfig{});
  const Pose p = poseAt(0.0, 0.0, 3.0);
  cv::Mat l1, r1, l2, r2, l3, r3;
  r.render(p, 11, l1, r1);
  r.render(p, 11, l2, r2);
  r.render(p, 12, l3, r3);
  ASSERT_EQ(l1.type(), CV_8UC1);
  ASSERT_EQ(l1.size(), c.image_size);
  ASSERT_EQ(r1.size(), c.image_size);
  EXPECT_EQ(cv::norm(l1, l2, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(r1, r2, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(l1, l3, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(r1, r3, cv::NORM_L1), 0.0);
  // Noise is about sigma: the difference of two noise draws has std sqrt(2) * 1.5.
  cv::Mat diff;
  cv::subtract(l1, l3, diff, cv::noArray(), CV_32F);
  cv::Scalar m, s;
  cv::meanStdDev(diff, m, s);
  EXPECT_NEAR(s[0], std::sqrt(2.0) * 1.5, 0.4);
  // Left and right differ (parallax) but have similar brightness and strong texture.
  cv::Scalar ml, sl;
  cv::meanStdDev(l1, ml, sl);
  EXPECT_GT(sl[0], 20.0);
  EXPECT_GT(ml[0], 60.0);
  EXPECT_LT(ml[0], 200.0);
  EXPECT_GT(cv::norm(l1, r1, cv::NORM_L1), 0.0);

  // A different texture seed renders a different scene.
  SceneConfig sc2;
  sc2.seed = 99;
  const HeightField world2(sc2);
  const StereoRenderer rr(c, world2, RenderConfig{});
  cv::Mat l4, r4;
  rr.render(p, 11, l4, r4);
  EXPECT_GT(cv::norm(l1, l4, cv::NORM_L1) / l1.total(), 10.0);
}

TEST(Renderer, NoNoiseIsExactlyRepeatableAcrossSeeds) {
  const HeightField world(SceneConfig{});
  RenderConfig rc;
  rc.noise_sigma = 0;
  const StereoRenderer r(rigCalibration(smallRig()), world, rc);
  cv::Mat a, b, c, d;
  r.render(poseAt(0, 0, 2), 1, a, b);
  r.render(poseAt(0, 0, 2), 2, c, d);
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(b, d, cv::NORM_INF), 0.0);
}

TEST(Renderer, TexturelessPatchRendersFlat) {
  SceneConfig sc;
  sc.type = "textureless";
  const HeightField world(sc);
  RenderConfig rc;
  rc.noise_sigma = 0;
  const StereoRenderer r(rigCalibration(smallRig()), world, rc);
  cv::Mat l, rr;
  r.render(poseAt(0, 0, 2), 1, l, rr);
  // The patch is 4 m wide; at 2 m with f = 200 the whole image sees it.
  cv::Scalar m, s;
  cv::meanStdDev(l, m, s);
  EXPECT_LT(s[0], 1.0);
}

}  // namespace
