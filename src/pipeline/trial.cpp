#include "lz/pipeline/trial.hpp"

#include <fmt/format.h>

#include <string>

namespace lz::pipeline {

TrialOutcome evaluateTrial(const std::vector<DecisionRecord>& decisions, const TrialRules& rules) {
  TrialOutcome o;
  int unknown_run = 0;
  const DecisionRecord* unresolved = nullptr;  // the last resolving frame not yet followed by a LAND
  const auto stopAt = [&o](const DecisionRecord& d, Decision decision, std::string reason) {
    o.stop_seq = d.seq;
    o.stop_decision = decision;
    o.stop_reason = std::move(reason);
    o.stop_altitude_m = d.truth.altitude_m;
    o.truth_safe_at_stop = d.truth.footprint_safe;
  };
  DecisionRecord last;
  for (const DecisionRecord& fused : decisions) {
    DecisionRecord d = fused;
    if (rules.mode != TrialMode::Fused && d.seq >= 0) {
      const bool stereo = rules.mode == TrialMode::StereoAlone;
      const CueAlone& a = stereo ? fused.stereo_alone : fused.mono_alone;
      d.decision = a.set ? a.decision : Decision::Unknown;
      d.reason = a.set ? a.reason : std::string("no ") + (stereo ? "stereo" : "mono") + "-alone decision";
      d.hold = false;
      d.resolving = a.set && a.resolving;
      if (!a.set) unknown_run = rules.unknown_hold_frames;  // stops on this record
    }
    ++o.frames;
    last = d;
    if (d.decision == Decision::Unknown && d.resolving) {
      ++o.resolving_frames;
      unresolved = &fused;
      continue;
    }
    if (d.decision == Decision::Land) unresolved = nullptr;
    if (d.decision == Decision::Unknown && d.hold) {
      ++o.hold_frames;
      unknown_run = 0;
      continue;
    }
    unknown_run = d.decision == Decision::Unknown ? unknown_run + 1 : 0;
    const bool stop = d.decision == Decision::Abort || unknown_run >= rules.unknown_hold_frames;
    if (stop) {
      stopAt(d, d.decision, d.reason);
      return o;
    }
  }
  if (unresolved != nullptr) {
    stopAt(last, Decision::Unknown,
           "the descent ended without a LAND after depth noise at " +
               fmt::format("{:.2f} m", unresolved->truth.altitude_m) + ": " + last.reason);
    return o;
  }
  o.landed = !decisions.empty();
  if (!decisions.empty()) o.truth_safe_at_stop = decisions.back().truth.footprint_safe;
  return o;
}

}  // namespace lz::pipeline
