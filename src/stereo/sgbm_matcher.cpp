#include "lz/stereo/sgbm_matcher.hpp"

#include "lz/core/error.hpp"
#include "matcher_checks.hpp"

namespace lz::stereo {

int SgbmMatcher::modeOf(const std::string& name) {
  if (name == "sgbm") return cv::StereoSGBM::MODE_SGBM;
  if (name == "hh") return cv::StereoSGBM::MODE_HH;
  if (name == "sgbm_3way") return cv::StereoSGBM::MODE_SGBM_3WAY;
  if (name == "hh4") return cv::StereoSGBM::MODE_HH4;
  throw InputError("matcher", "matcher.sgbm_mode", "one of: sgbm, hh, sgbm_3way, hh4");
}

int SgbmMatcher::effectiveP1(const MatcherConfig& cfg) {
  return cfg.p1 > 0 ? cfg.p1 : 8 * cfg.block_size * cfg.block_size;
}

int SgbmMatcher::effectiveP2(const MatcherConfig& cfg) {
  return cfg.p2 > 0 ? cfg.p2 : 32 * cfg.block_size * cfg.block_size;
}

SgbmMatcher::SgbmMatcher(const MatcherConfig& cfg) : cfg_(cfg) {
  validateMatcherConfig(cfg_);
  sgbm_ = cv::StereoSGBM::create(cfg_.min_disparity, cfg_.num_disparities, cfg_.block_size, effectiveP1(cfg_),
                                 effectiveP2(cfg_), cfg_.disp12_max_diff, cfg_.pre_filter_cap, cfg_.uniqueness_ratio,
                                 cfg_.speckle_window, cfg_.speckle_range, modeOf(cfg_.sgbm_mode));
}

Disparity SgbmMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  return run(left, right, cfg_.min_disparity, cfg_.num_disparities);
}

Disparity SgbmMatcher::computeBand(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
  detail::checkBand(cfg_, min_disp, num_disp);
  return run(left, right, min_disp, num_disp);
}

Disparity SgbmMatcher::run(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
  detail::checkPair(left, right, cfg_);
  sgbm_->setMinDisparity(min_disp);
  sgbm_->setNumDisparities(num_disp);
  sgbm_->compute(left, right, raw_);  // CV_16S, 4 fractional bits

  // Like BM, SGBM marks rejected pixels with (min_disparity - 1) * 16.
  const int invalid_raw = (min_disp - 1) * 16;
  Disparity out;
  raw_.convertTo(out.disp_px, CV_32F, 1.0 / 16.0);
  cv::compare(raw_, cv::Scalar(invalid_raw), out.valid, cv::CMP_GT);
  const int band = detail::leftBand(cfg_, left.cols);
  if (band > 0) out.valid.colRange(0, band).setTo(0);
  return out;
}

}  // namespace lz::stereo
