#pragma once
// Shared input checks for the matchers (private to src/stereo).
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

}  // namespace lz::stereo::detail
