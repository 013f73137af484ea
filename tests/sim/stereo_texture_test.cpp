#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "lz/sim/renderer.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/stereo_rig.hpp"

namespace {

// Rectifies a rendered pair with plain OpenCV (independent of lz::stereo); R1 and P1 are the left
// rectification rotation and projection.
void rectifyWithOpenCv(const lz::StereoCalibration& calib, const cv::Mat& left, const cv::Mat& right, cv::Mat& rl,
                       cv::Mat& rr, cv::Mat& R1, cv::Mat& P1) {
  cv::Mat R2, P2, Q;
  cv::stereoRectify(calib.K1, calib.D1, calib.K2, calib.D2, calib.image_size, calib.R, calib.T, R1, R2, P1,
                    P2, Q, cv::CALIB_ZERO_DISPARITY, 0);
  cv::Mat m1x, m1y, m2x, m2y;
  cv::initUndistortRectifyMap(calib.K1, calib.D1, R1, P1, calib.image_size, CV_32FC1, m1x, m1y);
  cv::initUndistortRectifyMap(calib.K2, calib.D2, R2, P2, calib.image_size, CV_32FC1, m2x, m2y);
  cv::remap(left, rl, m1x, m1y, cv::INTER_LINEAR);
  cv::remap(right, rr, m2x, m2y, cv::INTER_LINEAR);
}


using namespace lz::sim;

Pose levelPose(double alt) {
  Pose p;
  p.R_world_body << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  p.p_world_body = Eigen::Vector3d(0.1, -0.2, alt);
  return p;
}

struct BmResult {
  double valid_fraction = 0;
  double median_disp = 0;
  double expected_disp = 0;
};

/// One flat world and renderer for the altitude sweeps (construction dominates otherwise).
struct FlatRig {
  lz::StereoCalibration calib = rigCalibration(RigConfig{});
  HeightField world{SceneConfig{}};
  StereoRenderer renderer{calib, world, RenderConfig{}};
};
const FlatRig& flatRig() {
  static const FlatRig rig;
  return rig;
}

BmResult matchFlat(double alt) {
  const lz::StereoCalibration& calib = flatRig().calib;
  const StereoRenderer& renderer = flatRig().renderer;
  cv::Mat left, right;
  renderer.render(levelPose(alt), 7, left, right);

  cv::Mat R1, P1, rl, rr;
  rectifyWithOpenCv(calib, left, right, rl, rr, R1, P1);
  cv::Mat disp;
  cv::StereoBM::create(96, 15)->compute(rl, rr, disp);

  const cv::Rect centre(calib.image_size.width / 4, calib.image_size.height / 4, calib.image_size.width / 2,
                        calib.image_size.height / 2);
  std::vector<float> d;
  for (int v = centre.y; v < centre.y + centre.height; ++v)
    for (int u = centre.x; u < centre.x + centre.width; ++u) {
      const short s = disp.at<short>(v, u);
      if (s > 0) d.push_back(s / 16.0f);
    }
  BmResult r;
  r.valid_fraction = static_cast<double>(d.size()) / centre.area();
  if (!d.empty()) {
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    r.median_disp = d[d.size() / 2];
  }
  r.expected_disp = P1.at<double>(0, 0) * calib.baseline_m() / alt;
  return r;
}

TEST(StereoTexture, BlockMatchingIsDenseAndCorrectAtThreeMetres) {
  const BmResult r = matchFlat(3.0);
  std::printf("3 m: valid %.3f median %.3f expected %.3f\n", r.valid_fraction, r.median_disp, r.expected_disp);
  EXPECT_GT(r.valid_fraction, 0.7);
  EXPECT_NEAR(r.median_disp, r.expected_disp, 0.02 * r.expected_disp);
}

TEST(StereoTexture, BlockMatchingAcrossAltitudes) {
  for (double alt : {1.0, 1.5, 2.0, 4.0, 6.0}) {
    const BmResult r = matchFlat(alt);
    std::printf("%.1f m: valid %.3f median %.3f expected %.3f\n", alt, r.valid_fraction, r.median_disp,
                r.expected_disp);
    EXPECT_GT(r.valid_fraction, 0.5) << alt;
    EXPECT_NEAR(r.median_disp, r.expected_disp, 0.03 * r.expected_disp) << alt;
  }
}

TEST(StereoTexture, DisparityMatchesRenderedDepthOnStepsWithTilt) {
  // The whole geometry chain: cam1 pose from the calibration, distortion, rectification and the
  // rectified-frame depth of renderDepth() agree with what block matching measures.
  SceneConfig sc;
  sc.type = "steps";
  const HeightField world(sc);
  const lz::StereoCalibration calib = rigCalibration(RigConfig{});
  const StereoRenderer renderer(calib, world, RenderConfig{});
  Pose pose = levelPose(world.height(0, 0) + 2.5);
  pose.R_world_body = Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 0.5, 0).normalized()).toRotationMatrix() *
                      pose.R_world_body;
  cv::Mat left, right;
  renderer.render(pose, 3, left, right);

  cv::Mat R1, P1, rl, rr;
  rectifyWithOpenCv(calib, left, right, rl, rr, R1, P1);
  cv::Mat disp;
  cv::StereoBM::create(128, 15)->compute(rl, rr, disp);

  const cv::Matx33d K_rect(P1.at<double>(0, 0), 0, P1.at<double>(0, 2), 0, P1.at<double>(1, 1),
                           P1.at<double>(1, 2), 0, 0, 1);
  const cv::Matx33d R1m(R1);
  const cv::Mat depth = renderer.renderDepth(pose, K_rect, R1m.t(), calib.image_size);
  const double fB = P1.at<double>(0, 0) * calib.baseline_m();
  int valid = 0, good = 0;
  for (int v = 180; v < 540; v += 2)
    for (int u = 320; u < 960; u += 2) {
      const short d16 = disp.at<short>(v, u);
      const float z = depth.at<float>(v, u);
      if (d16 <= 0 || z <= 0) continue;
      ++valid;
      if (std::abs(d16 / 16.0 - fB / z) < 1.0) ++good;
    }
  const double total = (360 / 2) * (640 / 2);
  std::printf("steps tilted: valid %.3f, within 1 px %.3f\n", valid / total, static_cast<double>(good) / valid);
  EXPECT_GT(valid / total, 0.6);
  EXPECT_GT(static_cast<double>(good) / valid, 0.9);
}

}  // namespace
