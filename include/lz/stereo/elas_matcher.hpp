#pragma once
// ELAS (Geiger, Roser and Urtasun, "Efficient Large-Scale Stereo Matching", ACCV 2010), written
// from the paper and LIBELAS's published parameters: Sobel descriptors, robust support points on a
// grid, a Delaunay triangulation of them (cv::Subdiv2D), a piecewise-planar prior per triangle plus
// candidate disparities per grid cell, per-pixel MAP matching, then a left-right check, speckle
// removal, gap interpolation and an optional median or adaptive-mean filter.
//
// The parts are free functions (testable alone); ElasMatcher runs them. Not thread-safe: one
// instance per caller. compute() may run TBB parallel loops (rows) in the caller's arena.
// Units: pixels of the rectified images; disparities are left-image disparities unless named right.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "lz/stereo/elas_config.hpp"
#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

namespace elas {

/// Per pixel, 16 bytes: Sobel du at 12 and dv at 4 positions of a 5x5 neighbourhood, each
/// saturate(sobel / 4 + 128). CV_8UC(16), the image's size; the 2-pixel border is zero texture.
cv::Mat descriptors(const cv::Mat& grey);
/// The same into desc (reused when its size and type already fit).
void descriptors(const cv::Mat& grey, cv::Mat& desc);

struct SupportPoint {
  int u = 0, v = 0;  ///< left-image pixel
  int d = 0;         ///< disparity (px)
};

/// Robust support points: matched on a candidate_step grid with a uniqueness ratio and a
/// left-right check, then inconsistent (few neighbours of similar disparity) and redundant
/// (matched on both sides along a row or column) points removed; corners added if configured.
std::vector<SupportPoint> supportPoints(const cv::Mat& desc_left, const cv::Mat& desc_right, const ElasConfig& cfg);

struct Triangle {
  int a = 0, b = 0, c = 0;           ///< indices into the points
  double pa = 0, pb = 0, pc = 0;     ///< plane d = pa * u + pb * v + pc (in the triangulated image)
};

/// Delaunay triangulation of the points, in the left image (right = false) or at (u - d, v) in
/// the right image, with each triangle's disparity plane. Empty for fewer than 3 points.
std::vector<Triangle> triangulate(const std::vector<SupportPoint>& pts, cv::Size size, bool right);

/// Which triangle covers each pixel (CV_32S, -1 = none: outside the points' convex hull).
cv::Mat rasterize(const std::vector<SupportPoint>& pts, const std::vector<Triangle>& tris, cv::Size size, bool right);
void rasterize(const std::vector<SupportPoint>& pts, const std::vector<Triangle>& tris, cv::Size size, bool right,
               cv::Mat& owner);

/// Per-pixel MAP disparity under the prior (CV_32F, -1 = invalid), before any post-processing.
/// right = false: the left map (matches at u - d); true: the right map (matches at u + d).
cv::Mat denseMatch(const cv::Mat& desc_left, const cv::Mat& desc_right, const std::vector<SupportPoint>& pts,
                   const ElasConfig& cfg, bool right);
/// The same into D, with owner as the triangle-index scratch (both reused when they fit).
void denseMatch(const cv::Mat& desc_left, const cv::Mat& desc_right, const std::vector<SupportPoint>& pts,
                const ElasConfig& cfg, bool right, cv::Mat& D, cv::Mat& owner);

}  // namespace elas

/// The ELAS matcher behind the StereoMatcher interface (matcher.type: elas).
class ElasMatcher : public StereoMatcher {
 public:
  /// cfg.disp_min/disp_max come from the matcher's range. Throws lz::InputError for a bad field.
  ElasMatcher(const MatcherConfig& matcher, const ElasConfig& cfg);
  Disparity compute(const cv::Mat& left, const cv::Mat& right) override;
  std::string name() const override { return "elas"; }
  const ElasConfig& config() const { return cfg_; }

 private:
  MatcherConfig matcher_;
  ElasConfig cfg_;
  cv::Mat desc_l_, desc_r_, d_right_, owner_;  // scratch, reused between calls
};

}  // namespace lz::stereo
