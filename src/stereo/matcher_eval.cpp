#include "lz/stereo/matcher_eval.hpp"

#include <algorithm>
#include <chrono>

#include "lz/core/error.hpp"

namespace lz::stereo {

const std::vector<std::string>& evaluatedMatchers() {
  static const std::vector<std::string> kMatchers = {"bm", "bm_wls_lrc", "sgbm", "sgbm_wls_lrc", "elas"};
  return kMatchers;
}

MatcherRun evaluateMatcher(const MatcherConfig& cfg, const cv::Mat& left, const cv::Mat& right,
                           const cv::Mat& gt_px, const cv::Mat& known, int runs) {
  if (runs < 1) throw InputError("evaluation", "runs", ">= 1 timed run");
  auto matcher = makeMatcher(cfg);
  MatcherRun r;
  r.matcher = cfg.type;
  r.output = matcher->compute(left, right);  // warm-up
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    r.output = matcher->compute(left, right);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  r.ms = ms[ms.size() / 2];
  r.score = scoreDisparity(r.output, gt_px, known, {4.0, 2.0});
  return r;
}

}  // namespace lz::stereo
