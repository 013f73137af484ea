#pragma once
// Timed, scored matcher runs for the evaluation tools (lz-eval stereo, lz-eval disparity-table).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "lz/stereo/disparity_metrics.hpp"
#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

/// The matcher types lz-eval knows, in the paper's Table 2 order.
const std::vector<std::string>& evaluatedMatchers();

struct MatcherRun {
  std::string matcher;     ///< the matcher type
  DisparityScore score;    ///< thresholds {4, 2}: bad[0] = bad-4, bad[1] = bad-2 (shares 0..1)
  double ms = 0;           ///< median wall time of the timed runs, milliseconds
  Disparity output;        ///< the last run's output
};

/// Builds the matcher of cfg.type, runs it once to warm up and `runs` (>= 1) more times, timed, and
/// scores the last output against gt_px/known (see scoreDisparity). Throws lz::InputError for a bad
/// config or mismatched sizes.
MatcherRun evaluateMatcher(const MatcherConfig& cfg, const cv::Mat& left, const cv::Mat& right,
                           const cv::Mat& gt_px, const cv::Mat& known, int runs);

}  // namespace lz::stereo
