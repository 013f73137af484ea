// HomographyCue on synthetic sequences made from a real image (opencv-doc's Aloe): a rigid plane seen
// by a descending, swaying camera (known homographies), the same with ripples (non-rigid), a uniform
// image, and a simulated descent from lz::sim.
#include "lz/mono/homography_cue.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/sim/simulator.hpp"

namespace {

using lz::mono::HomographyCue;
using lz::mono::HomographyCueConfig;
using lz::mono::HomographyResult;

constexpr int64_t kFrameNs = 50'000'000;  // 20 fps
const cv::Size kFrameSize(640, 480);

cv::Mat aloe() {
  static const cv::Mat img = cv::imread(std::string(LZ_OPENCV_DATA_DIR) + "/aloeL.jpg", cv::IMREAD_GRAYSCALE);
  return img;
}

cv::Matx33d translation(double x, double y) { return {1, 0, x, 0, 1, y, 0, 0, 1}; }

/// Frame k's pixel -> base-image pixel, for a camera descending (scale grows 2% a frame), swaying
/// (rotation, perspective tilt) and drifting over the plane of the base image.
cv::Matx33d frameToBase(int k, const cv::Size& base) {
  const double s = std::pow(1.02, k);
  const double th = 0.6 * std::sin(0.9 * k) * CV_PI / 180.0;
  const cv::Matx33d R(std::cos(th), -std::sin(th), 0, std::sin(th), std::cos(th), 0, 0, 0, 1);
  const cv::Matx33d S(1.0 / s, 0, 0, 0, 1.0 / s, 0, 0, 0, 1);
  const cv::Matx33d P(1, 0, 0, 0, 1, 0, 2e-5 * std::sin(0.7 * k), 1.5e-5 * std::cos(0.8 * k), 1);
  return translation(base.width / 2.0 + 2.0 * k, base.height / 2.0 + 1.5 * k) * R * S * P *
         translation(-kFrameSize.width / 2.0, -kFrameSize.height / 2.0);
}

/// Ripples: a sum of travelling sinusoidal displacements (px, in frame coordinates) that change
/// from frame to frame, like water under downwash.
struct Ripples {
  struct Wave {
    double dx, dy, k, phase, speed, amp;
  };
  std::vector<Wave> waves;
  explicit Ripples(double amplitude_px, uint32_t seed = 7) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 4; ++i) {
      const double a = 2 * CV_PI * u(rng);
      const double wavelength = 45.0 + 70.0 * u(rng);
      waves.push_back(
          {std::cos(a), std::sin(a), 2 * CV_PI / wavelength, 2 * CV_PI * u(rng), 1.2 + u(rng), amplitude_px / 2.0});
    }
  }
  cv::Point2d at(double x, double y, int frame) const {
    cv::Point2d d(0, 0);
    for (const auto& w : waves) {
      const double v = w.amp * std::sin(w.k * (w.dx * x + w.dy * y) + w.phase + w.speed * frame);
      d += cv::Point2d(w.dx * v, w.dy * v);
    }
    return d;
  }
};

