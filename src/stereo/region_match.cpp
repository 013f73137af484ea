#include "lz/stereo/region_match.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "lz/core/error.hpp"

namespace lz::stereo {

void validateRegionConfig(const RegionConfig& c) {
  if (!(c.margin_m >= 0 && c.margin_m <= 10)) {
    throw InputError("matcher", "matcher.region_margin_m", fmt::format("a margin in [0, 10] m, got {}", c.margin_m));
  }
  if (c.coarse_scale != 2 && c.coarse_scale != 4) {
    throw InputError("matcher", "matcher.region_coarse_scale", fmt::format("2 or 4, got {}", c.coarse_scale));
  }
  if (!(c.max_region_share > 0 && c.max_region_share <= 1)) {
    throw InputError("matcher", "matcher.region_max_share", fmt::format("a share in (0, 1], got {}", c.max_region_share));
  }
  if (!(c.close_min_box_px >= 0 && c.close_min_box_px <= 65535)) {
    throw InputError("matcher", "matcher.region_close_min_box_px",
                     fmt::format("a pixel count in [0, 65535] (0 = off), got {}", c.close_min_box_px));
  }
  if (!(c.max_box_px == 0 || (c.max_box_px >= 32 && c.max_box_px <= 65535))) {
    throw InputError("matcher", "matcher.region_max_box_px",
                     fmt::format("0 (off) or a pixel count in [32, 65535], got {}", c.max_box_px));
  }
}

MatcherConfig coarseMatcherConfig(const MatcherConfig& full, int scale) {
  return scaledMatcherConfig(full, 1.0 / scale);
}

MatcherConfig scaledMatcherConfig(const MatcherConfig& full, double scale) {
  constexpr double kEps = 1e-9;  // 64 * 2^(-1/8) * 2^(1/8) must not round up to 65
  MatcherConfig c = full;
  c.min_disparity = static_cast<int>(std::floor(full.min_disparity * scale + kEps));
  const int need = full.min_disparity + full.num_disparities;  // the full range's end, in full-resolution px
  const int end = static_cast<int>(std::ceil(need * scale - kEps));
  c.num_disparities = std::max(16, ((end - c.min_disparity + 15) / 16) * 16);
  int b = static_cast<int>(std::floor(full.block_size * scale + kEps));
  if (b % 2 == 0) ++b;
  c.block_size = std::max(5, b);
  // BM's texture threshold is a sum over the window: scale it with the window's area.
  const double area = static_cast<double>(c.block_size * c.block_size) / (full.block_size * full.block_size);
  c.texture_threshold = static_cast<int>(std::lround(full.texture_threshold * area));
  c.speckle_window = static_cast<int>(std::floor(full.speckle_window * scale * scale + kEps));
  return c;
}

namespace {
constexpr int kStepsPerOctave = 8;  // max_box_px: scales 2^(-k/8)
double levelScale(int k) { return std::exp2(-static_cast<double>(k) / kStepsPerOctave); }
}  // namespace

RegionMatch::RegionMatch(StereoMatcher& fine, const MatcherConfig& full, const RegionConfig& cfg)
    : fine_(fine), full_(full), cfg_(cfg) {
  validateRegionConfig(cfg_);
  if (cfg_.enabled) coarse_ = makeMatcher(coarseMatcherConfig(full_, cfg_.coarse_scale));
  if (cfg_.enabled && cfg_.max_box_px > 0) {
    const int levels = kStepsPerOctave * (cfg_.coarse_scale == 4 ? 2 : 1);
    for (int k = 1; k <= levels; ++k) {
      MatcherConfig c = scaledMatcherConfig(full_, levelScale(k));
      auto m = makeMatcher(c);
      scaled_.push_back({std::move(c), std::move(m)});
    }
  }
}

cv::Rect RegionMatch::scaledCrop(const cv::Rect& box, cv::Size image, const MatcherConfig& m, double scale) const {
  // Below full resolution, one pixel of m's more: resizing may shift the box's edge by half of one.
  const int extra = scale < 1.0 ? 1 : 0;
  const int half = static_cast<int>(std::ceil((m.block_size / 2 + extra) / scale));
  const int left = static_cast<int>(std::ceil((m.min_disparity + m.num_disparities + m.block_size / 2 + extra) / scale));
  const cv::Rect crop(cv::Point(box.x - left, box.y - half), cv::Point(box.br().x + half, box.br().y + half));
  return crop & cv::Rect(0, 0, image.width, image.height);
}

cv::Rect RegionMatch::fineCrop(const std::vector<cv::Point2f>& region, cv::Size image, cv::Rect* box_out,
                               const DisparityBand* window) const {
  if (region.empty()) return {};
  float x0 = region[0].x, x1 = region[0].x, y0 = region[0].y, y1 = region[0].y;
  for (const auto& p : region) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return {};
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  const cv::Rect whole(0, 0, image.width, image.height);
  const cv::Rect box = cv::Rect(cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
                                cv::Point(static_cast<int>(std::ceil(x1)) + 1, static_cast<int>(std::ceil(y1)) + 1)) &
                       whole;
  if (box.empty()) return {};
  if (box_out) *box_out = box;
  return scaledCrop(box, image, window ? withRange(full_, *window) : full_, 1.0);
}

RegionMatch::Result RegionMatch::compute(const cv::Mat& left, const cv::Mat& right,
                                         const std::vector<cv::Point2f>& region, const WholeImage& whole,
                                         const DisparityBand* window) {
  Result r;
  const cv::Size size = left.size();
  r.region = cv::Rect(0, 0, size.width, size.height);
  // One pass of `m` (the pass's configured matcher) on the window scaled to it, or on its range.
  auto pass = [&](StereoMatcher& m, const MatcherConfig& cfg, double scale, const cv::Mat& l, const cv::Mat& rt,
                  MatcherConfig& searched) {
    if (!window) {
      searched = cfg;
      return m.compute(l, rt);
    }
    const DisparityBand w = scaleBand(*window, scale, cfg);
    searched = withRange(cfg, w);
    return m.computeWindow(l, rt, w.min_disp, w.num_disp);
  };
  cv::Rect box;
  const cv::Rect crop = cfg_.enabled ? fineCrop(region, size, &box, window) : cv::Rect();
  const bool coarse_only = cfg_.enabled && cfg_.coarse_until_known && region.empty();
  const bool close = cfg_.enabled && cfg_.close_min_box_px > 0 && !crop.empty() &&
                     std::min(box.width, box.height) >= cfg_.close_min_box_px * cfg_.coarse_scale;
  if (!coarse_only && !close && (crop.empty() || static_cast<double>(crop.area()) > cfg_.max_region_share * size.area())) {
    if (whole) {
      r.disparity = whole(left, right);  // the callee records its own range (a band)
      if (r.disparity.search_end_px <= 0) setSearchRange(r.disparity, full_);
    } else {
      MatcherConfig searched;
      r.disparity = pass(fine_, full_, 1.0, left, right, searched);
      setSearchRange(r.disparity, searched);
    }
    return r;
  }
  // The coarse pass over the whole image, upsampled to full size (disparities in full-size pixels).
  const int s = cfg_.coarse_scale;
  const cv::Size small(std::max(1, size.width / s), std::max(1, size.height / s));
  cv::Mat ls, rs;
  cv::resize(left, ls, small, 0, 0, cv::INTER_AREA);
  cv::resize(right, rs, small, 0, 0, cv::INTER_AREA);
  MatcherConfig coarse_searched;
  const Disparity coarse = pass(*coarse_, coarseMatcherConfig(full_, s), 1.0 / s, ls, rs, coarse_searched);
  cv::resize(coarse.disp_px, r.disparity.disp_px, size, 0, 0, cv::INTER_NEAREST);
  r.disparity.disp_px *= static_cast<double>(size.width) / small.width;
  cv::resize(coarse.valid, r.disparity.valid, size, 0, 0, cv::INTER_NEAREST);
  setSearchRange(r.disparity, coarse_searched, static_cast<double>(size.width) / small.width);
  if (coarse_only || close) {
    r.coarse_only = coarse_only;
    r.close = close;
    return r;
  }
  // The fine pass over the crop (full resolution, or max_box_px's scale); its box (where the whole
  // range was searched) replaces the coarse values.
  int level = 0;  // 0 = full resolution, else the scale 2^(-level/8)
  const int box_side = std::min(box.width, box.height);
  if (!scaled_.empty() && box_side > cfg_.max_box_px) {
    const double want = static_cast<double>(cfg_.max_box_px) / box_side;  // the largest scale that fits
    level = static_cast<int>(std::ceil(-kStepsPerOctave * std::log2(want) - 1e-9));
    level = std::clamp(level, 1, static_cast<int>(scaled_.size()));
  }
  // The fine pass's disparities and validity over its crop, in full-resolution pixels.
  cv::Rect fine_crop = crop;
  cv::Mat d, v;
  if (level == 0) {
    MatcherConfig searched;
    Disparity fine = pass(fine_, full_, 1.0, left(crop).clone(), right(crop).clone(), searched);
    d = std::move(fine.disp_px);
    v = std::move(fine.valid);
    setSearchRange(r.disparity, searched);
  } else {
    const double t = levelScale(level);
    const ScaledPass& sp = scaled_[static_cast<size_t>(level - 1)];
    const MatcherConfig crop_range = window ? withRange(sp.cfg, scaleBand(*window, t, sp.cfg)) : sp.cfg;
    fine_crop = scaledCrop(box, size, crop_range, t);
    const cv::Size small_crop(std::max(1, static_cast<int>(std::lround(fine_crop.width * t))),
                              std::max(1, static_cast<int>(std::lround(fine_crop.height * t))));
    cv::Mat lc, rc;
    cv::resize(left(fine_crop), lc, small_crop, 0, 0, cv::INTER_AREA);
    cv::resize(right(fine_crop), rc, small_crop, 0, 0, cv::INTER_AREA);
    MatcherConfig searched;
    const Disparity fine = pass(*sp.matcher, sp.cfg, t, lc, rc, searched);
    // Back to the crop's full-resolution pixels: a disparity scales with the width.
    cv::resize(fine.disp_px, d, fine_crop.size(), 0, 0, cv::INTER_NEAREST);
    d *= static_cast<double>(fine_crop.width) / small_crop.width;
    cv::resize(fine.valid, v, fine_crop.size(), 0, 0, cv::INTER_NEAREST);
    setSearchRange(r.disparity, searched, static_cast<double>(fine_crop.width) / small_crop.width);
    r.fine_scale = t;
  }
  const cv::Rect in_crop(box.x - fine_crop.x, box.y - fine_crop.y, box.width, box.height);
  d(in_crop).copyTo(r.disparity.disp_px(box));
  v(in_crop).copyTo(r.disparity.valid(box));
  r.region = box;
  r.used_region = true;
  return r;
}

}  // namespace lz::stereo
