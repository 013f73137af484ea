#pragma once
// Test-only grid Lucas-Kanade flow and homography residual, independent of lz/mono (and of
// opencv_video, which the sim tests do not link): the measurement the monocular cue makes, used to
// check that the simulated surfaces are (non-)rigid the way the paper saw them.
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace lz::sim::testing {

/// Bilinear sample of a CV_32F image, clamped at the border.
inline float bilinear(const cv::Mat& m, float x, float y) {
  x = std::clamp(x, 0.0f, static_cast<float>(m.cols - 1) - 1e-3f);
  y = std::clamp(y, 0.0f, static_cast<float>(m.rows - 1) - 1e-3f);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  const float top = r0[x0] + ax * (r0[x0 + 1] - r0[x0]);
  const float bot = r1[x0] + ax * (r1[x0 + 1] - r1[x0]);
  return top + ay * (bot - top);
}

struct GridFlow {
  std::vector<cv::Point2f> from, to;  ///< tracked grid points in image a and where they are in image b
};

/// Pyramidal Lucas-Kanade (21x21 window, 4 levels, up to 30 Gauss-Newton steps per level) on a grid of
/// `step` px between 8-bit images a and b. Points with a weak structure tensor or leaving the image are dropped.
inline GridFlow gridFlowLK(const cv::Mat& a8, const cv::Mat& b8, int step = 20) {
  constexpr int kLevels = 4, kHalf = 10;
  std::vector<cv::Mat> pa(kLevels), pb(kLevels), gx(kLevels), gy(kLevels);
  a8.convertTo(pa[0], CV_32F);
  b8.convertTo(pb[0], CV_32F);
  for (int l = 1; l < kLevels; ++l) {
    cv::pyrDown(pa[l - 1], pa[l]);
    cv::pyrDown(pb[l - 1], pb[l]);
  }
  for (int l = 0; l < kLevels; ++l) {
    cv::Scharr(pa[l], gx[l], CV_32F, 1, 0, 1.0 / 32);
    cv::Scharr(pa[l], gy[l], CV_32F, 0, 1, 1.0 / 32);
  }
  GridFlow out;
  for (int y = step; y < a8.rows - step / 2; y += step) {
    for (int x = step; x < a8.cols - step / 2; x += step) {
      float gdx = 0, gdy = 0;
      bool ok = true;
      for (int l = kLevels - 1; l >= 0 && ok; --l) {
        const float s = 1.0f / static_cast<float>(1 << l);
        const float px = static_cast<float>(x) * s, py = static_cast<float>(y) * s;
        double g11 = 0, g12 = 0, g22 = 0;
        std::vector<float> ia, ix, iy;
        for (int v = -kHalf; v <= kHalf; ++v) {
          for (int u = -kHalf; u <= kHalf; ++u) {
            const float fx = bilinear(gx[l], px + u, py + v), fy = bilinear(gy[l], px + u, py + v);
            ia.push_back(bilinear(pa[l], px + u, py + v));
            ix.push_back(fx);
            iy.push_back(fy);
            g11 += fx * fx;
            g12 += fx * fy;
            g22 += fy * fy;
          }
        }
        const double det = g11 * g22 - g12 * g12;
        const double n = static_cast<double>(ia.size());
        const double min_eig = 0.5 * (g11 + g22 - std::sqrt((g11 - g22) * (g11 - g22) + 4 * g12 * g12)) / n;
        if (min_eig < 1e-2 || det <= 0) {
          ok = false;
          break;
        }
        float dx = gdx, dy = gdy;
        for (int it = 0; it < 30; ++it) {
          double b1 = 0, b2 = 0;
          size_t k = 0;
          for (int v = -kHalf; v <= kHalf; ++v) {
            for (int u = -kHalf; u <= kHalf; ++u, ++k) {
              const float e = ia[k] - bilinear(pb[l], px + u + dx, py + v + dy);
              b1 += e * ix[k];
              b2 += e * iy[k];
            }
          }
          const double ddx = (g22 * b1 - g12 * b2) / det, ddy = (g11 * b2 - g12 * b1) / det;
          dx += static_cast<float>(ddx);
          dy += static_cast<float>(ddy);
          if (ddx * ddx + ddy * ddy < 1e-4) break;
        }
        if (l > 0) {
          gdx = 2 * dx;
          gdy = 2 * dy;
        } else {
          gdx = dx;
          gdy = dy;
        }
      }
      const float qx = static_cast<float>(x) + gdx, qy = static_cast<float>(y) + gdy;
      if (!ok || !std::isfinite(qx) || !std::isfinite(qy) || qx < 0 || qy < 0 || qx > a8.cols - 1 || qy > a8.rows - 1) {
        continue;
      }
      out.from.emplace_back(static_cast<float>(x), static_cast<float>(y));
      out.to.emplace_back(qx, qy);
    }
  }
  return out;
}

/// RMS distance (px) between the tracked points and the least-squares homography (method 0) of the
/// flow: the paper's planar error e per point. Negative if fewer than 8 points tracked.
inline double homographyResidualPx(const GridFlow& f) {
  if (f.from.size() < 8) return -1;
  const cv::Mat H = cv::findHomography(f.from, f.to, 0);
  if (H.empty()) return -1;
  std::vector<cv::Point2f> pred;
  cv::perspectiveTransform(f.from, pred, H);
  double ss = 0;
  for (size_t i = 0; i < pred.size(); ++i) {
    const cv::Point2f d = pred[i] - f.to[i];
    ss += d.x * d.x + d.y * d.y;
  }
  return std::sqrt(ss / static_cast<double>(pred.size()));
}

}  // namespace lz::sim::testing
