// evaluateTrial on hand-made decision streams: the first ABORT or a run of UNKNOWN stops the
// descent, a hold neither stops it nor counts, and the cue-alone modes follow each cue's own say.
#include <gtest/gtest.h>

#include <vector>

#include "lz/pipeline/trial.hpp"

namespace {

using lz::Decision;
using lz::pipeline::DecisionRecord;
using lz::pipeline::evaluateTrial;
using lz::pipeline::TrialMode;
using lz::pipeline::TrialRules;

DecisionRecord rec(int64_t seq, Decision d, bool hold = false, double alt = 2.0) {
  DecisionRecord r;
  r.seq = seq;
  r.decision = d;
  r.reason = hold ? "mono: non-rigid surface ..., holding" : "x";
  r.hold = hold;
  r.truth.altitude_m = alt;
  r.truth.footprint_safe = 1;
  return r;
}

TEST(TrialRules, AbortStopsUnknownRunsStopAndHoldsDoNot) {
  std::vector<DecisionRecord> s = {rec(0, Decision::Land), rec(1, Decision::Abort, false, 1.7), rec(2, Decision::Land)};
  auto o = evaluateTrial(s);
  EXPECT_FALSE(o.landed);
  EXPECT_EQ(o.stop_seq, 1);
  EXPECT_DOUBLE_EQ(o.stop_altitude_m, 1.7);
  // Eight holds in a row, then LAND: a hold is the pipeline waiting, bounded by itself.
  s.clear();
  for (int i = 0; i < 8; ++i) s.push_back(rec(i, Decision::Unknown, true));
  s.push_back(rec(8, Decision::Land));
  o = evaluateTrial(s);
  EXPECT_TRUE(o.landed);
  EXPECT_EQ(o.hold_frames, 8u);
  // The same eight UNKNOWN without the hold flag stop it at the fifth.
  for (auto& r : s) r.hold = false;
  o = evaluateTrial(s);
  EXPECT_FALSE(o.landed);
  EXPECT_EQ(o.stop_seq, 4);
  EXPECT_EQ(o.stop_decision, Decision::Unknown);
  TrialRules one;
  one.unknown_hold_frames = 1;
  EXPECT_EQ(evaluateTrial(s, one).stop_seq, 0);
}

TEST(TrialRules, CueAloneModesFollowEachCue) {
  std::vector<DecisionRecord> s;
  for (int i = 0; i < 4; ++i) {
    auto r = rec(i, Decision::Unknown, true);  // fused: held
    r.stereo_alone = {true, Decision::Land, "stereo: ok"};
    r.mono_alone = {true, i < 2 ? Decision::Land : Decision::Abort, i < 2 ? "mono: ok" : "mono: non-rigid surface"};
    s.push_back(r);
  }
  TrialRules rules;
  EXPECT_TRUE(evaluateTrial(s, rules).landed);
  rules.mode = TrialMode::StereoAlone;
  EXPECT_TRUE(evaluateTrial(s, rules).landed);
  rules.mode = TrialMode::MonoAlone;
  const auto m = evaluateTrial(s, rules);
  EXPECT_FALSE(m.landed);
  EXPECT_EQ(m.stop_seq, 2);
  EXPECT_EQ(m.stop_reason, "mono: non-rigid surface");
  EXPECT_EQ(m.hold_frames, 0u) << "a cue alone has no hold";
  // Records without a cue-alone decision (a graph running one cue) stop that mode at once.
  for (auto& r : s) r.mono_alone = {};
  const auto none = evaluateTrial(s, rules);
  EXPECT_EQ(none.stop_seq, 0);
  EXPECT_EQ(none.stop_reason, "no mono-alone decision");
}

TEST(TrialRules, ResolvingUnknownsDescendOnButNeverLandByThemselves) {
  std::vector<DecisionRecord> s;
  for (int i = 0; i < 20; ++i) {
    auto r = rec(i, Decision::Unknown, false, 6.0 - 0.1 * i);
    r.resolving = true;
    r.reason = "stereo: roughness ... within depth noise ...: descend to resolve";
    s.push_back(r);
  }
  // Twenty in a row, high up, then the ground is vouched for: it lands.
  s.push_back(rec(20, Decision::Land, false, 3.9));
  auto o = evaluateTrial(s);
  EXPECT_TRUE(o.landed);
  EXPECT_EQ(o.resolving_frames, 20u);
  // Without the final LAND it stops at its end, UNKNOWN, naming the depth noise.
  s.pop_back();
  o = evaluateTrial(s);
  EXPECT_FALSE(o.landed);
  EXPECT_EQ(o.stop_seq, 19);
  EXPECT_EQ(o.stop_decision, Decision::Unknown);
  EXPECT_NE(o.stop_reason.find("without a LAND after depth noise"), std::string::npos) << o.stop_reason;
  // Resolving frames do not break a run of plain UNKNOWN: five of those still stop it.
  s.clear();
  for (int i = 0; i < 10; ++i) {
    auto r = rec(i, Decision::Unknown, false);
    r.resolving = i % 2 == 1;
    s.push_back(r);
  }
  o = evaluateTrial(s);
  EXPECT_FALSE(o.landed);
  EXPECT_EQ(o.stop_seq, 8);
  // A cue alone follows its own resolving flag.
  s.clear();
  for (int i = 0; i < 8; ++i) {
    auto r = rec(i, Decision::Land);
    r.stereo_alone = {true, i < 7 ? Decision::Unknown : Decision::Land, "stereo: ... within depth noise", i < 7};
    s.push_back(r);
  }
  TrialRules stereo;
  stereo.mode = TrialMode::StereoAlone;
  EXPECT_TRUE(evaluateTrial(s, stereo).landed);
  EXPECT_EQ(evaluateTrial(s, stereo).resolving_frames, 7u);
}

}  // namespace
