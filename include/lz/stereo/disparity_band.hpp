#pragma once
// Disparity band from an altitude hint: search only the disparities the ground and obstacles up to a
// configured height can produce, and fall back to the full range when the banded result looks wrong.
// Plain single-threaded code (no TBB); one BandedMatch per matcher instance.
#include <string>

#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

struct BandConfig {
  bool enabled = false;           ///< limit the search to a band around the expected ground disparity
  double obstacle_m = 1.0;        ///< the band covers obstacles up to this height above the ground
  double below_m = 1.0;           ///< and ground up to this far below the hint (slopes, hint error)
  int margin_px = 8;              ///< extra disparities on both ends of the band
  double min_valid_ratio = 0.5;   ///< fall back if the central valid share < this * the last full-range share
  double max_edge_share = 0.2;    ///< fall back if more of the central valid pixels sit at an inner band edge
};

/// A search range [min_disp, min_disp + num_disp); num_disp is a multiple of 16.
struct DisparityBand {
  int min_disp = 0;
  int num_disp = 16;
  int end() const { return min_disp + num_disp; }
};

/// The band for a camera height hint_m (metres above the ground), focal * baseline fb_px_m (pixel
/// metres) and the configured full range [full.min_disparity, + full.num_disparities):
/// [fb / (h + below_m) - margin, fb / (h - obstacle_m) + margin), the width rounded up to a multiple
/// of 16 and the whole clamped into the full range. A hint that is not finite and > 0 gives the full range.
DisparityBand chooseBand(double hint_m, double fb_px_m, const MatcherConfig& full, const BandConfig& cfg);

/// The sliding search window (matcher.search_window_px): `width` disparities (a multiple of 16)
/// from fb / (kWindowFarFactor * h) on, so that the ground, and anything down to that many times the
/// height, stays in view, while the window's near end, fb / (lo + width), comes down with the drone:
/// the search costs the same at every height and reaches closer the lower it flies. Clamped into
/// the configured range [full.min_disparity, + full.num_disparities), which bounds how close it can
/// reach. A hint that is not finite and > 0 gives the range's first `width` disparities (the top of
/// a descent's view).
DisparityBand chooseSearchWindow(double hint_m, double fb_px_m, const MatcherConfig& full, int width);
/// The window's far end is this many times the camera height (the ground and holes as deep as the height).
constexpr double kWindowFarFactor = 2.0;
/// A window of full-resolution disparities in a pass at `scale` (0 < scale <= 1) whose own range is
/// pass: the ends scaled and rounded outwards, the width a multiple of 16, clamped into pass's range.
DisparityBand scaleBand(const DisparityBand& window, double scale, const MatcherConfig& pass);

/// pass with its range replaced by band: the settings a pass searching that band ran with (for
/// setSearchRange and the crops' margins).
MatcherConfig withRange(MatcherConfig pass, const DisparityBand& band);

/// True if band is the whole configured range.
bool isFullRange(const DisparityBand& band, const MatcherConfig& full);

/// Runs a matcher on the band chosen from a hint (the full range until one full-range frame has set
/// the reference valid share); reruns the full range when the banded result is suspicious: the valid share of the central image region (middle half in x and y) falls below
/// min_valid_ratio times the last full-range frame's, or more than max_edge_share of the central
/// valid disparities lie within 1 px of a band end that is not an end of the full range.
class BandedMatch {
 public:
  struct Result {
    Disparity disparity;
    DisparityBand band;       ///< the range actually searched last (full range after a fallback)
    bool banded = false;      ///< the result comes from a band narrower than the full range
    bool fell_back = false;   ///< a band was tried and rejected; the result is the full range
    std::string why;          ///< fallback reason ("" if none)
  };

  /// matcher must outlive this object. fb_px_m: rectified focal length (px) times baseline (m).
  BandedMatch(StereoMatcher& matcher, const MatcherConfig& full, const BandConfig& cfg, double fb_px_m);
  /// hint_m: camera height above the ground (NaN = unknown: full range).
  Result compute(const cv::Mat& left, const cv::Mat& right, double hint_m);

  /// Valid share of the middle half (x and y) of a validity mask.
  static double centralValidShare(const cv::Mat& valid);

 private:
  Disparity full(const cv::Mat& left, const cv::Mat& right);
  StereoMatcher& matcher_;
  MatcherConfig full_;
  BandConfig cfg_;
  double fb_;
  double ref_valid_share_ = -1;  // central valid share of the last full-range result (-1 = none yet)
};

}  // namespace lz::stereo