/// Frame k of the sequence; ripples (if any) act where mask_x0 <= x.
cv::Mat renderFrame(int k, const Ripples* ripples = nullptr, double ripple_x0 = 0.0) {
  const cv::Mat base = aloe();
  const cv::Matx33d M = frameToBase(k, base.size());
  cv::Mat mapx(kFrameSize, CV_32F), mapy(kFrameSize, CV_32F);
  for (int y = 0; y < kFrameSize.height; ++y) {
    for (int x = 0; x < kFrameSize.width; ++x) {
      double fx = x, fy = y;
      if (ripples && x >= ripple_x0) {
        const cv::Point2d d = ripples->at(x, y, k);
        fx += d.x;
        fy += d.y;
      }
      const cv::Vec3d b = M * cv::Vec3d(fx, fy, 1.0);
      mapx.at<float>(y, x) = static_cast<float>(b[0] / b[2]);
      mapy.at<float>(y, x) = static_cast<float>(b[1] / b[2]);
    }
  }
  cv::Mat out;
  cv::remap(base, out, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

struct SeqStats {
  double e = 0, tracked = 1, max_e = 0;
  int valid = 0;
  std::vector<HomographyResult> results;
};

/// Runs the cue on frames 0..n-1; e is the mean over the valid frames, tracked the minimum fraction.
SeqStats runSequence(const std::vector<cv::Mat>& frames, const HomographyCueConfig& cfg = {}) {
  HomographyCue cue(cfg);
  SeqStats s;
  double sum = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    HomographyResult r = cue.process(frames[k], static_cast<int64_t>(k) * kFrameNs);
    if (k == 0) {
      EXPECT_FALSE(r.valid);
      EXPECT_EQ(r.reason, "first frame");
    } else if (r.valid) {
      ++s.valid;
      sum += r.e_px;
      s.max_e = std::max(s.max_e, r.e_px);
      s.tracked = std::min(s.tracked, r.tracked_fraction);
    }
    s.results.push_back(std::move(r));
  }
  s.e = s.valid ? sum / s.valid : NAN;
  return s;
}

std::vector<cv::Mat> rigidFrames(int n) {
  std::vector<cv::Mat> f;
  for (int k = 0; k < n; ++k) f.push_back(renderFrame(k));
  return f;
}

std::vector<cv::Mat> rippleFrames(int n, double amplitude_px) {
  const Ripples rip(amplitude_px);
  std::vector<cv::Mat> f;
  for (int k = 0; k < n; ++k) f.push_back(renderFrame(k, &rip));
  return f;
}

const std::vector<cv::Mat>& rigid() {
  static const std::vector<cv::Mat> f = rigidFrames(6);
  return f;
}
const std::vector<cv::Mat>& rippled() {
  static const std::vector<cv::Mat> f = rippleFrames(6, 3.0);
  return f;
}

TEST(HomographyCue, TestImageIsThere) {
  ASSERT_FALSE(aloe().empty()) << LZ_OPENCV_DATA_DIR "/aloeL.jpg";
  // Every frame's corners stay inside the base image (no replicated border in the sequence).
  for (int k = 0; k < 6; ++k) {
    const cv::Matx33d M = frameToBase(k, aloe().size());
    for (const cv::Vec3d& c :
         {cv::Vec3d(0, 0, 1), cv::Vec3d(639, 0, 1), cv::Vec3d(0, 479, 1), cv::Vec3d(639, 479, 1)}) {
      const cv::Vec3d b = M * c;
      EXPECT_GT(b[0] / b[2], 10);
      EXPECT_GT(b[1] / b[2], 10);
      EXPECT_LT(b[0] / b[2], aloe().cols - 10);
      EXPECT_LT(b[1] / b[2], aloe().rows - 10);
    }
  }
}

TEST(HomographyCue, RigidPlaneGivesASmallError) {
  const SeqStats s = runSequence(rigid());
  ASSERT_EQ(s.valid, 5);
  std::cout << "[ rigid    ] mean e = " << s.e << " px, max " << s.max_e << ", min tracked " << s.tracked << "\n";
  EXPECT_LT(s.max_e, 0.3);
  // Aloe's plain background has too little texture for the default min-eigenvalue threshold (1e-3).
  EXPECT_GT(s.tracked, 0.75);
  for (const auto& r : s.results) {
    if (!r.valid) continue;
    EXPECT_TRUE(r.reason.empty());
    EXPECT_EQ(r.inlier_points, r.tracked_points);
    EXPECT_DOUBLE_EQ(r.e_inliers_px, r.e_px);
    EXPECT_GT(r.e_filtered_px, 0.0);
    EXPECT_LT(r.e_filtered_px, 0.3);
  }
}

TEST(HomographyCue, FittedHomographyMatchesTheKnownOne) {
  HomographyCue cue;
  const cv::Size base = aloe().size();
  cue.process(rigid()[0], 0);
  for (int k = 1; k < 6; ++k) {
    const HomographyResult r = cue.process(rigid()[k], k * kFrameNs);
    ASSERT_TRUE(r.valid) << r.reason;
    EXPECT_NEAR(r.H(2, 2), 1.0, 1e-9);
    // Truth: current pixel -> base -> previous pixel.
    const cv::Matx33d H_true = frameToBase(k - 1, base).inv() * frameToBase(k, base);
    double worst = 0;
    for (int y = 0; y < kFrameSize.height; y += 40) {
      for (int x = 0; x < kFrameSize.width; x += 40) {
        const cv::Vec3d a = r.H * cv::Vec3d(x, y, 1), b = H_true * cv::Vec3d(x, y, 1);
        worst = std::max(worst, std::hypot(a[0] / a[2] - b[0] / b[2], a[1] / a[2] - b[1] / b[2]));
      }
    }
    EXPECT_LT(worst, 0.15) << "frame " << k;
    // And the motion is not trivial: the known H moves the corners by more than a pixel.
    const cv::Vec3d c = H_true * cv::Vec3d(639, 479, 1);
    EXPECT_GT(std::hypot(c[0] / c[2] - 639, c[1] / c[2] - 479), 1.0);
  }
}

TEST(HomographyCue, NonRigidSurfaceGivesALargeError) {
  const SeqStats rig = runSequence(rigid());
  const SeqStats rip = runSequence(rippled());
  ASSERT_EQ(rip.valid, 5);
  std::cout << "[ non-rigid] mean e = " << rip.e << " px (rigid " << rig.e << "), min tracked " << rip.tracked << "\n";
  EXPECT_GT(rip.e, 5.0 * rig.e);
  EXPECT_GT(rip.e, 0.8);
  // Every frame, not just on average.
  for (size_t k = 1; k < rip.results.size(); ++k) EXPECT_GT(rip.results[k].e_px, 3.0 * rig.max_e) << k;
}

TEST(HomographyCue, PerCellErrorLocalisesTheNonRigidPart) {
  // Ripples only in the right half (x >= 320): the right cells carry the error.
  const Ripples rip(3.0);
  const cv::Mat a = renderFrame(1, &rip, 320.0), b = renderFrame(2, &rip, 320.0);
  for (const std::string fit : {"least_squares", "ransac"}) {
    HomographyCueConfig cfg;
    cfg.fit = fit;
    HomographyCue cue(cfg);
    cue.process(a, 0);
    const HomographyResult r = cue.process(b, kFrameNs);
    ASSERT_TRUE(r.valid) << r.reason;
    ASSERT_EQ(r.cell_error_px.rows, cfg.cell_grid_rows);
    ASSERT_EQ(r.cell_error_px.cols, cfg.cell_grid_cols);
    ASSERT_EQ(r.cell_error_px.type(), CV_32F);
    double left = 0, right = 0;
    for (int y = 0; y < r.cell_error_px.rows; ++y) {
      for (int x = 0; x < r.cell_error_px.cols; ++x) {
        const float v = r.cell_error_px.at<float>(y, x);
        ASSERT_FALSE(std::isnan(v)) << y << "," << x;
        (x < r.cell_error_px.cols / 2 ? left : right) += v;
      }
    }
    EXPECT_GT(right, 3.0 * left) << fit;
    if (fit == "ransac") {
      // RANSAC fits the rigid half: its inliers have a small residual, all points a large one.
      EXPECT_LT(r.inlier_points, r.tracked_points);
      EXPECT_LT(r.e_inliers_px, 0.5);
      EXPECT_GT(r.e_px, 3.0 * r.e_inliers_px);
      // The rigid left cells are near the tracking noise.
      EXPECT_LT(r.cell_error_px.at<float>(2, 1), 0.3);
    }
  }
}

TEST(HomographyCue, RegionFitSeesOnlyTheRegion) {
  // Ripples in the right half only. A region in the rigid left half has its own fit and a small
  // error although the whole image's is large; a region in the rippled half has a large one.
  const Ripples rip(3.0);
  std::vector<cv::Mat> f;
  for (int k = 0; k < 4; ++k) f.push_back(renderFrame(k, &rip, 320.0));
  const std::vector<cv::Point2f> left = {{20, 20}, {300, 20}, {300, 460}, {20, 460}};
  const std::vector<cv::Point2f> right = {{340, 20}, {620, 20}, {620, 460}, {340, 460}};
  HomographyCue a, b;
  HomographyResult ra, rb;
  for (size_t k = 0; k < f.size(); ++k) {
    ra = a.process(f[k], static_cast<int64_t>(k) * kFrameNs, &left);
    rb = b.process(f[k], static_cast<int64_t>(k) * kFrameNs, &right);
    if (k == 0) {
      EXPECT_FALSE(ra.region_valid);
      EXPECT_FALSE(std::isfinite(ra.e_region_filtered_px));
    }
  }
  ASSERT_TRUE(ra.valid && ra.region_valid) << ra.reason << " / " << ra.region_reason;
  ASSERT_TRUE(rb.region_valid) << rb.region_reason;
  EXPECT_GT(ra.e_px, 1.0) << "the whole image includes the ripples";
  EXPECT_LT(ra.e_region_px, 0.3) << "the rigid half alone fits one homography";
  EXPECT_GT(rb.e_region_px, 1.0);
  EXPECT_GT(ra.region_points, 50);
  EXPECT_LT(ra.region_points, ra.tracked_points);
  EXPECT_TRUE(std::isfinite(ra.e_region_filtered_px));
  // Without a region, or with one too small to hold min_points, the region fields say why.
  HomographyCue c;
  c.process(f[0], 0);
  const HomographyResult none = c.process(f[1], kFrameNs);
  EXPECT_FALSE(none.region_valid);
  EXPECT_EQ(none.region_reason, "no region");
  const std::vector<cv::Point2f> tiny = {{100, 100}, {125, 100}, {125, 125}, {100, 125}};
  const HomographyResult small = c.process(f[2], 2 * kFrameNs, &tiny);
  EXPECT_TRUE(small.valid);
  EXPECT_FALSE(small.region_valid);
  EXPECT_NE(small.region_reason.find("too few points in the region"), std::string::npos) << small.region_reason;
}

TEST(HomographyCue, CoarseGridOutsideTheRegionLeavesTheRegionErrorUnchanged) {
  // outside_step_px: the region keeps every 20 px point, the rest of the image only every 60 px.
  // The region's error is the same figure (its points are tracked the same way); the grid shrinks.
  const Ripples rip(3.0);
  std::vector<cv::Mat> f;
  for (int k = 0; k < 4; ++k) f.push_back(renderFrame(k, &rip, 320.0));
  const std::vector<cv::Point2f> region = {{200, 120}, {440, 120}, {440, 360}, {200, 360}};
  HomographyCueConfig coarse_cfg;
  coarse_cfg.outside_step_px = 60;
  HomographyCue dense, coarse(coarse_cfg);
  for (size_t k = 0; k < f.size(); ++k) {
    const auto t = static_cast<int64_t>(k) * kFrameNs;
    const HomographyResult a = dense.process(f[k], t, &region);
    const HomographyResult b = coarse.process(f[k], t, &region);
    if (k == 0) continue;
    ASSERT_TRUE(a.valid && a.region_valid && b.valid && b.region_valid) << b.reason << " / " << b.region_reason;
    EXPECT_EQ(a.region_points, b.region_points);
    EXPECT_DOUBLE_EQ(a.e_region_px, b.e_region_px);
    EXPECT_DOUBLE_EQ(a.e_region_filtered_px, b.e_region_filtered_px);
    int expected = 0;  // inside the region, or on every third row and column of the 20 px grid
    for (const cv::Point2f& p : dense.gridPoints()) {
      const bool lattice = static_cast<int>(p.x - 20.f) % 60 == 0 && static_cast<int>(p.y - 20.f) % 60 == 0;
      if (lattice || cv::pointPolygonTest(region, p, false) >= 0) ++expected;
    }
    EXPECT_EQ(b.grid_points, expected);
    EXPECT_LT(b.grid_points, a.grid_points / 2);
    EXPECT_GT(b.grid_points, a.region_points) << "the coarse lattice outside the region is tracked too";
    EXPECT_GT(b.e_px, 1.0) << "the ripples outside the region still show in the whole image's error";
  }
  // Without a region the whole grid is tracked, as the paper does.
  HomographyCue no_region(coarse_cfg);
  no_region.process(f[0], 0);
  EXPECT_EQ(no_region.process(f[1], kFrameNs).grid_points, static_cast<int>(no_region.gridPoints().size()));
}

TEST(HomographyCue, RegionMaxPointsThinsALargeRegionAndKeepsItsError) {
  // A region holding 13 x 13 points of the 20 px grid (169) with region_max_points 64: tracked on
  // every second row and column of the grid (40 px; the 36 of them inside the region). Its error
  // stays the region's: small on the rigid plane, large on ripples and within 20% of the dense
  // region's there.
  const Ripples rip(3.0);
  std::vector<cv::Mat> rigid_f, rippled_f;
  for (int k = 0; k < 4; ++k) {
    rigid_f.push_back(renderFrame(k));
    rippled_f.push_back(renderFrame(k, &rip));
  }
  const std::vector<cv::Point2f> region = {{190, 110}, {450, 110}, {450, 370}, {190, 370}};
  HomographyCueConfig thin_cfg;
  thin_cfg.outside_step_px = 80;
  thin_cfg.region_max_points = 64;
  HomographyCueConfig roomy_cfg = thin_cfg;
  roomy_cfg.region_max_points = 169;  // exactly the region's count: nothing to thin
  HomographyCueConfig dense_cfg = thin_cfg;
  dense_cfg.region_max_points = 0;
  for (const auto* frames : {&rigid_f, &rippled_f}) {
    HomographyCue thin(thin_cfg), roomy(roomy_cfg), dense(dense_cfg);
    for (size_t k = 0; k < frames->size(); ++k) {
      const auto t = static_cast<int64_t>(k) * kFrameNs;
      const HomographyResult a = dense.process((*frames)[k], t, &region);
      const HomographyResult b = thin.process((*frames)[k], t, &region);
      const HomographyResult c = roomy.process((*frames)[k], t, &region);
      if (k == 0) continue;
      ASSERT_TRUE(a.region_valid && b.region_valid && c.region_valid) << b.region_reason;
      int inside = 0, inside_thinned = 0;
      for (const cv::Point2f& p : dense.gridPoints()) {
        if (cv::pointPolygonTest(region, p, false) < 0) continue;
        ++inside;
        if (static_cast<int>(p.x - 20.f) % 40 == 0 && static_cast<int>(p.y - 20.f) % 40 == 0) ++inside_thinned;
      }
      ASSERT_EQ(inside, 169);
      ASSERT_EQ(inside_thinned, 36);
      EXPECT_EQ(a.region_step_px, 20);
      EXPECT_EQ(c.region_step_px, 20);
      EXPECT_EQ(b.region_step_px, 40);
      EXPECT_EQ(c.grid_points, a.grid_points);
      EXPECT_DOUBLE_EQ(c.e_region_px, a.e_region_px);
      EXPECT_EQ(a.grid_points - b.grid_points, inside - inside_thinned) << "the lattice outside the region is unchanged";
      EXPECT_LE(b.region_points, inside_thinned);
      EXPECT_GE(b.region_points, inside_thinned / 2) << "most thinned points are tracked";
      if (frames == &rigid_f) {
        EXPECT_LT(b.e_region_px, 0.3);
        EXPECT_LT(a.e_region_px, 0.3);
      } else {
        EXPECT_GT(b.e_region_px, 1.0);
        EXPECT_NEAR(b.e_region_px, a.e_region_px, 0.2 * a.e_region_px);
      }
    }
  }
  // Without a region nothing is thinned and no region step is reported.
  HomographyCue no_region(thin_cfg);
  no_region.process(rigid_f[0], 0);
  const HomographyResult r = no_region.process(rigid_f[1], kFrameNs);
  EXPECT_EQ(r.grid_points, static_cast<int>(no_region.gridPoints().size()));
  EXPECT_EQ(r.region_step_px, 0);
}

TEST(HomographyCue, TexturelessInputIsNotTracked) {
  const cv::Mat flat(kFrameSize, CV_8UC1, cv::Scalar(128));
  HomographyCue cue;
  EXPECT_FALSE(cue.process(flat, 0).valid);
  const HomographyResult r = cue.process(flat.clone(), kFrameNs);
  std::cout << "[ uniform  ] tracked " << r.tracked_fraction << ", valid " << r.valid << " (" << r.reason << ")\n";
  EXPECT_FALSE(r.valid);
  EXPECT_LT(r.tracked_fraction, 0.05);
  EXPECT_GT(r.grid_points, 500);
  EXPECT_NE(r.reason.find("too few tracked points"), std::string::npos) << r.reason;
  EXPECT_TRUE(std::isnan(r.e_px));
  EXPECT_TRUE(std::isnan(r.e_filtered_px));
  EXPECT_EQ(r.H, cv::Matx33d::zeros());
}

TEST(HomographyCue, ErrorDoesNotDependOnTheGridStep) {
  for (const auto* frames : {&rigid(), &rippled()}) {
    std::vector<double> e;
    for (int step : {10, 20, 40}) {
      HomographyCueConfig cfg;
      cfg.grid_step_px = step;
      const SeqStats s = runSequence(*frames, cfg);
      ASSERT_EQ(s.valid, 5) << step;
      e.push_back(s.e);
    }
    std::cout << "[ grid step] e(10, 20, 40) = " << e[0] << ", " << e[1] << ", " << e[2] << "\n";
    // 10, 20 and 40 px give values within 25% of each other.
    const double lo = std::min({e[0], e[1], e[2]}), hi = std::max({e[0], e[1], e[2]});
    EXPECT_LT(hi / lo, 1.25);
  }
}

TEST(HomographyCue, SimulatedDescentOverFlatGroundGivesASmallError) {
  lz::sim::SimConfig cfg;
  cfg.scene.type = "flat";
  cfg.rig.width = 640;
  cfg.rig.height = 480;
  const lz::sim::Simulator sim(cfg);
  ASSERT_GT(sim.frameCount(), 40u);
  HomographyCue cue;
  double worst = 0;
  int valid = 0;
  for (size_t i = 30; i < 38; ++i) {  // descending (after the 1 s hover)
    const lz::sim::SimFrame f = sim.renderFrame(i);
    const HomographyResult r = cue.process(f.left, f.t_ns);
    if (i == 30) continue;
    ASSERT_TRUE(r.valid) << i << ": " << r.reason;
    ++valid;
    worst = std::max(worst, r.e_px);
    EXPECT_GT(r.tracked_fraction, 0.8) << i;
  }
  std::cout << "[ sim flat ] max e = " << worst << " px over " << valid << " frames\n";
  EXPECT_EQ(valid, 7);
  EXPECT_LT(worst, 0.3);
}

TEST(HomographyCue, FramesFeedTheLowPassFilter) {
  // The rippled sequence fed at 20 fps: the filtered value lags e (first-order, the configured cut-off).
  HomographyCue cue;
  double prev_filtered = NAN, prev_e = NAN;
  for (size_t k = 0; k < rippled().size(); ++k) {
    const HomographyResult r = cue.process(rippled()[k], static_cast<int64_t>(k) * kFrameNs);
    if (k == 1) {
      EXPECT_DOUBLE_EQ(r.e_filtered_px, r.e_px);  // the first valid frame initialises
    } else if (k > 1) {
      const double dt = kFrameNs * 1e-9, rc = 1.0 / (2 * CV_PI * cue.config().lowpass_cutoff_hz);
      const double alpha = dt / (rc + dt);
      EXPECT_NEAR(r.e_filtered_px, prev_filtered + alpha * (r.e_px - prev_filtered), 1e-9);
    }
    prev_filtered = r.e_filtered_px;
    prev_e = r.e_px;
  }
  EXPECT_FALSE(std::isnan(prev_e));
}

TEST(HomographyCue, ForwardBackwardCheckKeepsGoodTracks) {
  HomographyCueConfig cfg;
  cfg.fb_check_px = 0.5;
  const SeqStats s = runSequence(rigid(), cfg);
  ASSERT_EQ(s.valid, 5);
  EXPECT_GT(s.tracked, 0.75);
  EXPECT_LT(s.max_e, 0.3);
  // A check tighter than the tracking noise drops most points.
  cfg.fb_check_px = 1e-4;
  const SeqStats tight = runSequence(rigid(), cfg);
  EXPECT_LT(tight.results[1].tracked_fraction, s.results[1].tracked_fraction);
}

TEST(HomographyCue, SizeChangeRestartsAndBadTypeThrows) {
  HomographyCue cue;
  cue.process(rigid()[0], 0);
  EXPECT_TRUE(cue.process(rigid()[1], kFrameNs).valid);
  cv::Mat small;
  cv::resize(rigid()[2], small, cv::Size(320, 240));
  HomographyResult r = cue.process(small, 2 * kFrameNs);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("frame size changed (640x480 -> 320x240)"), std::string::npos) << r.reason;
  cv::Mat small2;
  cv::resize(rigid()[3], small2, cv::Size(320, 240));
  r = cue.process(small2, 3 * kFrameNs);
  EXPECT_TRUE(r.valid) << r.reason;
  EXPECT_DOUBLE_EQ(r.e_filtered_px, r.e_px);  // filter restarted with the sequence

  cv::Mat colour;
  cv::cvtColor(rigid()[4], colour, cv::COLOR_GRAY2BGR);
  try {
    cue.process(colour, 4 * kFrameNs);
    FAIL() << "no throw";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "frame");
    EXPECT_NE(std::string(e.what()).find("CV_8UC1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cue.process(cv::Mat(), 5 * kFrameNs), lz::InputError);
  cue.reset();
  EXPECT_EQ(cue.process(rigid()[0], 6 * kFrameNs).reason, "first frame");
}

TEST(HomographyCue, TinyImageHasTooFewGridPoints) {
  HomographyCue cue;
  const cv::Mat tiny = rigid()[0](cv::Rect(0, 0, 80, 80)).clone();  // border 20, step 20: 2 x 2 points
  cue.process(tiny, 0);
  const HomographyResult r = cue.process(tiny, kFrameNs);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.grid_points, 2 * 2);
  EXPECT_NE(r.reason.find("image too small for the grid"), std::string::npos) << r.reason;
}

TEST(HomographyCueConfig, ValidationNamesTheKey) {
  EXPECT_NO_THROW(lz::mono::validateHomographyCueConfig(HomographyCueConfig{}));
  struct Case {
    const char* key;
    void (*breakIt)(HomographyCueConfig&);
  };
  const Case cases[] = {
      {"mono.grid_step_px", [](HomographyCueConfig& c) { c.grid_step_px = 1; }},
      {"mono.border_px", [](HomographyCueConfig& c) { c.border_px = -1; }},
      {"mono.outside_step_px", [](HomographyCueConfig& c) { c.outside_step_px = 30; }},  // not a multiple of 20
      {"mono.outside_step_px", [](HomographyCueConfig& c) { c.outside_step_px = 10; }},
      {"mono.region_max_points", [](HomographyCueConfig& c) { c.region_max_points = 63; }},
      {"mono.region_max_points", [](HomographyCueConfig& c) { c.region_max_points = -1; }},
      {"mono.lk_window_px", [](HomographyCueConfig& c) { c.lk_window_px = 2; }},
      {"mono.lk_levels", [](HomographyCueConfig& c) { c.lk_levels = 9; }},
      {"mono.lk_max_iter", [](HomographyCueConfig& c) { c.lk_max_iter = 0; }},
      {"mono.lk_epsilon", [](HomographyCueConfig& c) { c.lk_epsilon = NAN; }},
      {"mono.lk_min_eig_threshold", [](HomographyCueConfig& c) { c.lk_min_eig_threshold = -1e-3; }},
      {"mono.fb_check_px", [](HomographyCueConfig& c) { c.fb_check_px = -1; }},
      {"mono.fit", [](HomographyCueConfig& c) { c.fit = "lmeds"; }},
      {"mono.ransac_reproj_px", [](HomographyCueConfig& c) { c.ransac_reproj_px = 0; }},
      {"mono.lowpass_cutoff_hz", [](HomographyCueConfig& c) { c.lowpass_cutoff_hz = 0; }},
      {"mono.lowpass_max_gap_s", [](HomographyCueConfig& c) { c.lowpass_max_gap_s = -1; }},
      {"mono.cell_grid_cols", [](HomographyCueConfig& c) { c.cell_grid_cols = 0; }},
      {"mono.cell_grid_rows", [](HomographyCueConfig& c) { c.cell_grid_rows = 1000; }},
      {"mono.min_points", [](HomographyCueConfig& c) { c.min_points = 3; }},
  };
  for (const auto& tc : cases) {
    HomographyCueConfig c;
    tc.breakIt(c);
    try {
      lz::mono::validateHomographyCueConfig(c);
      ADD_FAILURE() << tc.key << ": no throw";
    } catch (const lz::InputError& e) {
      EXPECT_EQ(e.file(), "mono");
      EXPECT_EQ(e.field(), tc.key);
      EXPECT_FALSE(e.expected().empty());
    }
    EXPECT_THROW(HomographyCue{c}, lz::InputError) << tc.key;
  }
  HomographyCueConfig c;
  c.fit = "lmeds";
  try {
    lz::mono::validateHomographyCueConfig(c);
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("least_squares, ransac"), std::string::npos) << e.what();
  }
}

