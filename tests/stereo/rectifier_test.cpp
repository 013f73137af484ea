#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/stereo/rectifier.hpp"

namespace {

using lz::StereoCalibration;
using lz::stereo::RectifiedGeometry;
using lz::stereo::Rectifier;
using lz::stereo::RectifyConfig;

// A realistic 1280x720 rig: different intrinsics, radial + tangential distortion, a slightly rotated,
// slightly misaligned right camera 12 cm to the right.
StereoCalibration syntheticCalib(cv::Size size = {1280, 720}) {
  StereoCalibration c;
  c.image_size = size;
  const double sx = size.width / 1280.0;
  c.K1 = cv::Matx33d(700 * sx, 0, 650 * sx, 0, 702 * sx, 355 * sx, 0, 0, 1);
  c.K2 = cv::Matx33d(690 * sx, 0, 630 * sx, 0, 693 * sx, 368 * sx, 0, 0, 1);
  c.D1 = (cv::Mat_<double>(1, 5) << -0.28, 0.09, 0.0008, -0.0005, -0.012);
  c.D2 = (cv::Mat_<double>(1, 5) << -0.25, 0.07, -0.0006, 0.0009, -0.01);
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.012, -0.021, 0.008), R);
  c.R = cv::Matx33d(R);
  c.T = cv::Vec3d(-0.12, 0.004, -0.003);
  return c;
}

std::string fieldOf(const StereoCalibration& c, const RectifyConfig& cfg = {}) {
  try {
    Rectifier r(c, cfg);
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(e.field()), std::string::npos);
    return e.file() + "/" + e.field();
  }
  return "no error";
}

TEST(Rectifier, SyntheticPointsShareRectifiedRowAndTriangulate) {
  const StereoCalibration calib = syntheticCalib();
  const Rectifier rect(calib);
  const RectifiedGeometry& g = rect.geometry();

  EXPECT_EQ(g.size, calib.image_size);
  EXPECT_NEAR(g.baseline_m, cv::norm(calib.T), 1e-12);
  EXPECT_NEAR(g.K(0, 0), g.K(1, 1), 1e-9);
  EXPECT_LT(cv::norm(g.R1.t() * g.R1 - cv::Matx33d::eye()), 1e-9);
  // Q reprojects (x, y, d) to the rectified frame: Q(3,2) = 1/B (up to sign convention), Q(2,3) = f.
  EXPECT_NEAR(g.Q(2, 3), g.K(0, 0), 1e-6);
  EXPECT_NEAR(std::abs(1.0 / g.Q(3, 2)), g.baseline_m, 1e-9);
  // R_cam0_rect is R1^T.
  const Eigen::Matrix3d Rcr = g.R_cam0_rect();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(Rcr(i, j), g.R1(j, i));

  // 3D points in cam0, 1.5..12 m, spread over the field of view.
  cv::RNG rng(7);
  std::vector<cv::Point3d> X0;
  while (X0.size() < 300) {
    const double Z = rng.uniform(1.5, 12.0);
    const cv::Point3d p(rng.uniform(-0.7, 0.7) * Z, rng.uniform(-0.4, 0.4) * Z, Z);
    X0.push_back(p);
  }
  std::vector<cv::Point2d> raw0, raw1;
  cv::Vec3d rvec;
  cv::Rodrigues(calib.R, rvec);
  cv::projectPoints(X0, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), calib.K1, calib.D1, raw0);
  cv::projectPoints(X0, rvec, calib.T, calib.K2, calib.D2, raw1);

  // Both rectified frames are parallel: R2 = R1 R^T. Undistort-rectify with the shared rectified K.
  const cv::Matx33d R2 = g.R1 * calib.R.t();
  const cv::TermCriteria tc(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);
  std::vector<cv::Point2d> r0, r1;
  cv::undistortPoints(raw0, r0, calib.K1, calib.D1, g.R1, g.K, tc);
  cv::undistortPoints(raw1, r1, calib.K2, calib.D2, R2, g.K, tc);

  double max_dy = 0, max_depth_rel = 0;
  int inside = 0;
  for (size_t i = 0; i < X0.size(); ++i) {
    const cv::Point2d& a = raw0[i];
    const cv::Point2d& b = raw1[i];
    if (a.x < 0 || a.y < 0 || a.x >= 1280 || a.y >= 720 || b.x < 0 || b.y < 0 || b.x >= 1280 || b.y >= 720) continue;
    ++inside;
    max_dy = std::max(max_dy, std::abs(r0[i].y - r1[i].y));
    // Depth along the rectified optical axis from disparity: Z = f B / d.
    const cv::Vec3d Xr = g.R1 * cv::Vec3d(X0[i].x, X0[i].y, X0[i].z);
    const double d = r0[i].x - r1[i].x;
    ASSERT_GT(d, 0) << "rectified disparity must be positive (cam1 right of cam0)";
    const double Z = g.K(0, 0) * g.baseline_m / d;
    max_depth_rel = std::max(max_depth_rel, std::abs(Z - Xr[2]) / Xr[2]);
  }
  EXPECT_GT(inside, 150);
  EXPECT_LT(max_dy, 1e-3) << "rectified rows differ";
  EXPECT_LT(max_depth_rel, 1e-4) << "f*B/d does not reproduce the depth";
  std::printf("[synthetic] %d points: max |dy| = %.2e px, max depth rel err = %.2e\n", inside, max_dy, max_depth_rel);
}

