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
  return detail::runOpenCv(*bm_, left, right, min_disp, num_disp, cfg_, raw_);
}

}  // namespace lz::stereo
