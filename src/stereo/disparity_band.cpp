#include "lz/stereo/disparity_band.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace lz::stereo {

DisparityBand chooseBand(double hint_m, double fb_px_m, const MatcherConfig& full, const BandConfig& cfg) {
  const DisparityBand whole{full.min_disparity, full.num_disparities};
  if (!std::isfinite(hint_m) || !(hint_m > 0) || !std::isfinite(fb_px_m) || !(fb_px_m > 0)) return whole;
  const double lo = fb_px_m / (hint_m + std::max(0.0, cfg.below_m)) - cfg.margin_px;
  const double top_h = hint_m - std::max(0.0, cfg.obstacle_m);
  // An obstacle reaching the camera (or above it) can have any disparity: the whole range.
  if (!(top_h > 0)) return whole;
  const double hi = fb_px_m / top_h + cfg.margin_px;
  if (!(hi < static_cast<double>(whole.end()))) {
    // The top is at or beyond the full range: keep the range's top and only cut the bottom.
    const int lo_i = std::max(whole.min_disp, static_cast<int>(std::floor(lo)));
    const int n = std::min(whole.num_disp, (whole.end() - lo_i + 15) / 16 * 16);
    return {whole.end() - n, n};
  }
  int lo_i = std::max(whole.min_disp, static_cast<int>(std::floor(lo)));
  const int hi_i = static_cast<int>(std::ceil(hi));
  const int n = std::min(whole.num_disp, std::max(16, (hi_i - lo_i + 15) / 16 * 16));
  lo_i = std::clamp(lo_i, whole.min_disp, whole.end() - n);
  return {lo_i, n};
}

DisparityBand chooseSearchWindow(double hint_m, double fb_px_m, const MatcherConfig& full, int width) {
  const int n = std::clamp((width + 15) / 16 * 16, 16, full.num_disparities);
  const int first = full.min_disparity, last = full.min_disparity + full.num_disparities - n;
  if (!std::isfinite(hint_m) || !(hint_m > 0) || !std::isfinite(fb_px_m) || !(fb_px_m > 0)) return {first, n};
  const double lo = fb_px_m / (kWindowFarFactor * hint_m);
  return {std::clamp(static_cast<int>(std::floor(lo)), first, last), n};
}

DisparityBand scaleBand(const DisparityBand& window, double scale, const MatcherConfig& pass) {
  constexpr double kEps = 1e-9;  // as scaledMatcherConfig: exact multiples stay exact
  const int lo = static_cast<int>(std::floor(window.min_disp * scale + kEps));
  const int end = static_cast<int>(std::ceil(window.end() * scale - kEps));
  const int n = std::clamp((end - lo + 15) / 16 * 16, 16, pass.num_disparities);
  return {std::clamp(lo, pass.min_disparity, pass.min_disparity + pass.num_disparities - n), n};
}

MatcherConfig withRange(MatcherConfig pass, const DisparityBand& band) {
  pass.min_disparity = band.min_disp;
  pass.num_disparities = band.num_disp;
  return pass;
}

bool isFullRange(const DisparityBand& band, const MatcherConfig& full) {
  return band.min_disp <= full.min_disparity && band.end() >= full.min_disparity + full.num_disparities;
}

namespace {

/// The middle half of an image in x and y, where the footprint is.
cv::Rect centralRegion(cv::Size s) { return {s.width / 4, s.height / 4, std::max(1, s.width / 2), std::max(1, s.height / 2)}; }

}  // namespace

double BandedMatch::centralValidShare(const cv::Mat& valid) {
  if (valid.empty()) return 0;
  const cv::Rect c = centralRegion(valid.size());
  return static_cast<double>(cv::countNonZero(valid(c))) / static_cast<double>(c.area());
}

BandedMatch::BandedMatch(StereoMatcher& matcher, const MatcherConfig& full, const BandConfig& cfg, double fb_px_m)
    : matcher_(matcher), full_(full), cfg_(cfg), fb_(fb_px_m) {}

Disparity BandedMatch::full(const cv::Mat& left, const cv::Mat& right) {
  Disparity d = matcher_.compute(left, right);
  setSearchRange(d, full_);
  ref_valid_share_ = centralValidShare(d.valid);
  return d;
}

BandedMatch::Result BandedMatch::compute(const cv::Mat& left, const cv::Mat& right, double hint_m) {
  Result res;
  res.band = {full_.min_disparity, full_.num_disparities};
  const DisparityBand band = chooseBand(hint_m, fb_, full_, cfg_);
  // No band before a full-range frame has given the reference valid share.
  if (!cfg_.enabled || !matcher_.supportsBand() || isFullRange(band, full_) || ref_valid_share_ < 0) {
    res.disparity = full(left, right);
    return res;
  }

  Disparity d = matcher_.computeBand(left, right, band.min_disp, band.num_disp);
  const cv::Rect c = centralRegion(d.valid.size());
  const cv::Mat disp = d.disp_px(c), valid = d.valid(c);
  const bool lo_inner = band.min_disp > full_.min_disparity;
  const bool hi_inner = band.end() < full_.min_disparity + full_.num_disparities;
  const float lo_edge = static_cast<float>(band.min_disp) + 1.0f;
  const float hi_edge = static_cast<float>(band.end() - 1) - 1.0f;
  size_t n_valid = 0, n_edge = 0;
  for (int v = 0; v < disp.rows; ++v) {
    const float* dr = disp.ptr<float>(v);
    const uchar* vr = valid.ptr<uchar>(v);
    for (int u = 0; u < disp.cols; ++u) {
      if (vr[u] == 0) continue;
      ++n_valid;
      n_edge += ((lo_inner && dr[u] <= lo_edge) || (hi_inner && dr[u] >= hi_edge)) ? 1 : 0;
    }
  }
  const double share = static_cast<double>(n_valid) / static_cast<double>(c.area());
  const double edge = n_valid > 0 ? static_cast<double>(n_edge) / static_cast<double>(n_valid) : 0.0;
  if (share < cfg_.min_valid_ratio * ref_valid_share_) {
    res.why = fmt::format("central valid share {:.3f} < {:.2f} x {:.3f}", share, cfg_.min_valid_ratio, ref_valid_share_);
  } else if (edge > cfg_.max_edge_share) {
    res.why = fmt::format("{:.0f}% of central valid disparities at a band edge", 100 * edge);
  }
  if (!res.why.empty()) {
    res.fell_back = true;
    res.disparity = full(left, right);
    return res;
  }
  res.disparity = std::move(d);
  res.disparity.search_min_px = static_cast<float>(band.min_disp);
  res.disparity.search_end_px = static_cast<float>(band.end());
  res.disparity.search_step_px = 1.0f;
  res.band = band;
  res.banded = true;
  return res;
}

}  // namespace lz::stereo
