#include "lz/pipeline/trial.hpp"

namespace lz::pipeline {

TrialOutcome evaluateTrial(const std::vector<DecisionRecord>& decisions, const TrialRules& rules) {
  TrialOutcome o;
  int unknown_run = 0;
  for (const DecisionRecord& d : decisions) {
    ++o.frames;
    unknown_run = d.decision == Decision::Unknown ? unknown_run + 1 : 0;
    const bool stop = d.decision == Decision::Abort || unknown_run >= rules.unknown_hold_frames;
    if (stop) {
      o.stop_seq = d.seq;
      o.stop_decision = d.decision;
      o.stop_reason = d.reason;
      o.stop_altitude_m = d.truth.altitude_m;
      o.truth_safe_at_stop = d.truth.footprint_safe;
      return o;
    }
  }
  o.landed = !decisions.empty();
  if (!decisions.empty()) o.truth_safe_at_stop = decisions.back().truth.footprint_safe;
  return o;
}

}  // namespace lz::pipeline
