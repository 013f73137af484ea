#include "lz/pipeline/critical_path.hpp"

#include <algorithm>
#include <map>

namespace lz::pipeline {

CriticalPath criticalPath(const StageMs& ms, bool stereo, bool mono) {
  const auto at = [&ms](Stage s) { return ms[static_cast<size_t>(s)]; };
  CriticalPath p;
  p.stereo_ms = stereo ? at(Stage::Match) + at(Stage::Cloud) + at(Stage::Grid) : 0.0;
  p.mono_ms = mono ? at(Stage::Homography) : 0.0;
  p.total_ms = at(Stage::Rectify) + std::max(p.stereo_ms, p.mono_ms) + at(Stage::Decide) + at(Stage::Sink);
  return p;
}

std::vector<double> criticalPathPerFrameMs(const std::vector<TraceRecorder::Slice>& slices, bool stereo, bool mono) {
  constexpr int kStages = LatencyMonitor::kStages;
  struct Frame {
    StageMs ms{};
    bool decided = false;
  };
  std::map<int64_t, Frame> frames;
  for (const TraceRecorder::Slice& s : slices) {
    if (s.seq < 0 || s.track < 0 || s.track >= kStages) continue;
    Frame& f = frames[s.seq];
    f.ms[static_cast<size_t>(s.track)] += static_cast<double>(s.dur_ns) * 1e-6;
    f.decided = f.decided || s.track == static_cast<int>(Stage::Decide);
  }
  std::vector<double> out;
  out.reserve(frames.size());
  for (const auto& entry : frames) {
    if (entry.second.decided) out.push_back(criticalPath(entry.second.ms, stereo, mono).total_ms);
  }
  return out;
}

}  // namespace lz::pipeline
