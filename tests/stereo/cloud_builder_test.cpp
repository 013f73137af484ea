#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/stereo/cloud_builder.hpp"

namespace {

using lz::stereo::CloudBuilder;
using lz::stereo::CloudConfig;
using lz::stereo::Disparity;
using lz::stereo::RectifiedGeometry;

RectifiedGeometry geometry(cv::Size size = {640, 480}, double f = 500, double B = 0.1) {
  RectifiedGeometry g;
  g.size = size;
  g.K = cv::Matx33d(f, 0, size.width / 2.0 - 0.5, 0, f, size.height / 2.0 + 3.0, 0, 0, 1);
  g.baseline_m = B;
  g.R1 = cv::Matx33d::eye();
  return g;
}

Disparity constant(cv::Size size, float d) {
  return {cv::Mat(size, CV_32FC1, cv::Scalar(d)), cv::Mat(size, CV_8UC1, cv::Scalar(255))};
}

Eigen::Matrix3d downLooking() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

TEST(CloudBuilder, ConstantDisparityIsAFlatGroundBelow) {
  const RectifiedGeometry g = geometry();
  CloudConfig cfg;
  cfg.pixel_stride = 1;
  cfg.roi_half_m = 100;  // no ROI cut
  const float d = 25.f;
  const double Z = g.K(0, 0) * g.baseline_m / d;  // 2 m
  const auto cloud = CloudBuilder(g, cfg).build(constant(g.size, d), downLooking());
  ASSERT_EQ(cloud.points_level.size(), g.size.area());
  EXPECT_NEAR(cloud.footprint_median_height_m, Z, 1e-5);
  EXPECT_DOUBLE_EQ(cloud.expected_density_k, g.K(0, 0) * g.K(0, 0));
  for (const auto& p : cloud.points_level) ASSERT_NEAR(p.z(), -Z, 1e-5);
  // Pixel (u, v) maps to x = (u - cx) Z / f and level y = -(v - cy) Z / f.
  const auto& p0 = cloud.points_level.front();  // (u, v) = (0, 0)
  EXPECT_NEAR(p0.x(), (0 - g.K(0, 2)) * Z / g.K(0, 0), 1e-5);
  EXPECT_NEAR(p0.y(), -(0 - g.K(1, 2)) * Z / g.K(0, 0), 1e-5);
  // Area covered = (W Z / f) x (H Z / f); density at height Z = k / Z^2 points per m^2.
  const double area = (g.size.width * Z / g.K(0, 0)) * (g.size.height * Z / g.K(0, 0));
  EXPECT_NEAR(cloud.points_level.size() / area, cloud.expected_density_k / (Z * Z), 1e-6 * cloud.expected_density_k);
}

TEST(CloudBuilder, TiltedCameraStillLevel) {
  // A camera pitched 20 deg over flat ground at height h: every point has z = -h in the level frame.
  const RectifiedGeometry g = geometry({320, 240}, 300, 0.12);
  const double h = 3.0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()).toRotationMatrix() * downLooking();
  // Depth per pixel for the plane n . p = -h (n = up): Z * (R ray).z = -h.
  Disparity disp = constant(g.size, 0.f);
  for (int v = 0; v < g.size.height; ++v)
    for (int u = 0; u < g.size.width; ++u) {
      const Eigen::Vector3d ray((u - g.K(0, 2)) / g.K(0, 0), (v - g.K(1, 2)) / g.K(1, 1), 1.0);
      const double Z = -h / (R * ray).z();
      disp.disp_px.at<float>(v, u) = float(g.K(0, 0) * g.baseline_m / Z);
    }
  CloudConfig cfg;
  cfg.roi_half_m = 50;
  cfg.max_range_m = 50;
  const auto cloud = CloudBuilder(g, cfg).build(disp, R);
  ASSERT_EQ(cloud.points_level.size(), size_t((g.size.width / 2) * (g.size.height / 2)));
  for (const auto& p : cloud.points_level) ASSERT_NEAR(p.z(), -h, 1e-4 * h);
}

