#include "lz/pipeline/graph_comparison.hpp"

#include <fmt/format.h>

#include "lz/core/error.hpp"

namespace lz::pipeline {

Agreement& Agreement::operator+=(const Agreement& o) {
  frames += o.frames;
  same += o.same;
  differ += o.differ;
  a_right += o.a_right;
  b_right += o.b_right;
  unscored += o.unscored;
  return *this;
}

Agreement compareDecisions(const std::vector<DecisionRecord>& a, const std::vector<DecisionRecord>& b,
                           std::vector<DecisionDifference>* differences) {
  Agreement g;
  size_t j = 0;
  for (const auto& x : a) {
    if (x.seq < 0) continue;
    while (j < b.size() && b[j].seq < x.seq) ++j;
    if (j >= b.size() || b[j].seq != x.seq) continue;
    const auto& y = b[j];
    ++g.frames;
    if (x.decision == y.decision) {
      ++g.same;
      continue;
    }
    ++g.differ;
    if (differences) {
      differences->push_back({x.seq, x.truth.altitude_m, x.truth.footprint_safe, x.truth.textured, x.decision,
                              y.decision, x.reason, y.reason});
    }
    if (x.truth.footprint_safe < 0) {
      ++g.unscored;
      continue;
    }
    const bool land_right = x.truth.footprint_safe == 1 && x.truth.textured != 0;
    g.a_right += (x.decision == Decision::Land) == land_right;
    g.b_right += (y.decision == Decision::Land) == land_right;
  }
  return g;
}

GraphConfig comparisonConfig(const GraphConfig& profiled, const std::string& compare, std::string* name) {
  const bool paper = compare == "paper";
  GraphConfig c = paper ? parseGraphConfig("{}", "(paper: every key at its default)") : loadGraphConfig(compare);
  if (name) *name = paper ? "the paper's configuration (every key at its default, graphs/paper.yaml)" : compare;
  if (c.source.type != profiled.source.type) {
    throw InputError(paper ? "--compare" : compare, "source.type",
                     fmt::format("the compared graph's source ({}) to decide on the same frames, got '{}'",
                                 profiled.source.type, c.source.type));
  }
  c.source = profiled.source;
  c.source.realtime = false;  // one frame after the other, as fast as they go: the frames are the same
  c.sim = profiled.sim;
  c.calibration = profiled.calibration;
  c.runtime.deterministic = true;
  c.runtime.threads = profiled.runtime.threads;
  c.runtime.warm_up = "always";
  c.runtime.stats_period_ms = 0;
  c.outputs = profiled.outputs;
  c.outputs.overlay_dir.clear();  // the profiled graph's pictures and log are its own
  c.outputs.flight_log.clear();
  c.outputs.print_config = false;
  c.fusion.cues = profiled.fusion.cues;
  c.mavlink = profiled.mavlink;
  c.faults = profiled.faults;
  finalizeGraphConfig(c);
  return c;
}

}  // namespace lz::pipeline
