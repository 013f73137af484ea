#include "lz/stereo/matcher.hpp"

#include "lz/core/error.hpp"
#include "lz/stereo/block_matcher.hpp"

namespace lz::stereo {

std::unique_ptr<StereoMatcher> makeMatcher(const MatcherConfig& cfg) {
  if (cfg.type == "bm") return std::make_unique<BlockMatcher>(cfg);
  throw InputError("matcher", "matcher.type", "one of: bm");
}

}  // namespace lz::stereo
