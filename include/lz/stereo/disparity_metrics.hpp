#pragma once
// Disparity accuracy against ground truth (Middlebury-style bad-pixel rates).
// Scored over pixels with known truth; a pixel the matcher marks invalid counts as bad.
#include <opencv2/core.hpp>
#include <vector>

#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

struct DisparityScore {
  size_t known = 0;               ///< pixels with known truth (inside the optional region mask)
  size_t valid = 0;               ///< of those, pixels the matcher marked valid
  std::vector<double> thresholds; ///< error thresholds (pixels), as passed in
  std::vector<double> bad;        ///< per threshold: share of known pixels that are invalid or |err| > threshold
  std::vector<double> bad_valid;  ///< per threshold: share of valid known pixels with |err| > threshold
  double density() const { return known ? double(valid) / double(known) : 0.0; }
};

/// est: a matcher's output; gt_px: CV_32F truth in pixels; known: CV_8U, nonzero where truth is known;
/// region: optional CV_8U mask restricting the scored pixels. Throws lz::InputError("disparity", ...)
/// if the sizes or types do not match.
DisparityScore scoreDisparity(const Disparity& est, const cv::Mat& gt_px, const cv::Mat& known,
                              const std::vector<double>& thresholds = {2.0, 4.0}, const cv::Mat& region = {});

/// Share (0..1) of known-truth pixels that are invalid or off by more than threshold_px.
double badPixelRate(const Disparity& est, const cv::Mat& gt_px, const cv::Mat& known, double threshold_px);

}  // namespace lz::stereo