TEST(HomographyCue, ChunkedTrackingEqualsOneOpenCvCall) {
  // The cue tracks its grid in chunks (HomographyCue::kMinChunkPoints); every point must come out
  // exactly as one cv::calcOpticalFlowPyrLK call over all of them gives it, forward-backward check
  // included.
  const HomographyCueConfig cfg;
  const auto& f = rigid();
  HomographyCue cue(cfg);
  cue.process(f[0], 0);
  const HomographyResult r = cue.process(f[1], kFrameNs);
  ASSERT_TRUE(r.tracking_ran);
  ASSERT_GT(r.tracked_points, 2 * HomographyCue::kMinChunkPoints) << "too few points for more than one chunk";

  const cv::Size win(cfg.lk_window_px, cfg.lk_window_px);
  std::vector<cv::Mat> prev_pyr, cur_pyr;
  cv::buildOpticalFlowPyramid(f[0], prev_pyr, win, cfg.lk_levels, true, cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  cv::buildOpticalFlowPyramid(f[1], cur_pyr, win, cfg.lk_levels, true, cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, cfg.lk_max_iter, cfg.lk_epsilon);
  std::vector<cv::Point2f> next, back;
  std::vector<uchar> status, back_status;
  cv::calcOpticalFlowPyrLK(prev_pyr, cur_pyr, r.prev_points, next, status, cv::noArray(), win, cfg.lk_levels, crit, 0,
                           cfg.lk_min_eig_threshold);
  cv::calcOpticalFlowPyrLK(cur_pyr, prev_pyr, next, back, back_status, cv::noArray(), win, cfg.lk_levels, crit, 0,
                           cfg.lk_min_eig_threshold);
  ASSERT_EQ(next.size(), r.cur_points.size());
  int differ = 0;
  for (size_t i = 0; i < next.size(); ++i) {
    EXPECT_TRUE(status[i] && back_status[i]) << "point " << i << " was kept by the cue, lost by one call";
    differ += next[i] != r.cur_points[i];
  }
  EXPECT_EQ(differ, 0) << "of " << next.size() << " points";
}

}  // namespace
