#pragma once
#include <algorithm>
// Shared input checks for the matchers (private to src/stereo).
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "lz/core/error.hpp"
#include "lz/stereo/matcher.hpp"

namespace lz::stereo::detail {

inline void checkPair(const cv::Mat& left, const cv::Mat& right, const MatcherConfig& cfg) {
  if (left.empty() || left.type() != CV_8UC1 || right.type() != CV_8UC1) {
    throw InputError("frame", "type", "rectified 8-bit single-channel left and right images");
  }
  if (left.size() != right.size()) throw InputError("frame", "size", "left and right images of equal size");
  if (left.cols < cfg.block_size || left.rows < cfg.block_size) {
    throw InputError("frame", "size", "images at least matcher.block_size pixels wide and high");
  }
}

/// A band [min_disp, min_disp + num_disp) inside the configured range, num_disp a multiple of 16.
inline void checkBand(const MatcherConfig& cfg, int min_disp, int num_disp) {
  if (num_disp < 16 || num_disp % 16 != 0 || min_disp < cfg.min_disparity ||
      min_disp + num_disp > cfg.min_disparity + cfg.num_disparities) {
    throw InputError("matcher", "band", "a band of a multiple of 16 disparities inside the configured range");
  }
}

/// Columns [0, band) cannot see the full search range in the right image.
inline int leftBand(const MatcherConfig& cfg, int cols) {
  return std::min(cols, cfg.min_disparity + cfg.num_disparities - 1);
}

/// Columns [0, band) cannot see [min_disp, min_disp + num_disp) in the right image (a sliding
/// search window's own reach, StereoMatcher::computeWindow).
inline int windowBand(int min_disp, int num_disp, int cols) { return std::min(cols, min_disp + num_disp - 1); }

/// OpenCV's CV_16S fixed-point output (raw) as a Disparity, columns [0, strip) invalid; see
/// runOpenCv for the marking.
inline Disparity toDisparity(const cv::Mat& raw, int min_disp, int strip) {
  Disparity out;
  raw.convertTo(out.disp_px, CV_32F, 1.0 / 16.0);
  cv::compare(raw, cv::Scalar((min_disp - 1) * 16), out.valid, cv::CMP_GT);
  if (strip > 0) out.valid.colRange(0, std::min(strip, raw.cols)).setTo(0);
  return out;
}

/// Runs an OpenCV matcher (StereoBM or StereoSGBM) on [min_disp, min_disp + num_disp) and converts
/// its fixed-point output. Both mark rejected pixels with (min_disp - 1) * 16 and never output a
/// smaller valid value. The left strip where the configured full range does not fit in the right
/// image is always invalid, so a narrower band never adds pixels the full range cannot see.
/// raw is the caller's reusable CV_16S scratch.
/// strip < 0: the configured range's (leftBand).
inline Disparity runOpenCv(cv::StereoMatcher& m, const cv::Mat& left, const cv::Mat& right, int min_disp,
                           int num_disp, const MatcherConfig& cfg, cv::Mat& raw, int strip = -1) {
  checkPair(left, right, cfg);
  m.setMinDisparity(min_disp);
  m.setNumDisparities(num_disp);
  m.compute(left, right, raw);
  return toDisparity(raw, min_disp, strip < 0 ? leftBand(cfg, raw.cols) : strip);
}

}  // namespace lz::stereo::detail
