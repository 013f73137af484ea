// ELAS, part by part: descriptors, support points, triangulation, the prior, the matcher.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "lz/core/error.hpp"
#include "lz/stereo/elas_matcher.hpp"
#include "stereo_test_util.hpp"

namespace {

using lz::stereo::ElasConfig;
using lz::stereo::elas::SupportPoint;

/// A slanted plane: right(x, y) = left(x + d(x, y)) with d = a x + b y + c, by remapping the left.
struct SlantedPlane {
  double a = 0.02, b = 0.03, c = 20;  // 20 .. 66 px over 1280 x 720
  cv::Mat left, right;
  explicit SlantedPlane(cv::Size size = {640, 480}) {
    left = lz::test::texture(size, 5, 1.0);
    cv::Mat mx(size, CV_32F), my(size, CV_32F);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        // The right pixel x_r sees the left pixel x_l = x_r + d(x_l, y); solve for x_l.
        const double xl = (x + b * y + c) / (1 - a);
        mx.at<float>(y, x) = static_cast<float>(xl);
        my.at<float>(y, x) = static_cast<float>(y);
      }
    cv::remap(left, right, mx, my, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  }
  double at(double x, double y) const { return a * x + b * y + c; }
};

ElasConfig range(int d_max) {
  ElasConfig c;
  c.disp_max = d_max;
  return c;
}

TEST(Elas, DescriptorsAreSobelAroundThePixelAndBlankAtTheBorder) {
  cv::Mat img(20, 20, CV_8UC1);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) img.at<uint8_t>(y, x) = static_cast<uint8_t>(8 * x);  // ramp in x
  const cv::Mat d = lz::stereo::elas::descriptors(img);
  ASSERT_EQ(d.type(), CV_8UC(16));
  ASSERT_EQ(d.size(), img.size());
  const uint8_t* mid = d.ptr<uint8_t>(10) + 16 * 10;
  // du of a ramp of 8 per px: Sobel 4 * 2 * 8 = 64, / 4 + 128 = 144; dv = 0 -> 128.
  for (int i = 0; i < 12; ++i) EXPECT_EQ(mid[i], 144) << i;
  for (int i = 12; i < 16; ++i) EXPECT_EQ(mid[i], 128) << i;
  const uint8_t* corner = d.ptr<uint8_t>(0);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(corner[i], 128) << "no descriptor at the border";
}

TEST(Elas, SupportPointsOnASlantedPlaneRecoverThePlane) {
  const SlantedPlane p;
  const ElasConfig cfg = range(95);
  const auto pts = lz::stereo::elas::supportPoints(lz::stereo::elas::descriptors(p.left),
                                                   lz::stereo::elas::descriptors(p.right), cfg);
  ASSERT_GT(pts.size(), 100u);
  // Least-squares plane through the support points.
  cv::Mat A(static_cast<int>(pts.size()), 3, CV_64F), z(static_cast<int>(pts.size()), 1, CV_64F);
  int within1 = 0;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    const auto& s = pts[static_cast<size_t>(i)];
    A.at<double>(i, 0) = s.u;
    A.at<double>(i, 1) = s.v;
    A.at<double>(i, 2) = 1;
    z.at<double>(i) = s.d;
    within1 += std::abs(s.d - p.at(s.u, s.v)) <= 1.0;
  }
  cv::Mat plane;
  cv::solve(A, z, plane, cv::DECOMP_SVD);
  EXPECT_NEAR(plane.at<double>(0), p.a, 0.002);
  EXPECT_NEAR(plane.at<double>(1), p.b, 0.002);
  EXPECT_NEAR(plane.at<double>(2), p.c, 1.0);
  EXPECT_GT(within1, 0.97 * static_cast<double>(pts.size())) << "integer support disparities within 1 px";
  // Redundant points are removed: far fewer than the grid's.
  EXPECT_LT(pts.size(), static_cast<size_t>((640 / cfg.candidate_step) * (480 / cfg.candidate_step) / 4));
}

TEST(Elas, NoSupportWithoutTexture) {
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(100));
  const cv::Mat d = lz::stereo::elas::descriptors(flat);
  EXPECT_TRUE(lz::stereo::elas::supportPoints(d, d, range(63)).empty());
}

