#pragma once
// One decision per frame from both cues (the paper's future work). Safety order, first match wins:
//   1. a veto: stereo Unsafe (slope/roughness) or mono non-rigid (filtered e > max)   -> ABORT
//      (both vetoes are named when both fire)
//   2. a cue that cannot vouch: a stage error, no attitude, stereo Unknown (too few valid
//      disparities), mono invalid or warming up, mono too little texture             -> UNKNOWN
//   3. every running cue vouches                                                      -> LAND
//
// The hold (both cues on): a non-rigid surface on ground that stereo vouches for (level, smooth,
// densely measured) is loose material on firm ground (fallen leaves that the downwash blows away)
// or a surface that keeps moving (water, which stereo may see as a textured plane). Neither may
// land, but the first clears. So the decision is UNKNOWN ("holding", FusedDecision::hold) while the
// motion dies out: after nonrigid_clearing_s the error must have fallen to nonrigid_clearing_ratio
// of its peak in the hold, and it must be gone by nonrigid_hold_s; otherwise ABORT. LAND always
// needs the mono cue to vouch on that frame; the hold never lands by itself. With one cue alone
// there is no hold (the paper's separate tests).
//
// Resolving: stereo Unknown only from depth noise (terrain::StereoVerdict::resolving) with every
// other running cue vouching is UNKNOWN with FusedDecision::resolving: not LAND (the ground is not
// vouched for) and not a stop either, since the noise falls as h^2 on the way down. Noise changes
// with the view, though, and the ground's shape does not: stereo resolving without a break while
// the camera came down by resolving_max_descent of its height is ABORT (a real slope or step read at
// the noise's level, as a tree's edge or a heap of stones is from 6 m). Hovering does not count.
//
// The mono error that decides is, by default, the one over the landing footprint (plus a margin)
// when the homography node knew where the footprint is, else the whole image's (the paper's).
// The reason string starts with the cue that decided: "stereo: ...", "mono: ...", "stereo+mono: ok",
// "imu: ...", "error: ...". A veto beats an error on the other cue: what one cue saw is enough to
// abort, but nothing short of every cue vouching lands.
#include <limits>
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
  std::string mono_region = "footprint";   ///< footprint | image: the homography error that decides (footprint falls back to image when unknown)
  double mono_region_margin_m = 0.1;       ///< footprint region: margin added around the footprint on each side (m)
  double nonrigid_hold_s = 3.0;            ///< non-rigid surface on ground stereo vouches for: UNKNOWN at most this long, then ABORT (0 = ABORT at once)
  double nonrigid_clearing_s = 1.0;        ///< ... and from this far into the hold the error must have fallen (clearing), else ABORT
  double nonrigid_clearing_ratio = 0.85;   ///< ... to at most this fraction of its peak in the hold
  double resolving_max_descent = 0.1;      ///< stereo within its depth noise: UNKNOWN (resolving) while the height falls by at most this fraction of it without a break, then ABORT
};

/// Throws lz::InputError("fusion", "fusion.<key>", expected) for an out-of-range field.
void validateFusionConfig(const FusionConfig& cfg);

struct FusionInput {
  const terrain::StereoVerdict* stereo = nullptr;  ///< null = the stereo cue gave nothing (or is off)
  bool attitude_ok = true;                         ///< stereo: the cloud could be levelled
  std::string attitude_why;                        ///< !attitude_ok: the reason ("" = "imu: no attitude")
  std::string stereo_error;                        ///< non-empty: a stereo-branch stage failed on this frame
  const mono::HomographyResult* mono = nullptr;    ///< null = the mono cue gave nothing (or is off)
  int mono_valid_frames = 0;                       ///< valid mono results in a row, this one included
  std::string mono_error;                          ///< non-empty: the mono stage failed on this frame
  /// How long the mono cue has said non-rigid without a break before this frame (s; 0 = it did not
  /// on the previous frame). The caller keeps it from FusedDecision::mono_nonrigid.
  double nonrigid_held_s = 0.0;
  /// The highest deciding mono error (decidingMonoError) over that run, before this frame (px; 0 = none).
  double nonrigid_peak_px = 0.0;
  /// The stereo height (m) when the current run of resolving verdicts began, before this frame (NaN
  /// = no run, or no height then). The caller keeps it from StereoVerdict::resolving.
  double resolving_from_height_m = std::numeric_limits<double>::quiet_NaN();
  double stereo_height_m = std::numeric_limits<double>::quiet_NaN();  ///< this frame's stereo height (m; NaN = none)
};

struct FusedDecision {
  Decision decision = Decision::Unknown;
  std::string reason;
  bool mono_nonrigid = false;  ///< the mono cue saw a non-rigid surface on this frame (held or not)
  double mono_error_px = std::numeric_limits<double>::quiet_NaN();  ///< the deciding mono error (decidingMonoError)
  bool hold = false;           ///< UNKNOWN because of the hold: the pipeline asks to wait, it bounds the wait itself
  /// UNKNOWN only because the stereo cue is within its depth noise (StereoVerdict::resolving) and
  /// every other running cue vouches: the ground is not yet vouched for, and descending resolves it.
  bool resolving = false;
};

/// The mono error the rules use: the footprint region's filtered e when cfg.mono_region is
/// "footprint" and the region was valid, else the whole image's; NaN when the result is invalid.
/// region_used says which (may be null).
double decidingMonoError(const mono::HomographyResult& r, const FusionConfig& cfg, bool* region_used = nullptr);

/// The next FusionInput::resolving_from_height_m after a frame with verdict v (null = none, a stage
/// error) and stereo height height_m: a resolving verdict starts a run at its height unless one is
/// on; a verdict neither resolving nor Unsafe ends it (NaN); no verdict, or an Unsafe one (the same
/// ground over its limit, beyond the noise), changes nothing.
double nextResolvingFrom(double from_height_m, const terrain::StereoVerdict* v, double height_m);

/// Pure function of its inputs; cfg.cues says which of them must vouch.
FusedDecision fuse(const FusionInput& in, const FusionConfig& cfg = {});

}  // namespace lz::fusion
