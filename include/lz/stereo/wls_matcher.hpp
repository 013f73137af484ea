#pragma once
// A base matcher (cv::StereoBM or cv::StereoSGBM) plus ximgproc's DisparityWLSFilter and a
// left-right consistency check. The left matcher runs on (left, right), the matching right matcher
// (cv::ximgproc::createRightMatcher) on (right, left); the WLS filter smooths the left disparity
// guided by the left image and weighted by its LR-based confidence map.
// Output: a base match that the right view does not contradict keeps its own value and validity; a
// base hole, or a base match the right view contradicts (|d - d_right(x - d)| > lrc_max_diff_px), gets
// the WLS-filtered value and is valid only if an accepted right-view match confirms it.
// The right matcher gets the base's acceptance checks (ximgproc turns them off), so a confirmation is
// two accepted matches agreeing; where x - d lies in the right matcher's blind band (columns it cannot
// match) the left value stands. Every valid pixel also needs WLS confidence (getConfidenceMap, 0..255)
// >= min_confidence and x outside the left band the search range cannot cover.
// The confidence map is 0 wherever the base failed the LR check and near depth discontinuities, so
// min_confidence > 0 keeps only LR-verified base pixels away from edges and drops every fill (much
// sparser; on Aloe it makes bad-4 far worse than the base, hence the default 0).
// Limit: SGBM's wrong but smooth surfaces (scene outside the search range, half-occlusions) are
// LR-consistent in both views, so the check cannot remove them.
#include <opencv2/calib3d.hpp>
#include <opencv2/ximgproc/disparity_filter.hpp>

#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

class WlsMatcher : public StereoMatcher {
 public:
  /// base: the configured left matcher (from BlockMatcher/SgbmMatcher::cvMatcher()); name: e.g.
  /// "bm_wls_lrc". Throws lz::InputError (file "matcher") for a bad parameter.
  WlsMatcher(const MatcherConfig& cfg, cv::Ptr<cv::StereoMatcher> base, std::string name);
  Disparity compute(const cv::Mat& left, const cv::Mat& right) override;
  std::string name() const override { return name_; }
  /// The WLS confidence map (CV_32F, 0..255) of the last compute().
  const cv::Mat& confidence() const { return conf_; }

 private:
  MatcherConfig cfg_;
  std::string name_;
  cv::Ptr<cv::StereoMatcher> left_, right_;
  cv::Ptr<cv::ximgproc::DisparityWLSFilter> wls_;
  cv::Mat raw_left_, raw_right_, filtered_, conf_;  // scratch
};

}  // namespace lz::stereo