TEST(CloudBuilder, InvalidPixelsNeverBecomePoints) {
  const RectifiedGeometry g = geometry();
  CloudConfig cfg;
  cfg.pixel_stride = 2;
  cfg.roi_half_m = 100;
  Disparity disp = constant(g.size, 25.f);
  // Invalid pixels carry a plausible-looking disparity that would put them at z = -0.5 m.
  disp.valid.colRange(0, g.size.width / 2).setTo(0);
  disp.disp_px.colRange(0, g.size.width / 2).setTo(100.f);
  // Zero / negative / NaN disparity on "valid" pixels are dropped too.
  disp.disp_px.at<float>(0, 400) = 0.f;
  disp.disp_px.at<float>(2, 400) = -3.f;
  disp.disp_px.at<float>(4, 400) = std::nanf("");
  const auto cloud = CloudBuilder(g, cfg).build(disp, downLooking());
  const size_t expected = size_t(g.size.height / 2) * size_t(g.size.width / 2 / 2) - 3;
  EXPECT_EQ(cloud.points_level.size(), expected);
  for (const auto& p : cloud.points_level) {
    ASSERT_NEAR(p.z(), -2.0, 1e-5);
    ASSERT_GE(p.x(), -1e-3);  // only the right half (u >= cx) survives
  }
  EXPECT_DOUBLE_EQ(cloud.expected_density_k, g.K(0, 0) * g.K(0, 0) / 4.0);
}

TEST(CloudBuilder, RoiAndRangeFilters) {
  const RectifiedGeometry g = geometry();
  CloudConfig cfg;
  cfg.pixel_stride = 1;
  cfg.roi_half_m = 0.5;
  const auto cloud = CloudBuilder(g, cfg).build(constant(g.size, 25.f), downLooking());  // Z = 2 m
  ASSERT_FALSE(cloud.points_level.empty());
  for (const auto& p : cloud.points_level) {
    ASSERT_LE(std::abs(p.x()), 0.5f);
    ASSERT_LE(std::abs(p.y()), 0.5f);
  }
  // A 1 m x 1 m square at 2 m, f = 500: 250 x 250 pixels, +-1 on each side for boundary pixels.
  EXPECT_NEAR(double(cloud.points_level.size()), 250.0 * 250.0, 2 * 251.0 + 1);

  // Range: ground at 2 m is dropped with max range 1.9 m, and the cut is on the Euclidean range.
  CloudConfig near = cfg;
  near.roi_half_m = 100;
  near.max_range_m = 1.9;
  EXPECT_TRUE(CloudBuilder(g, near).build(constant(g.size, 25.f), downLooking()).points_level.empty());
  near.max_range_m = 2.2;
  const auto c2 = CloudBuilder(g, near).build(constant(g.size, 25.f), downLooking());
  ASSERT_FALSE(c2.points_level.empty());
  EXPECT_LT(c2.points_level.size(), g.size.area());
  for (const auto& p : c2.points_level) ASSERT_LE(p.norm(), 2.2f + 1e-5f);
}

TEST(CloudBuilder, FootprintMedianHeightOfKeptPoints) {
  const RectifiedGeometry g = geometry();
  CloudConfig cfg;
  cfg.pixel_stride = 1;
  cfg.roi_half_m = 100;
  cfg.footprint_half_m = 100;
  Disparity disp = constant(g.size, 50.f);                    // 1 m
  disp.disp_px.rowRange(0, g.size.height / 4).setTo(10.f);     // 5 m: a quarter of the image
  const auto cloud = CloudBuilder(g, cfg).build(disp, downLooking());
  EXPECT_NEAR(cloud.footprint_median_height_m, 1.0, 1e-6);
  disp.disp_px.rowRange(0, 3 * g.size.height / 4).setTo(10.f);
  EXPECT_NEAR(CloudBuilder(g, cfg).build(disp, downLooking()).footprint_median_height_m, 5.0, 1e-5);
  // Only footprint points count: a small footprint under the camera sees the 1 m rows near the
  // principal point when they are the centre of the image.
  Disparity centre = constant(g.size, 10.f);                  // 5 m everywhere ...
  centre.disp_px.rowRange(g.size.height / 2 - 10, g.size.height / 2 + 10).setTo(50.f);  // ... 1 m band
  cfg.footprint_half_m = 0.01;
  EXPECT_NEAR(CloudBuilder(g, cfg).build(centre, downLooking()).footprint_median_height_m, 1.0, 1e-5);
  cfg.footprint_half_m = 100;
  EXPECT_NEAR(CloudBuilder(g, cfg).build(centre, downLooking()).footprint_median_height_m, 5.0, 1e-5);
  // Nothing valid: empty cloud, median NaN.
  disp.valid.setTo(0);
  const auto empty = CloudBuilder(g, cfg).build(disp, downLooking());
  EXPECT_TRUE(empty.points_level.empty());
  EXPECT_TRUE(std::isnan(empty.footprint_median_height_m));
}

