#pragma once
// Matching on a region of interest: the footprint region of the rectified left image, plus
// a margin, at full resolution; the whole image at 1/coarse_scale resolution for the wider grid.
// The footprint decides the landing, so its points keep the full resolution (or, with max_box_px,
// a fixed ground sampling once its box is wide); the cells around it only colour the overlay and
// feed the next frame's hints, and get the coarse map, upsampled.
// Not thread-safe (one caller: the match node). Units: pixels of the rectified images.
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "lz/stereo/disparity_band.hpp"
#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

struct RegionConfig {
  bool enabled = false;           ///< match the footprint region at full resolution, the rest coarse
  double margin_m = 0.25;         ///< the region: footprint half side plus this, on the ground (m)
  int coarse_scale = 2;           ///< the rest of the image is matched at 1/this resolution (2 or 4)
  double max_region_share = 0.6;  ///< a region covering more of the image is matched whole, full resolution
  /// No region known yet (no height): the coarse pass alone, so the first frame does not pay for a
  /// full-resolution match of the whole image; that frame cannot vouch for the footprint. false =
  /// the whole image at full resolution then.
  bool coarse_until_known = true;
  /// Close to the ground: when the footprint box, at 1/coarse_scale resolution, still spans at least
  /// this many pixels on its shorter side, the coarse pass alone matches the whole image and decides
  /// (0 = never). Matching at 1/s resolution from height h samples the ground and resolves depth as
  /// full resolution does from s*h, so a box at least as wide as the full-resolution one at the top of
  /// the descent loses nothing the top already trusted; the cost stops growing as the drone descends.
  int close_min_box_px = 0;
  /// The fine pass's box at most this many pixels on its shorter side (0 = always full resolution).
  /// A larger box (the drone lower) is matched at the scale 2^(-k/8) that brings it under, never
  /// below 1/coarse_scale: the footprint keeps at least the ground sampling of the height where its
  /// box first reached this size, and the fine pass's cost stops growing with it. With
  /// close_min_box_px the same number, the scale runs down to 1/coarse_scale where the coarse pass
  /// takes over.
  int max_box_px = 0;
};

/// Throws lz::InputError("matcher", "matcher.region_<key>", expected) for a bad field.
void validateRegionConfig(const RegionConfig& cfg);

/// The matcher settings for the coarse pass: disparities, window and texture threshold scaled down.
MatcherConfig coarseMatcherConfig(const MatcherConfig& full, int scale);
/// The same for images resized by `scale` in (0, 1] (coarseMatcherConfig(full, s) = this at 1/s):
/// the disparity range's ends scaled (rounded outwards, num_disparities a multiple of 16), the
/// window scaled (odd, at least 5), the texture threshold with the window's area, the speckle window
/// with the image's.
MatcherConfig scaledMatcherConfig(const MatcherConfig& full, double scale);

class RegionMatch {
 public:
  struct Result {
    Disparity disparity;   ///< full size: the region from the full-resolution pass, the rest upsampled
    cv::Rect region;       ///< the full-resolution rectangle (the whole image when used_region is false)
    bool used_region = false;  ///< false: one full-resolution pass over the whole image, or coarse_only
    bool coarse_only = false;  ///< no region was given (coarse_until_known): the coarse pass alone, upsampled
    bool close = false;        ///< close_min_box_px: the coarse pass alone decides (the box is wide enough)
    /// used_region: the scale the region was matched at (1 = full resolution; below 1 with
    /// max_box_px). The disparities are in full-resolution pixels either way.
    double fine_scale = 1.0;
  };

  /// fine: the configured matcher (must outlive this object); full: its settings.
  RegionMatch(StereoMatcher& fine, const MatcherConfig& full, const RegionConfig& cfg);

  /// Matches a whole image pair at full resolution (e.g. a BandedMatch on the altitude's band).
  using WholeImage = std::function<Disparity(const cv::Mat& left, const cv::Mat& right)>;

  /// region: the footprint's outline in rectified-left pixels (any polygon); empty = not known yet,
  /// and then the whole image is matched coarse only (coarse_until_known) or at full resolution.
  /// whole: used instead of the fine matcher when the whole image is matched at full resolution
  /// (region too large or missing the image); empty = the fine matcher's compute().
  /// window (may be null): the sliding search window (chooseSearchWindow), in full-resolution
  /// disparities inside the configured range: every pass searches it, scaled to the pass
  /// (scaleBand), with computeWindow(), and the crops' left margins follow its end. Null = the
  /// configured range. The matchers must supportsBand() (validated with the config).
  Result compute(const cv::Mat& left, const cv::Mat& right, const std::vector<cv::Point2f>& region,
                 const WholeImage& whole = {}, const DisparityBand* window = nullptr);

  /// The full-resolution rectangle for an outline: its bounding box, widened by the matching window
  /// and (to the left) by the disparity range so that every pixel of the box sees the whole range,
  /// clipped to the image. Empty if the outline misses the image.
  cv::Rect fineCrop(const std::vector<cv::Point2f>& region, cv::Size image, cv::Rect* box = nullptr,
                    const DisparityBand* window = nullptr) const;

 private:
  /// fineCrop for a pass at `scale` with matcher settings m: the margins in m's pixels, rounded up.
  cv::Rect scaledCrop(const cv::Rect& box, cv::Size image, const MatcherConfig& m, double scale) const;

  StereoMatcher& fine_;
  MatcherConfig full_;
  RegionConfig cfg_;
  std::unique_ptr<StereoMatcher> coarse_;
  struct ScaledPass {
    MatcherConfig cfg;                       ///< scaledMatcherConfig(full_, scale)
    std::unique_ptr<StereoMatcher> matcher;  ///< made from cfg
  };
  /// max_box_px: the pass of scale 2^(-k/8) at index k - 1, k = 1 .. 8 log2(coarse_scale), made up
  /// front (no allocation of a new matcher mid-flight).
  std::vector<ScaledPass> scaled_;
};

}  // namespace lz::stereo
