#pragma once
// cv::StereoSGBM behind the StereoMatcher interface (MODE_SGBM_3WAY by default). P1/P2 default to
// 8*bs^2 and 32*bs^2 (grey images). Valid = SGBM's own acceptance (uniqueness, speckle, optional
// disp12 check) and not in the left band where the full search range does not fit.
#include <opencv2/calib3d.hpp>

#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

class SgbmMatcher : public StereoMatcher {
 public:
  /// Throws lz::InputError (file "matcher") for a bad parameter.
  explicit SgbmMatcher(const MatcherConfig& cfg);
  Disparity compute(const cv::Mat& left, const cv::Mat& right) override;
  Disparity computeBand(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) override;
  Disparity computeWindow(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) override;
  bool supportsBand() const override { return true; }
  std::string name() const override { return "sgbm"; }
  /// The configured OpenCV matcher (shared, e.g. as the base of a WLS filter).
  cv::Ptr<cv::StereoSGBM> cvMatcher() const { return sgbm_; }

  /// The OpenCV mode constant for a MatcherConfig::sgbm_mode name; throws lz::InputError if unknown.
  static int modeOf(const std::string& name);
  /// P1 and P2 actually used for a config (derived from block_size where 0).
  static int effectiveP1(const MatcherConfig& cfg);
  static int effectiveP2(const MatcherConfig& cfg);

 private:
  /// strip: columns on the left left invalid (< 0: the configured range's).
  Disparity run(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp, int strip = -1);
  MatcherConfig cfg_;
  cv::Ptr<cv::StereoSGBM> sgbm_;
  cv::Mat raw_;  // CV_16S scratch
};

}  // namespace lz::stereo
