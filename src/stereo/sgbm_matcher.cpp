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

Disparity SgbmMatcher::computeWindow(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
  detail::checkBand(cfg_, min_disp, num_disp);
  return run(left, right, min_disp, num_disp, detail::windowBand(min_disp, num_disp, left.cols));
}

Disparity SgbmMatcher::run(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp, int strip) {
  return detail::runOpenCv(*sgbm_, left, right, min_disp, num_disp, cfg_, raw_, strip);
}

}  // namespace lz::stereo
