#include "lz/fusion/fusion_rules.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lz/core/error.hpp"

namespace lz::fusion {

void validateFusionConfig(const FusionConfig& cfg) {
  if (cfg.cues != "both" && cfg.cues != "stereo" && cfg.cues != "mono") {
    throw InputError("fusion", "fusion.cues", "one of both|stereo|mono, got '" + cfg.cues + "'");
  }
  if (!(cfg.mono_max_error_px > 0 && cfg.mono_max_error_px < 1000)) {
    throw InputError("fusion", "fusion.mono_max_error_px", "a homography error limit in (0, 1000) px");
  }
  if (!(cfg.mono_min_tracked_fraction >= 0 && cfg.mono_min_tracked_fraction <= 1)) {
    throw InputError("fusion", "fusion.mono_min_tracked_fraction", "a fraction in [0, 1]");
  }
  if (cfg.mono_warmup_frames < 1 || cfg.mono_warmup_frames > 1000) {
    throw InputError("fusion", "fusion.mono_warmup_frames", "1..1000 frames");
  }
  if (cfg.mono_region != "footprint" && cfg.mono_region != "image") {
    throw InputError("fusion", "fusion.mono_region", "one of footprint|image, got '" + cfg.mono_region + "'");
  }
  if (!(cfg.mono_region_margin_m >= 0 && cfg.mono_region_margin_m <= 10)) {
    throw InputError("fusion", "fusion.mono_region_margin_m", "a margin in [0, 10] m");
  }
  if (!(cfg.resolving_max_descent >= 0 && cfg.resolving_max_descent <= 1)) {
    throw InputError("fusion", "fusion.resolving_max_descent", "a fraction of the height in [0, 1]");
  }
  if (!(cfg.nonrigid_hold_s >= 0 && cfg.nonrigid_hold_s <= 60)) {
    throw InputError("fusion", "fusion.nonrigid_hold_s", "a hold in [0, 60] s");
  }
  if (!(cfg.nonrigid_clearing_s >= 0 && cfg.nonrigid_clearing_s <= 60)) {
    throw InputError("fusion", "fusion.nonrigid_clearing_s", "a time in [0, 60] s");
  }
  if (!(cfg.nonrigid_clearing_ratio > 0 && cfg.nonrigid_clearing_ratio <= 1)) {
    throw InputError("fusion", "fusion.nonrigid_clearing_ratio", "a fraction in (0, 1]");
  }
}

double decidingMonoError(const mono::HomographyResult& r, const FusionConfig& cfg, bool* region_used) {
  const bool region = cfg.mono_region == "footprint" && r.region_valid && std::isfinite(r.e_region_filtered_px);
  if (region_used != nullptr) *region_used = region;
  if (!r.valid) return std::nan("");
  return region ? r.e_region_filtered_px : r.e_filtered_px;
}

namespace {

/// One cue's say: a veto (ABORT), no vouch (UNKNOWN) or a vouch, with its reason.
struct Say {
  enum Kind { Vouch, NoVouch, Veto } kind = NoVouch;
  std::string reason;
  bool resolving = false;  ///< NoVouch only from depth noise
};

Say stereoSays(const FusionInput& in, const FusionConfig& cfg) {
  if (in.stereo != nullptr && in.stereo->safety == terrain::CellSafety::Unsafe) {
    return {Say::Veto, "stereo: " + in.stereo->reason};  // geometry seen is enough to abort
  }
  if (!in.stereo_error.empty()) return {Say::NoVouch, "error: " + in.stereo_error};
  if (!in.attitude_ok) return {Say::NoVouch, in.attitude_why.empty() ? std::string("imu: no attitude") : in.attitude_why};
  if (in.stereo == nullptr) return {Say::NoVouch, "stereo: no result"};
  if (in.stereo->safety == terrain::CellSafety::Unknown) {
    const double from = in.resolving_from_height_m, now = in.stereo_height_m;
    const double came_down_m = std::isfinite(from) && std::isfinite(now) ? from - now : 0.0;
    if (in.stereo->resolving && from > 0 && came_down_m >= cfg.resolving_max_descent * from) {
      // Noise changes with the view; a cell over its limit all the way down here is the ground's shape.
      std::string why = in.stereo->reason;
      const std::string hint = ": descend to resolve";
      if (why.size() >= hint.size() && why.compare(why.size() - hint.size(), hint.size(), hint) == 0) {
        why.resize(why.size() - hint.size());
      }
      return {Say::Veto, fmt::format("stereo: {}, still after coming down {:.2f} m from {:.2f} m: persistent, not noise",
                                     why, came_down_m, from)};
    }
    return {Say::NoVouch, "stereo: " + in.stereo->reason, in.stereo->resolving};
  }
  return {Say::Vouch, "stereo: ok"};
}

Say monoSays(const FusionInput& in, const FusionConfig& cfg) {
  const mono::HomographyResult* m = in.mono;
  bool region = false;
  const double e = m != nullptr ? decidingMonoError(*m, cfg, &region) : std::nan("");
  if (std::isfinite(e) && e > cfg.mono_max_error_px) {
    return {Say::Veto, fmt::format("mono: non-rigid surface ({}homography error {:.2f} px > {:.2f})",
                                   region ? "footprint " : "", e, cfg.mono_max_error_px)};
  }
  if (!in.mono_error.empty()) return {Say::NoVouch, "error: " + in.mono_error};
  if (m == nullptr) return {Say::NoVouch, "mono: no result"};
  if (m->tracking_ran && m->tracked_fraction < cfg.mono_min_tracked_fraction) {
    return {Say::NoVouch, fmt::format("mono: too little texture (tracked {:.2f} < {:.2f})", m->tracked_fraction,
                                      cfg.mono_min_tracked_fraction)};
  }
  if (!m->valid) return {Say::NoVouch, "mono: " + (m->reason.empty() ? std::string("no estimate") : m->reason)};
  if (in.mono_valid_frames < cfg.mono_warmup_frames) {
    return {Say::NoVouch, fmt::format("mono: warming up ({} of {} frames)", in.mono_valid_frames, cfg.mono_warmup_frames)};
  }
  return {Say::Vouch, "mono: ok"};
}

}  // namespace

FusedDecision fuse(const FusionInput& in, const FusionConfig& cfg) {
  std::vector<Say> says;
  if (cfg.cues != "mono") says.push_back(stereoSays(in, cfg));
  if (cfg.cues != "stereo") says.push_back(monoSays(in, cfg));
  const bool nonrigid = cfg.cues != "stereo" && says.back().kind == Say::Veto;
  const double e_mono = in.mono != nullptr ? decidingMonoError(*in.mono, cfg) : std::nan("");
  bool hold = false;
  if (nonrigid && cfg.cues == "both" && says.front().kind == Say::Vouch && cfg.nonrigid_hold_s > 0) {
    // The hold: stereo vouches for firm level ground under a non-rigid surface.
    Say& mono = says.back();
    const double peak = std::max(in.nonrigid_peak_px, e_mono);
    const bool clearing = in.nonrigid_held_s < cfg.nonrigid_clearing_s || e_mono <= cfg.nonrigid_clearing_ratio * peak;
    if (in.nonrigid_held_s >= cfg.nonrigid_hold_s) {
      mono.reason += fmt::format(", for {:.1f} s on level ground", in.nonrigid_held_s);
    } else if (!clearing) {
      mono.reason += fmt::format(", not clearing ({:.0f}% of its peak {:.2f} px after {:.1f} s)", 100.0 * e_mono / peak,
                                 peak, in.nonrigid_held_s);
    } else {
      hold = true;
      mono = {Say::NoVouch, fmt::format("{}, on level ground stereo sees: holding ({:.1f} of {:.1f} s)", mono.reason,
                                        in.nonrigid_held_s, cfg.nonrigid_hold_s)};
    }
  }
  std::string vetoes, unvouched;
  bool resolving = true;  // every cue that does not vouch is resolving
  auto append = [](std::string& list, const std::string& r) {
    if (list.find(r) == std::string::npos) list += (list.empty() ? "" : "; ") + r;  // e.g. one "error: expired"
  };
  for (const Say& s : says) {
    if (s.kind == Say::Veto) append(vetoes, s.reason);
    if (s.kind == Say::NoVouch) {
      append(unvouched, s.reason);
      resolving = resolving && s.resolving;
    }
  }
  if (!vetoes.empty()) return {Decision::Abort, vetoes, nonrigid, e_mono, false};
  if (!unvouched.empty()) return {Decision::Unknown, unvouched, nonrigid, e_mono, hold, resolving && !hold};
  if (cfg.cues == "both") return {Decision::Land, "stereo+mono: ok", nonrigid, e_mono, false};
  return {Decision::Land, cfg.cues + ": ok", nonrigid, e_mono, false};
}

double nextResolvingFrom(double from_height_m, const terrain::StereoVerdict* v, double height_m) {
  if (v == nullptr || v->safety == terrain::CellSafety::Unsafe) return from_height_m;
  if (!v->resolving) return std::numeric_limits<double>::quiet_NaN();
  return std::isfinite(from_height_m) ? from_height_m : height_m;
}

}  // namespace lz::fusion
