#include "lz/stereo/block_matcher.hpp"

#include <algorithm>
#include <string>

#include "lz/core/error.hpp"
#include "matcher_checks.hpp"

namespace lz::stereo {


BlockMatcher::BlockMatcher(const MatcherConfig& cfg) : cfg_(cfg) {
  validateMatcherConfig(cfg_);
  bm_ = cv::StereoBM::create(cfg_.num_disparities, cfg_.block_size);
  bm_->setMinDisparity(cfg_.min_disparity);
  bm_->setTextureThreshold(cfg_.texture_threshold);
  bm_->setUniquenessRatio(cfg_.uniqueness_ratio);
  bm_->setSpeckleWindowSize(cfg_.speckle_window);
  bm_->setSpeckleRange(cfg_.speckle_range);
  bm_->setPreFilterCap(cfg_.pre_filter_cap);
  bm_->setDisp12MaxDiff(cfg_.disp12_max_diff);
}

Disparity BlockMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  return run(left, right, cfg_.min_disparity, cfg_.num_disparities);
}

Disparity BlockMatcher::computeBand(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
  detail::checkBand(cfg_, min_disp, num_disp);
  return run(left, right, min_disp, num_disp);
}

Disparity BlockMatcher::run(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
  if (left.empty() || left.type() != CV_8UC1 || right.type() != CV_8UC1) {
    throw InputError("frame", "type", "rectified 8-bit single-channel left and right images");
  }
  if (left.size() != right.size()) throw InputError("frame", "size", "left and right images of equal size");
  if (left.cols < cfg_.block_size || left.rows < cfg_.block_size) {
    throw InputError("frame", "size", "images at least matcher.block_size pixels wide and high");
  }

  bm_->setMinDisparity(min_disp);
  bm_->setNumDisparities(num_disp);
  bm_->compute(left, right, raw_);  // CV_16S, 4 fractional bits; reused between calls

  // BM marks rejected pixels with (min_disparity - 1) * 16 and never outputs a smaller valid value.
  const int invalid_raw = (min_disp - 1) * 16;
  Disparity out;
  raw_.convertTo(out.disp_px, CV_32F, 1.0 / 16.0);
  cv::compare(raw_, cv::Scalar(invalid_raw), out.valid, cv::CMP_GT);
  // The left band where the full search range does not fit in the right image cannot be matched;
  // BM already rejects it, but make the contract explicit. A narrower band keeps the full range's
  // strip, so it never adds pixels the full range cannot see.
  const int band = detail::leftBand(cfg_, left.cols);
  if (band > 0) out.valid.colRange(0, band).setTo(0);
  return out;
}

}  // namespace lz::stereo
