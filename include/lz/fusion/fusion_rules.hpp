#pragma once
// One decision per frame from both cues (the paper's future work). Safety order, first match wins:
//   1. a veto: stereo Unsafe (slope/roughness) or mono non-rigid (filtered e > max)   -> ABORT
//      (both vetoes are named when both fire)
//   2. a cue that cannot vouch: a stage error, no attitude, stereo Unknown (too few valid
//      disparities), mono invalid or warming up, mono too little texture             -> UNKNOWN
//   3. every running cue vouches                                                      -> LAND
// The reason string starts with the cue that decided: "stereo: ...", "mono: ...", "stereo+mono: ok",
// "imu: ...", "error: ...". A veto beats an error on the other cue: what one cue saw is enough to
// abort, but nothing short of every cue vouching lands.
#include <string>

#include "lz/core/types.hpp"
#include "lz/mono/homography_cue.hpp"
#include "lz/terrain/footprint.hpp"

namespace lz::fusion {

/// The graph file's `fusion:` section.
struct FusionConfig {
  std::string cues = "both";               ///< both | stereo | mono: the cues that run and decide (one alone = the paper's separate tests)
  double mono_max_error_px = 1.5;          ///< filtered homography error above this => non-rigid surface => ABORT (grass under downwash at 1 m: ~1.2)
  double mono_min_tracked_fraction = 0.5;  ///< fewer tracked grid points => too little texture => UNKNOWN
  int mono_warmup_frames = 3;              ///< valid mono frames needed before the mono cue can vouch
};

/// Throws lz::InputError("fusion", "fusion.<key>", expected) for an out-of-range field.
void validateFusionConfig(const FusionConfig& cfg);

struct FusionInput {
  const terrain::StereoVerdict* stereo = nullptr;  ///< null = the stereo cue gave nothing (or is off)
  bool attitude_ok = true;                         ///< stereo: the cloud could be levelled
  std::string stereo_error;                        ///< non-empty: a stereo-branch stage failed on this frame
  const mono::HomographyResult* mono = nullptr;    ///< null = the mono cue gave nothing (or is off)
  int mono_valid_frames = 0;                       ///< valid mono results in a row, this one included
  std::string mono_error;                          ///< non-empty: the mono stage failed on this frame
};

struct FusedDecision {
  Decision decision = Decision::Unknown;
  std::string reason;
};

/// Pure function of its inputs; cfg.cues says which of them must vouch.
FusedDecision fuse(const FusionInput& in, const FusionConfig& cfg = {});

}  // namespace lz::fusion
