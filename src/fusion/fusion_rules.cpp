#include "lz/fusion/fusion_rules.hpp"

#include <fmt/format.h>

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
}

namespace {

/// One cue's say: a veto (ABORT), no vouch (UNKNOWN) or a vouch, with its reason.
struct Say {
  enum Kind { Vouch, NoVouch, Veto } kind = NoVouch;
  std::string reason;
};

Say stereoSays(const FusionInput& in) {
  if (in.stereo != nullptr && in.stereo->safety == terrain::CellSafety::Unsafe) {
    return {Say::Veto, "stereo: " + in.stereo->reason};  // geometry seen is enough to abort
  }
  if (!in.stereo_error.empty()) return {Say::NoVouch, "error: " + in.stereo_error};
  if (!in.attitude_ok) return {Say::NoVouch, "imu: no attitude"};
  if (in.stereo == nullptr) return {Say::NoVouch, "stereo: no result"};
  if (in.stereo->safety == terrain::CellSafety::Unknown) return {Say::NoVouch, "stereo: " + in.stereo->reason};
  return {Say::Vouch, "stereo: ok"};
}

Say monoSays(const FusionInput& in, const FusionConfig& cfg) {
  const mono::HomographyResult* m = in.mono;
  if (m != nullptr && m->valid && std::isfinite(m->e_filtered_px) && m->e_filtered_px > cfg.mono_max_error_px) {
    return {Say::Veto, fmt::format("mono: non-rigid surface (homography error {:.2f} px > {:.2f})", m->e_filtered_px,
                                   cfg.mono_max_error_px)};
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
  if (cfg.cues != "mono") says.push_back(stereoSays(in));
  if (cfg.cues != "stereo") says.push_back(monoSays(in, cfg));
  std::string vetoes, unvouched;
  auto append = [](std::string& list, const std::string& r) {
    if (list.find(r) == std::string::npos) list += (list.empty() ? "" : "; ") + r;  // e.g. one "error: expired"
  };
  for (const Say& s : says) {
    if (s.kind == Say::Veto) append(vetoes, s.reason);
    if (s.kind == Say::NoVouch) append(unvouched, s.reason);
  }
  if (!vetoes.empty()) return {Decision::Abort, vetoes};
  if (!unvouched.empty()) return {Decision::Unknown, unvouched};
  if (cfg.cues == "both") return {Decision::Land, "stereo+mono: ok"};
  return {Decision::Land, cfg.cues + ": ok"};
}

}  // namespace lz::fusion
