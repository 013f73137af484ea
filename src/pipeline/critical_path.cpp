#include "lz/pipeline/critical_path.hpp"

#include <algorithm>
#include <array>
#include <map>

#include "lz/pipeline/latency_monitor.hpp"

namespace lz::pipeline {

std::vector<double> criticalPathPerFrameMs(const std::vector<TraceRecorder::Slice>& slices, bool stereo, bool mono) {
  constexpr int kStages = LatencyMonitor::kStages;
  struct Frame {
    std::array<double, kStages> ms{};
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
  for (const auto& entry : frames) {  // (not a structured binding: clang cannot capture one, below)
    const Frame& f = entry.second;
    if (!f.decided) continue;
    const auto at = [&f](Stage s) { return f.ms[static_cast<size_t>(s)]; };
    const double stereo_ms = stereo ? at(Stage::Match) + at(Stage::Cloud) + at(Stage::Grid) : 0.0;
    const double mono_ms = mono ? at(Stage::Homography) : 0.0;
    out.push_back(at(Stage::Rectify) + std::max(stereo_ms, mono_ms) + at(Stage::Decide) + at(Stage::Sink));
  }
  return out;
}

}  // namespace lz::pipeline