TEST(Rectifier, RemapMovesAPixelWhereUndistortPointsSays) {
  // A bright dot in the raw left image ends up at undistortPoints(dot) in the rectified image.
  const StereoCalibration calib = syntheticCalib();
  const Rectifier rect(calib, {0.0, false});
  const RectifiedGeometry& g = rect.geometry();
  const std::vector<cv::Point2d> dots = {{300, 200}, {900, 500}, {640, 360}, {1000, 180}};
  cv::Mat raw(calib.image_size, CV_8UC1, cv::Scalar(0));
  for (const auto& p : dots) cv::circle(raw, cv::Point(int(p.x), int(p.y)), 0, cv::Scalar(255), -1);
  cv::GaussianBlur(raw, raw, cv::Size(0, 0), 3.0);
  cv::normalize(raw, raw, 0, 255, cv::NORM_MINMAX);
  cv::Mat lr, rr;
  rect.rectify(raw, raw, lr, rr);
  std::vector<cv::Point2d> expect;
  cv::undistortPoints(dots, expect, calib.K1, calib.D1, g.R1, g.K,
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
  for (const auto& e : expect) {
    const cv::Rect win(int(e.x) - 12, int(e.y) - 12, 25, 25);
    ASSERT_TRUE((win & cv::Rect(0, 0, lr.cols, lr.rows)) == win);
    cv::Mat patch;
    lr(win).convertTo(patch, CV_64F);
    const cv::Moments m = cv::moments(patch);
    const cv::Point2d c(win.x + m.m10 / m.m00, win.y + m.m01 / m.m00);
    EXPECT_LT(cv::norm(c - e), 0.3) << "dot at " << e << " found at " << c;
  }
}

TEST(Rectifier, BadCalibrationNamesTheField) {
  const StereoCalibration good = syntheticCalib();
  EXPECT_EQ(fieldOf(good), "no error");
  {
    auto c = good;
    c.image_size = {0, 720};
    EXPECT_EQ(fieldOf(c), "calibration/image_size");
  }
  {
    auto c = good;
    c.K1(0, 0) = -700;
    EXPECT_EQ(fieldOf(c), "calibration/K1");
  }
  {
    auto c = good;
    c.K2(1, 2) = std::nan("");
    EXPECT_EQ(fieldOf(c), "calibration/K2");
  }
  {
    auto c = good;
    c.D1 = cv::Mat::zeros(1, 3, CV_64F);
    EXPECT_EQ(fieldOf(c), "calibration/D1");
  }
  {
    auto c = good;
    c.D2 = (cv::Mat_<double>(1, 4) << 0.1, std::numeric_limits<double>::infinity(), 0, 0);
    EXPECT_EQ(fieldOf(c), "calibration/D2");
  }
  {
    auto c = good;
    c.R = cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, 2);
    EXPECT_EQ(fieldOf(c), "calibration/R");
  }
  {
    auto c = good;
    c.T = cv::Vec3d(0, 0, 0);
    EXPECT_EQ(fieldOf(c), "calibration/T");
  }
  {
    auto c = good;  // cam1 to the left: the block matcher would see negative disparities
    c.T = cv::Vec3d(0.12, 0, 0);
    EXPECT_EQ(fieldOf(c), "calibration/T");
  }
  {
    auto c = good;  // vertical rig
    c.T = cv::Vec3d(0.0, -0.12, 0);
    EXPECT_EQ(fieldOf(c), "calibration/T");
  }
  {
    auto c = good;  // empty D = no distortion is fine, and so is the 8-coefficient rational model
    c.D1 = cv::Mat();
    c.D2 = cv::Mat::zeros(1, 8, CV_64F);
    EXPECT_EQ(fieldOf(c), "no error");
  }
  EXPECT_EQ(fieldOf(good, {1.5, true}), "rectify/rectify.alpha");
}

