#include "lz/stereo/matcher.hpp"

#include <cmath>
#include <string>

#include "lz/core/error.hpp"
#include "lz/stereo/block_matcher.hpp"
#include "lz/stereo/elas_matcher.hpp"
#include "lz/stereo/sgbm_matcher.hpp"
#include "lz/stereo/wls_matcher.hpp"

namespace lz::stereo {

namespace {

void require(bool ok, const char* key, const std::string& expected) {
  if (!ok) throw InputError("matcher", std::string("matcher.") + key, expected);
}

}  // namespace

void validateMatcherConfig(const MatcherConfig& c) {
  require(c.type == "bm" || c.type == "bm_wls_lrc" || c.type == "sgbm" || c.type == "sgbm_wls_lrc" || c.type == "elas",
          "type", "one of: bm, bm_wls_lrc, sgbm, sgbm_wls_lrc, elas");
  require(c.num_disparities >= 16 && c.num_disparities <= 512 && c.num_disparities % 16 == 0, "num_disparities",
          "a multiple of 16 in [16, 512]");
  require(c.min_disparity >= 0 && c.min_disparity <= 256, "min_disparity", "an integer in [0, 256]");
  require(c.block_size >= 5 && c.block_size <= 51 && c.block_size % 2 == 1, "block_size", "an odd integer in [5, 51]");
  require(c.texture_threshold >= 0, "texture_threshold", "an integer >= 0");
  require(c.uniqueness_ratio >= 0 && c.uniqueness_ratio <= 100, "uniqueness_ratio", "a percentage in [0, 100]");
  require(c.speckle_window >= 0, "speckle_window", "an integer >= 0 (0 = off)");
  require(c.speckle_range >= 0, "speckle_range", "an integer >= 0");
  require(c.pre_filter_cap >= 1 && c.pre_filter_cap <= 63, "pre_filter_cap", "an integer in [1, 63]");
  require(c.disp12_max_diff >= -1, "disp12_max_diff", "an integer >= -1 (-1 = off)");
  require(c.sgbm_mode == "sgbm" || c.sgbm_mode == "hh" || c.sgbm_mode == "sgbm_3way" || c.sgbm_mode == "hh4",
          "sgbm_mode", "one of: sgbm, hh, sgbm_3way, hh4");
  require(c.p1 >= 0, "p1", "an integer >= 0 (0 = 8 * block_size^2)");
  require(c.p2 >= 0, "p2", "an integer >= 0 (0 = 32 * block_size^2)");
  require(SgbmMatcher::effectiveP2(c) > SgbmMatcher::effectiveP1(c), "p2", "greater than p1");
  require(std::isfinite(c.wls_lambda) && c.wls_lambda >= 0, "wls_lambda", "a finite number >= 0");
  require(std::isfinite(c.wls_sigma) && c.wls_sigma > 0, "wls_sigma", "a finite number > 0");
  require(std::isfinite(c.lrc_max_diff_px) && c.lrc_max_diff_px >= 0 && c.lrc_max_diff_px <= 64, "lrc_max_diff_px",
          "a number of pixels in [0, 64]");
  require(std::isfinite(c.min_confidence) && c.min_confidence >= 0 && c.min_confidence < 255, "min_confidence",
          "a number in [0, 255)");
}

void setSearchRange(Disparity& d, const MatcherConfig& cfg, double to_full) {
  d.search_min_px = static_cast<float>(cfg.min_disparity * to_full);
  d.search_end_px = static_cast<float>((cfg.min_disparity + cfg.num_disparities) * to_full);
  d.search_step_px = static_cast<float>(to_full);
}

std::unique_ptr<StereoMatcher> makeMatcher(const MatcherConfig& cfg) {
  validateMatcherConfig(cfg);
  if (cfg.type == "bm") return std::make_unique<BlockMatcher>(cfg);
  if (cfg.type == "sgbm") return std::make_unique<SgbmMatcher>(cfg);
  if (cfg.type == "bm_wls_lrc") return std::make_unique<WlsMatcher>(cfg, BlockMatcher(cfg).cvMatcher(), cfg.type);
  if (cfg.type == "sgbm_wls_lrc") return std::make_unique<WlsMatcher>(cfg, SgbmMatcher(cfg).cvMatcher(), cfg.type);
  if (cfg.type == "elas") return std::make_unique<ElasMatcher>(cfg, cfg.elas);
  throw InputError("matcher", "matcher.type", "one of: bm, bm_wls_lrc, sgbm, sgbm_wls_lrc, elas");
}

}  // namespace lz::stereo
