#pragma once
// cv::StereoBM behind the StereoMatcher interface. Valid = BM's own acceptance (texture,
// uniqueness, speckle) and disparity >= min_disparity.
#include <opencv2/calib3d.hpp>

#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

class BlockMatcher : public StereoMatcher {
 public:
  explicit BlockMatcher(const MatcherConfig& cfg);
  Disparity compute(const cv::Mat& left, const cv::Mat& right) override;
  Disparity computeBand(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) override;
  bool supportsBand() const override { return true; }
  std::string name() const override { return "bm"; }
  /// The configured OpenCV matcher (shared, e.g. as the base of a WLS filter).
  cv::Ptr<cv::StereoBM> cvMatcher() const { return bm_; }

 private:
  Disparity run(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp);
  MatcherConfig cfg_;
  cv::Ptr<cv::StereoBM> bm_;
  cv::Mat raw_;  // CV_16S scratch
};

}  // namespace lz::stereo
