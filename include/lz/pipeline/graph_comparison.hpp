#pragma once
// Two graphs on the same frames: the comparison graph's config (its own algorithms and parameters,
// this graph's source, descent and outputs, one frame at a time), and how often the two decide the
// same on a frame, and where they differ, which one the simulator's truth says was right. Used by
// lz-profile (the default against graphs/paper.yaml on one descent) and the trial campaign (on every
// descent's frames).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/graph_config.hpp"

namespace lz::pipeline {

/// Decisions of two graphs matched by seq. LAND is right on a safe, textured footprint, anything
/// else is right elsewhere; a frame without truth (footprint_safe < 0) is not scored.
struct Agreement {
  size_t frames = 0;    ///< frames both decided
  size_t same = 0;      ///< the same decision
  size_t differ = 0;    ///< different decisions
  size_t a_right = 0;   ///< of those, the first graph was right (ABORT against UNKNOWN off a safe footprint: both)
  size_t b_right = 0;   ///< of those, the second graph was right
  size_t unscored = 0;  ///< of those, no truth to judge them
  Agreement& operator+=(const Agreement& o);
  double sameShare() const { return frames > 0 ? static_cast<double>(same) / static_cast<double>(frames) : 0.0; }
};

/// One frame the two graphs decided differently, for the report's list of them.
struct DecisionDifference {
  int64_t seq = -1;
  double altitude_m = std::nan("");  ///< the simulator's truth at the frame (NaN without one)
  int footprint_safe = -1;           ///< truth: 1 safe, 0 unsafe, -1 unknown
  int textured = -1;                 ///< truth: 1 textured, 0 not, -1 unknown
  Decision a = Decision::Abort, b = Decision::Abort;
  std::string a_reason, b_reason;
};

/// a and b in increasing seq order (heartbeats, seq < 0, are skipped). Frames only one of them
/// decided are not counted. Truth is a's (both saw the same frame). Each differing frame is
/// appended to `differences` when it is not null.
Agreement compareDecisions(const std::vector<DecisionRecord>& a, const std::vector<DecisionRecord>& b,
                           std::vector<DecisionDifference>* differences = nullptr);

/// The graph to compare `profiled` with: "paper" (every key at its default, graphs/paper.yaml) or a
/// graph file. Its source, simulator, calibration, cues, outputs (with the overlay and flight log
/// off), autopilot link and faults are `profiled`'s, so it sees the same frames; it runs one frame
/// at a time, unpaced (deterministic, source.realtime false, warmed up, no stats). `name` gets a description for reports. Throws
/// InputError when the file is bad or its source type is not `profiled`'s.
GraphConfig comparisonConfig(const GraphConfig& profiled, const std::string& compare, std::string* name = nullptr);

}  // namespace lz::pipeline
