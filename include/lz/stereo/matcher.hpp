#pragma once
// The matcher interface: every matcher returns disparity (pixels, float) and a validity mask.
// An invalid pixel never becomes a point. Matchers are single-threaded objects (OpenCV may use its
// own parallel loops inside); use one instance per concurrent caller.
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "lz/stereo/elas_config.hpp"

namespace lz::stereo {

struct Disparity {
  cv::Mat disp_px;   ///< CV_32F, left-image disparity in pixels
  cv::Mat valid;     ///< CV_8U, 255 where disp_px is trustworthy
  /// The disparities searched where the footprint was matched, [search_min_px, search_end_px), in
  /// disp_px's pixels (a scaled or banded pass's range converted back), and the size of one of that
  /// pass's disparity steps in the same pixels (1 at full resolution, 2 at half). A true disparity
  /// outside the range cannot be measured; near its ends BM clamps. search_end_px 0 = not recorded.
  /// With a region pass this is the fine pass's range: the coarse pixels around its box searched
  /// the coarse pass's own (the same ends in metres, rounded outwards to whole steps).
  float search_min_px = 0;
  float search_end_px = 0;
  float search_step_px = 1;
};


struct MatcherConfig {
  std::string type = "bm";        ///< bm, bm_wls_lrc, sgbm, sgbm_wls_lrc or elas
  int num_disparities = 96;       ///< search range, multiple of 16
  int min_disparity = 0;          ///< smallest disparity searched
  int block_size = 15;            ///< odd, 5..51
  int texture_threshold = 10;     ///< BM: reject low-texture windows
  int uniqueness_ratio = 15;      ///< percent margin of the best match over the second
  int speckle_window = 100;       ///< speckle filter window (0 = off)
  int speckle_range = 2;          ///< speckle filter max disparity variation (pixels)
  int pre_filter_cap = 31;        ///< BM pre-filter cap
  int disp12_max_diff = -1;       ///< left-right check tolerance (-1 = off)
  // SGBM (sgbm, sgbm_wls_lrc)
  std::string sgbm_mode = "sgbm_3way";  ///< sgbm (5 paths), hh (8 paths, full DP), sgbm_3way or hh4
  int p1 = 0;                     ///< SGBM smoothness penalty for +-1 px steps (0 = 8 * block_size^2)
  int p2 = 0;                     ///< SGBM penalty for larger steps, > p1 (0 = 32 * block_size^2)
  // WLS filter + left-right check (bm_wls_lrc, sgbm_wls_lrc)
  double wls_lambda = 8000.0;     ///< WLS regularisation strength (larger = smoother)
  double wls_sigma = 1.5;         ///< WLS edge sensitivity to the left image (smaller = sharper edges)
  double lrc_max_diff_px = 1.5;   ///< left-right check: max |d_left - d_right| (pixels) for a valid pixel
  double min_confidence = 0.0;    ///< a pixel is valid only if the WLS confidence (0..255) exceeds this
  ElasConfig elas;                ///< elas (disp_min/disp_max are taken from the range above)
};

/// Records cfg's range [min_disparity, min_disparity + num_disparities), searched by a pass whose one
/// pixel is `to_full` of d's pixels (2 for a half-resolution pass upsampled into d), as d's range.
void setSearchRange(Disparity& d, const MatcherConfig& cfg, double to_full = 1.0);

/// Checks every field; throws lz::InputError("matcher", "matcher.<key>", expected) on the first bad one.
void validateMatcherConfig(const MatcherConfig& cfg);

class StereoMatcher {
 public:
  virtual ~StereoMatcher() = default;
  /// left/right: rectified CV_8UC1 of equal size.
  virtual Disparity compute(const cv::Mat& left, const cv::Mat& right) = 0;
  /// Searches only [min_disp, min_disp + num_disp) (num_disp a multiple of 16, inside the configured
  /// range); pixels whose match is not inside the band are invalid. The left strip the configured
  /// full range cannot see stays invalid too. Default (matchers without banding, e.g. the WLS ones):
  /// the full range, compute().
  virtual Disparity computeBand(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
    (void)min_disp;
    (void)num_disp;
    return compute(left, right);
  }
  /// As computeBand, but the left strip left invalid is the one the window itself cannot see
  /// (min_disp + num_disp - 1 columns), not the configured range's: a sliding search window
  /// (matcher.search_window_px) inside a wide configured range. Default: computeBand().
  virtual Disparity computeWindow(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) {
    return computeBand(left, right, min_disp, num_disp);
  }
  /// True if computeBand() and computeWindow() really narrow the search.
  virtual bool supportsBand() const { return false; }
  virtual std::string name() const = 0;
};

/// Throws lz::InputError (file "matcher") for an unknown type or bad parameter.
std::unique_ptr<StereoMatcher> makeMatcher(const MatcherConfig& cfg);

}  // namespace lz::stereo