TEST(CloudBuilder, BadConfigAndInputThrow) {
  const RectifiedGeometry g = geometry();
  auto keyOf = [&](CloudConfig c) -> std::string {
    try {
      CloudBuilder b(g, c);
    } catch (const lz::InputError& e) {
      return e.field();
    }
    return "no error";
  };
  CloudConfig c;
  EXPECT_EQ(keyOf(c), "no error");
  c.pixel_stride = 0;
  EXPECT_EQ(keyOf(c), "cloud.pixel_stride");
  c = {};
  c.roi_half_m = -1;
  EXPECT_EQ(keyOf(c), "cloud.roi_half_m");
  c = {};
  c.max_range_m = 0;
  EXPECT_EQ(keyOf(c), "cloud.max_range_m");
  RectifiedGeometry bad = g;
  bad.baseline_m = 0;
  EXPECT_THROW(CloudBuilder(bad, CloudConfig{}), lz::InputError);

  const CloudBuilder b(g, CloudConfig{});
  EXPECT_THROW(b.build(constant({320, 240}, 10.f), downLooking()), lz::InputError);
  Disparity wrong_type = constant(g.size, 10.f);
  wrong_type.disp_px.convertTo(wrong_type.disp_px, CV_16S);
  EXPECT_THROW(b.build(wrong_type, downLooking()), lz::InputError);
}

TEST(CloudBuilder, Timing1280x720) {
  const RectifiedGeometry g = geometry({1280, 720}, 700, 0.12);
  Disparity disp = constant(g.size, 0.f);
  cv::RNG rng(1);
  rng.fill(disp.disp_px, cv::RNG::UNIFORM, 20.f, 60.f);  // 1.4 .. 4.2 m
  // Two validity patterns, both ~50% valid: per-pixel noise (worst case for branches) and 16x16 blobs.
  cv::Mat noise(g.size, CV_8UC1), blobs(g.size.height / 16, g.size.width / 16, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 2);
  rng.fill(blobs, cv::RNG::UNIFORM, 0, 2);
  cv::resize(blobs, blobs, g.size, 0, 0, cv::INTER_NEAREST);
  for (const auto& [name, mask] : {std::pair<const char*, cv::Mat>{"noise", noise}, {"blobs", blobs}}) {
    disp.valid = mask * 255;
    for (int stride : {1, 2}) {
      CloudConfig cfg;
      cfg.pixel_stride = stride;
      cfg.roi_half_m = 1.5;
      const CloudBuilder b(g, cfg);
      // Thread CPU time: build() is single-threaded, and the shared cores are busy with other builds.
      auto cpuMs = [] {
        timespec t{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
        return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
      };
      std::vector<double> ms;
      size_t n = 0;
      for (int i = 0; i < 30; ++i) {
        const double t0 = cpuMs();
        n = b.build(disp, downLooking()).points_level.size();
        ms.push_back(cpuMs() - t0);
      }
      std::sort(ms.begin(), ms.end());
      std::printf("[timing] cloud 1280x720 stride %d, 50%% valid (%s): %.3f ms CPU median, %.3f ms min, %zu points\n",
                  stride, name, ms[ms.size() / 2], ms[0], n);
      EXPECT_GT(n, 0u);
    }
  }
}

}  // namespace