TEST(Elas, TriangulationCoversTheImageWithTheCorners) {
  const SlantedPlane p;
  ElasConfig cfg = range(95);
  cfg.add_corners = true;
  const auto pts = lz::stereo::elas::supportPoints(lz::stereo::elas::descriptors(p.left),
                                                   lz::stereo::elas::descriptors(p.right), cfg);
  for (const bool right : {false, true}) {
    const auto tris = lz::stereo::elas::triangulate(pts, p.left.size(), right);
    ASSERT_GT(tris.size(), pts.size() / 2);
    // The triangles themselves tile the image (the rasterizer only fills slivers Subdiv2D leaves).
    double area = 0;
    for (const auto& t : tris) {
      auto at = [&](int i) {
        const auto& s = pts[static_cast<size_t>(i)];
        return cv::Point2d(right ? s.u - s.d : s.u, s.v);
      };
      const cv::Point2d a = at(t.a), b = at(t.b), c = at(t.c);
      area += 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
    }
    EXPECT_GT(area, 0.97 * 639 * 479) << (right ? "right" : "left");
    EXPECT_LT(area, 1.0001 * 639 * 479) << "no overlaps";
    const cv::Mat owner = lz::stereo::elas::rasterize(pts, tris, p.left.size(), right);
    std::vector<cv::Point> holes;
    cv::findNonZero(owner < 0, holes);
    EXPECT_TRUE(holes.empty()) << (right ? "right" : "left") << ": every pixel in a triangle; " << holes.size()
                               << " are not, e.g. " << (holes.empty() ? cv::Point() : holes[holes.size() / 2]);
    // Each triangle's plane is the slanted plane (support points within a pixel of it).
    int off = 0;
    for (const auto& t : tris) {
      const auto& s = pts[static_cast<size_t>(t.a)];
      const double u = right ? s.u - s.d : s.u;
      off += std::abs(t.pa * u + t.pb * s.v + t.pc - s.d) > 1e-6;
    }
    EXPECT_EQ(off, 0) << "planes pass through their vertices";
  }
  EXPECT_TRUE(lz::stereo::elas::triangulate({{1, 1, 3}, {5, 5, 3}}, {10, 10}, false).empty()) << "fewer than 3 points";
}

TEST(Elas, ThePriorSteersTheMatchOnARepetitivePattern) {
  // Vertical stripes with an 8 px period: disparities 16, 24 and 32 match equally well. The support
  // points say 24; the plane prior picks it. With the support at 32 instead, the prior picks 32.
  cv::Mat left(120, 200, CV_8UC1);
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x)
      left.at<uint8_t>(y, x) = static_cast<uint8_t>(128 + 100 * std::sin(2 * CV_PI * x / 8.0));
  const cv::Mat right = lz::test::shiftLeft(left, 24);
  const cv::Mat dl = lz::stereo::elas::descriptors(left), dr = lz::stereo::elas::descriptors(right);
  ElasConfig cfg = range(47);
  cfg.subpixel = false;
  for (const int support_d : {24, 32}) {
    const std::vector<SupportPoint> pts = {{40, 10, support_d}, {190, 10, support_d}, {40, 110, support_d}, {190, 110, support_d}};
    const cv::Mat D = lz::stereo::elas::denseMatch(dl, dr, pts, cfg, false);
    int hits = 0, valid = 0;
    for (int y = 20; y < 100; ++y)
      for (int x = 60; x < 180; ++x) {
        const float d = D.at<float>(y, x);
        valid += d >= 0;
        hits += d == static_cast<float>(support_d);
      }
    EXPECT_GT(valid, 9000);
    EXPECT_GT(hits, 0.95 * valid) << "support at " << support_d;
  }
}

TEST(Elas, MatcherOnASlantedPlaneIsDenseAndAccurate) {
  const SlantedPlane p({1280, 720});
  lz::stereo::MatcherConfig m;
  m.type = "elas";
  m.num_disparities = 96;
  auto matcher = lz::stereo::makeMatcher(m);
  EXPECT_EQ(matcher->name(), "elas");
  const auto out = matcher->compute(p.left, p.right);
  ASSERT_EQ(out.disp_px.size(), p.left.size());
  int known = 0, valid = 0, good = 0;
  cv::Mat bad_rows = cv::Mat::zeros(1, 720, CV_32S), bad_cols = cv::Mat::zeros(1, 1280, CV_32S);
  for (int y = 0; y < 720; ++y)
    for (int x = 96; x < 1280; ++x) {
      ++known;
      if (!out.valid.at<uint8_t>(y, x)) {
        ++bad_rows.at<int>(y);
        ++bad_cols.at<int>(x);
        continue;
      }
      ++valid;
      good += std::abs(out.disp_px.at<float>(y, x) - p.at(x, y)) <= 1.0;
    }
  std::string rows, cols;
  for (int y = 0; y < 720; ++y)
    if (bad_rows.at<int>(y) > 100) rows += std::to_string(y) + " ";
  for (int x = 96; x < 1280; ++x)
    if (bad_cols.at<int>(x) > 100) cols += std::to_string(x) + " ";
  std::printf("density %.2f%%, within 1 px %.2f%%; rows with >100 invalid: %s; columns: %s\n", 100.0 * valid / known,
              100.0 * good / std::max(1, valid), rows.c_str(), cols.c_str());
  EXPECT_GT(valid, 0.97 * known);
  EXPECT_GT(good, 0.99 * valid);
}

TEST(Elas, PresetsAndBadKeys) {
  const ElasConfig m = lz::stereo::elasPreset("middlebury");
  EXPECT_EQ(m.preset, "middlebury");
  EXPECT_TRUE(m.add_corners);
  EXPECT_EQ(m.filter, "median");
  EXPECT_GE(m.ipol_gap_width, 1000);
  EXPECT_FALSE(lz::stereo::elasPreset("robotics").add_corners);
  EXPECT_THROW(lz::stereo::elasPreset("kitti"), lz::InputError);
  ElasConfig bad = range(95);
  bad.filter = "gaussian";
  try {
    lz::stereo::validateElasConfig(bad);
    FAIL() << "accepted filter 'gaussian'";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "matcher.elas.filter");
  }
  bad = range(5);
  EXPECT_THROW(lz::stereo::validateElasConfig(bad), lz::InputError) << "a range of under 10 px";
}

}  // namespace
