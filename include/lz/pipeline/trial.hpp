#pragma once
// A landing trial as in the paper: the drone descends and stops at the first decision that says
// danger. Evaluated on the decision stream of one simulated descent (the trajectory does not depend
// on the decisions before the stop, so the first stop is where the closed loop would have stopped).
// A hold (UNKNOWN with DecisionRecord::hold: the fusion waits for loose material to clear, and bounds
// the wait itself with an ABORT) neither stops the descent nor counts as UNKNOWN. A real controller
// would hover during a hold; the simulated descent goes on, so the images of a hold come from a
// little lower than a hovering drone's.
// A resolving UNKNOWN (DecisionRecord::resolving: the stereo cue is within its depth noise, which
// falls as h^2) neither stops the descent nor counts as UNKNOWN: the drone descends on to resolve
// it. It never lands by itself: a descent whose last resolving frame is not followed by a LAND
// stops at its end, UNKNOWN.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "lz/pipeline/decision_sink.hpp"

namespace lz::pipeline {

/// Which decision of each record the trial follows: the fused one, or one cue's own (the records'
/// stereo_alone / mono_alone, which a graph running both cues fills in).
enum class TrialMode { Fused, StereoAlone, MonoAlone };

struct TrialRules {
  int unknown_hold_frames = 5;  ///< UNKNOWN for this many frames in a row stops the descent too (1 = any UNKNOWN)
  TrialMode mode = TrialMode::Fused;
};

struct TrialOutcome {
  bool landed = false;                  ///< no stop: the descent reached its end
  int64_t stop_seq = -1;                ///< the frame that stopped it (-1 when landed)
  Decision stop_decision = Decision::Land;
  std::string stop_reason;
  double stop_altitude_m = std::nan(""); ///< true camera height at the stop (NaN when landed or unknown)
  int truth_safe_at_stop = -1;          ///< ground truth at the stop frame (or the last frame when landed)
  size_t frames = 0;                    ///< decisions looked at
  size_t hold_frames = 0;               ///< of which holds
  size_t resolving_frames = 0;          ///< of which resolving (depth noise)
};

/// decisions: one descent's frame decisions in seq order (heartbeats, seq -1, stop it like an ABORT).
/// In a cue-alone mode a record without that cue's decision (set = false) stops the trial as
/// UNKNOWN with reason "no <cue>-alone decision" (the graph did not run both cues).
TrialOutcome evaluateTrial(const std::vector<DecisionRecord>& decisions, const TrialRules& rules = {});

}  // namespace lz::pipeline
