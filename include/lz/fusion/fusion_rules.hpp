#pragma once
// One decision per frame from the cues. Until the monocular cue lands (issue 4) the stereo cue
// decides alone; the rules already keep the safety order: anything not vouched for is not LAND.
//   stage error        -> UNKNOWN "error: ..."
//   no attitude        -> UNKNOWN "imu: no attitude" (the cloud cannot be levelled)
//   stereo Unsafe      -> ABORT   "stereo: <worst>"
//   stereo Unknown     -> UNKNOWN "stereo: <why>"
//   stereo Safe        -> LAND    "stereo: ok"
#include <string>

#include "lz/core/types.hpp"
#include "lz/terrain/footprint.hpp"

namespace lz::fusion {

struct FusionInput {
  const terrain::StereoVerdict* stereo = nullptr;  ///< null = the stereo cue gave nothing
  bool attitude_ok = true;
  std::string error;                               ///< non-empty: a stage failed on this frame
};

struct FusedDecision {
  Decision decision = Decision::Unknown;
  std::string reason;
};

FusedDecision fuse(const FusionInput& in);

}  // namespace lz::fusion
