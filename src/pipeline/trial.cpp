#include "lz/pipeline/trial.hpp"

namespace lz::pipeline {

TrialOutcome evaluateTrial(const std::vector<DecisionRecord>& decisions, const TrialRules& rules) {
  TrialOutcome o;
  int unknown_run = 0;
  for (const DecisionRecord& fused : decisions) {
    DecisionRecord d = fused;
    if (rules.mode != TrialMode::Fused && d.seq >= 0) {
      const bool stereo = rules.mode == TrialMode::StereoAlone;
      const CueAlone& a = stereo ? fused.stereo_alone : fused.mono_alone;
      d.decision = a.set ? a.decision : Decision::Unknown;
      d.reason = a.set ? a.reason : std::string("no ") + (stereo ? "stereo" : "mono") + "-alone decision";
      d.hold = false;
      if (!a.set) unknown_run = rules.unknown_hold_frames;  // stops on this record
    }
    ++o.frames;
    if (d.decision == Decision::Unknown && d.hold) {
      ++o.hold_frames;
      unknown_run = 0;
      continue;
    }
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
