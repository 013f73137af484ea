#pragma once
// The critical path of each frame, from the trace of a deterministic pass (one frame at a time, so
// every slice is the stage's latency alone).
#include <array>
#include <cstdint>
#include <vector>

#include "lz/pipeline/latency_monitor.hpp"
#include "lz/pipeline/trace_recorder.hpp"

namespace lz::pipeline {

/// Milliseconds per stage, indexed by lz::pipeline::Stage.
using StageMs = std::array<double, LatencyMonitor::kStages>;

/// The graph's longest path through these stage times (ms): rectify + max(stereo, mono) + decide +
/// sink, with stereo = match + cloud + grid and mono = homography; a branch the cues leave out
/// (stereo / mono false) counts 0.
struct CriticalPath {
  double stereo_ms = 0, mono_ms = 0, total_ms = 0;
};
CriticalPath criticalPath(const StageMs& ms, bool stereo, bool mono);

/// Each frame's criticalPath().total_ms, its stage times summed from the slices of that frame's seq; a stage with no slice for the seq counts 0, and a
/// stage with several slices counts their sum. stereo / mono false leaves that branch out (the
/// graph's cues). Track indices are lz::pipeline::Stage values (LatencyMonitor::traceTracks()).
///
/// Returns one value per seq that has a decide slice, in increasing seq order; slices with seq < 0
/// are ignored. Meaningful only for a deterministic pass: live, a slice also holds the time the
/// stage waited for a core.
std::vector<double> criticalPathPerFrameMs(const std::vector<TraceRecorder::Slice>& slices, bool stereo, bool mono);

}  // namespace lz::pipeline
