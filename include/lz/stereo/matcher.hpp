#pragma once
// The matcher interface: every matcher returns disparity (pixels, float) and a validity mask.
// An invalid pixel never becomes a point. Matchers are single-threaded objects (OpenCV may use its
// own parallel loops inside); use one instance per concurrent caller.
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace lz::stereo {

struct Disparity {
  cv::Mat disp_px;   ///< CV_32F, left-image disparity in pixels
  cv::Mat valid;     ///< CV_8U, 255 where disp_px is trustworthy
};

struct MatcherConfig {
  std::string type = "bm";        ///< bm (later: bm_wls_lrc, sgbm, sgbm_wls_lrc)
  int num_disparities = 96;       ///< search range, multiple of 16
  int min_disparity = 0;          ///< smallest disparity searched
  int block_size = 15;            ///< odd, 5..51
  int texture_threshold = 10;     ///< BM: reject low-texture windows
  int uniqueness_ratio = 15;      ///< percent margin of the best match over the second
  int speckle_window = 100;       ///< speckle filter window (0 = off)
  int speckle_range = 2;          ///< speckle filter max disparity variation (pixels)
  int pre_filter_cap = 31;        ///< BM pre-filter cap
  int disp12_max_diff = -1;       ///< left-right check tolerance (-1 = off)
};

class StereoMatcher {
 public:
  virtual ~StereoMatcher() = default;
  /// left/right: rectified CV_8UC1 of equal size.
  virtual Disparity compute(const cv::Mat& left, const cv::Mat& right) = 0;
  virtual std::string name() const = 0;
};

/// Throws lz::InputError (file "matcher") for an unknown type or bad parameter.
std::unique_ptr<StereoMatcher> makeMatcher(const MatcherConfig& cfg);

}  // namespace lz::stereo