TEST(Rectifier, WrongFrameSizeThrows) {
  const Rectifier rect(syntheticCalib());
  cv::Mat a(720, 1280, CV_8UC1, cv::Scalar(0)), b(480, 640, CV_8UC1, cv::Scalar(0)), lr, rr;
  try {
    rect.rectify(a, b, lr, rr);
    FAIL() << "no throw";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), "frame");
    EXPECT_EQ(e.field(), "size");
  }
  EXPECT_THROW(rect.rectify(b, a, lr, rr), lz::InputError);
  EXPECT_THROW(rect.rectify(cv::Mat(), a, lr, rr), lz::InputError);
}

TEST(Rectifier, ParallelAndSequentialAgreeAndTiming) {
  const StereoCalibration calib = syntheticCalib();
  const Rectifier seq(calib, {0.0, false});
  const Rectifier par(calib, {0.0, true});
  cv::Mat left(calib.image_size, CV_8UC1), right(calib.image_size, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(left, cv::RNG::UNIFORM, 0, 256);
  rng.fill(right, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(left, left, cv::Size(5, 5), 1.5);
  cv::GaussianBlur(right, right, cv::Size(5, 5), 1.5);

  cv::Mat l1, r1, l2, r2;
  seq.rectify(left, right, l1, r1);
  par.rectify(left, right, l2, r2);
  EXPECT_EQ(cv::norm(l1, l2, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(r1, r2, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(l1, left, cv::NORM_L1), 0);  // distortion does move pixels

  // Aliased output (in place) works.
  cv::Mat inplace_l = left.clone(), inplace_r = right.clone();
  par.rectify(inplace_l, inplace_r, inplace_l, inplace_r);
  EXPECT_EQ(cv::norm(inplace_l, l1, cv::NORM_INF), 0);

  // Interleave the two so load from other processes on the shared cores hits both alike.
  auto once = [&](const Rectifier& r) {
    const auto t0 = std::chrono::steady_clock::now();
    r.rectify(left, right, l1, r1);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  std::vector<double> ts, tp;
  for (int i = 0; i < 10; ++i) once(seq), once(par);
  for (int i = 0; i < 150; ++i) {
    ts.push_back(once(seq));
    tp.push_back(once(par));
  }
  std::sort(ts.begin(), ts.end());
  std::sort(tp.begin(), tp.end());
  std::printf("[timing] rectify 1280x720 pair (%d OpenCV threads): sequential %.2f ms median / %.2f min, "
              "parallel_lr %.2f ms median / %.2f min (150 interleaved runs)\n",
              cv::getNumThreads(), ts[ts.size() / 2], ts[0], tp[tp.size() / 2], tp[0]);
}

// ---- Real data: Debian's opencv-doc stereo chessboards (9x6 inner corners, 640x480) ----

// cornerSubPix half-window 7: the sample's 11 reaches past the outer squares on the smaller boards
// (left02) and biases those corners by ~2 px.
bool findCorners(const cv::Mat& img, std::vector<cv::Point2f>& corners) {
  const cv::Size pattern(9, 6);
  if (!cv::findChessboardCorners(img, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  cv::cornerSubPix(img, corners, cv::Size(7, 7), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return true;
}

TEST(Rectifier, ChessboardPairsRectifyToSameRows) {
  const std::string dir = LZ_OPENCV_DATA_DIR;
  std::vector<cv::Mat> lefts, rights;
  std::vector<std::vector<cv::Point2f>> cl, cr;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<cv::Point3f> board;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 9; ++x) board.emplace_back(float(x), float(y), 0.f);

  cv::Size size;
  for (int i = 1; i <= 14; ++i) {
    if (i == 10) continue;
    char name[32];
    std::snprintf(name, sizeof name, "%02d.jpg", i);
    const cv::Mat l = cv::imread(dir + "/left" + name, cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(dir + "/right" + name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(l.empty() || r.empty()) << "missing " << dir << "/left|right" << name << " (opencv-doc)";
    size = l.size();
    std::vector<cv::Point2f> a, b;
    if (!findCorners(l, a) || !findCorners(r, b)) continue;
    lefts.push_back(l);
    rights.push_back(r);
    cl.push_back(a);
    cr.push_back(b);
    obj.push_back(board);
  }
  ASSERT_GE(cl.size(), 10u);

  cv::Mat K1 = cv::initCameraMatrix2D(obj, cl, size, 0);
  cv::Mat K2 = cv::initCameraMatrix2D(obj, cr, size, 0);
  cv::Mat D1, D2, R, T, E, F;
  const double rms = cv::stereoCalibrate(
      obj, cl, cr, K1, D1, K2, D2, size, R, T, E, F,
      cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_USE_INTRINSIC_GUESS |
          cv::CALIB_SAME_FOCAL_LENGTH | cv::CALIB_RATIONAL_MODEL | cv::CALIB_FIX_K3 | cv::CALIB_FIX_K4 |
          cv::CALIB_FIX_K5,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  ASSERT_LT(rms, 1.0) << "calibration failed";

  StereoCalibration calib;
  calib.image_size = size;
  calib.K1 = cv::Matx33d(K1);
  calib.K2 = cv::Matx33d(K2);
  calib.D1 = D1;
  calib.D2 = D2;
  calib.R = cv::Matx33d(R);
  calib.T = cv::Vec3d(T);
  const Rectifier rect(calib);

  // Before: the raw corners' row difference (for reference). After: rectified rows must agree.
  const RectifiedGeometry& G = rect.geometry();
  double sum_raw = 0, sum = 0, max_dy = 0, sum_map = 0;
  size_t n_raw = 0, n = 0;
  int pairs = 0;
  for (size_t i = 0; i < lefts.size(); ++i) {
    for (size_t k = 0; k < cl[i].size(); ++k) sum_raw += std::abs(cl[i][k].y - cr[i][k].y), ++n_raw;
    cv::Mat lr, rr;
    rect.rectify(lefts[i], rights[i], lr, rr);
    std::vector<cv::Point2f> a, b;
    if (!findCorners(lr, a) || !findCorners(rr, b)) continue;
    // The detector may start the 9x6 grid from the opposite corner in one view; match physically.
    if (cv::norm(a.front() - b.front()) > cv::norm(a.front() - b.back())) std::reverse(b.begin(), b.end());
    ++pairs;
    // The remap must put each corner where the calibration model says (undistortPoints of the raw corner).
    std::vector<cv::Point2f> ua, ub;
    cv::undistortPoints(cl[i], ua, calib.K1, calib.D1, G.R1, G.K);
    cv::undistortPoints(cr[i], ub, calib.K2, calib.D2, G.R1 * calib.R.t(), G.K);
    for (size_t k = 0; k < a.size(); ++k) sum_map += cv::norm(a[k] - ua[k]) + cv::norm(b[k] - ub[k]);
    for (size_t k = 0; k < a.size(); ++k) {
      const double dy = std::abs(a[k].y - b[k].y);
      sum += dy;
      max_dy = std::max(max_dy, dy);
      ++n;
      EXPECT_GT(a[k].x - b[k].x, 0.f) << "disparity must be positive";
    }
  }
  ASSERT_GE(pairs, 8) << "too few rectified pairs with a detected board";
  const double mean_dy = sum / double(n);
  const double mean_map = sum_map / double(2 * n);
  std::printf("[chessboard] %zu pairs calibrated (rms %.3f px), %d rectified pairs: raw mean |dy| %.2f px -> "
              "rectified mean |dy| %.3f px, max %.3f px; rectified corner vs model %.3f px; f=%.1f B=%.3f squares\n",
              cl.size(), rms, pairs, sum_raw / double(n_raw), mean_dy, max_dy, mean_map, rect.geometry().K(0, 0),
              rect.geometry().baseline_m);
  EXPECT_LT(mean_dy, 0.5);
  EXPECT_LT(max_dy, 1.5);
  EXPECT_LT(mean_map, 0.3);
}

}  // namespace
