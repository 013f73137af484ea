#include "lz/pipeline/trace_recorder.hpp"

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "lz/core/error.hpp"
#include "lz/core/file_io.hpp"

namespace lz::pipeline {

TraceRecorder::TraceRecorder(std::vector<std::string> track_names, size_t max_events)
    : names_(std::move(track_names)), max_events_(max_events) {
  slices_.reserve(std::min<size_t>(max_events_, 65536));
}

void TraceRecorder::add(const Slice& s) {
  std::lock_guard<std::mutex> lock(mu_);
  if (slices_.size() >= max_events_) {
    ++dropped_;
    return;
  }
  slices_.push_back(s);
}

std::vector<TraceRecorder::Slice> TraceRecorder::slices() const {
  std::lock_guard<std::mutex> lock(mu_);
  return slices_;
}

size_t TraceRecorder::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return slices_.size();
}

uint64_t TraceRecorder::dropped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return dropped_;
}

std::string TraceRecorder::json() const {
  const std::vector<Slice> all = slices();
  int64_t t0 = std::numeric_limits<int64_t>::max();
  for (const Slice& s : all) t0 = std::min(t0, s.start_ns);
  if (all.empty()) t0 = 0;
  nlohmann::json events = nlohmann::json::array();
  events.push_back({{"ph", "M"}, {"pid", 1}, {"name", "process_name"}, {"args", {{"name", "lz graph"}}}});
  for (size_t i = 0; i < names_.size(); ++i) {
    events.push_back({{"ph", "M"}, {"pid", 1}, {"tid", i}, {"name", "thread_name"}, {"args", {{"name", names_[i]}}}});
    events.push_back({{"ph", "M"}, {"pid", 1}, {"tid", i}, {"name", "thread_sort_index"}, {"args", {{"sort_index", i}}}});
  }
  for (const Slice& s : all) {
    const std::string name = s.track >= 0 && static_cast<size_t>(s.track) < names_.size()
                                 ? names_[static_cast<size_t>(s.track)]
                                 : "track " + std::to_string(s.track);
    nlohmann::json args = {{"seq", s.seq}};
    if (s.cpu_ns >= 0) args["cpu_ms"] = static_cast<double>(s.cpu_ns) * 1e-6;
    if (s.faults >= 0) args["faults"] = s.faults;
    if (s.os_tid >= 0) args["os_tid"] = s.os_tid;
    events.push_back({{"ph", "X"},
                      {"pid", 1},
                      {"tid", s.track},
                      {"name", s.seq >= 0 ? name + " #" + std::to_string(s.seq) : name},
                      {"cat", name},
                      {"ts", static_cast<double>(s.start_ns - t0) * 1e-3},
                      {"dur", static_cast<double>(s.dur_ns) * 1e-3},
                      {"args", args}});
  }
  const nlohmann::json other = {{"t0_steady_ns", std::to_string(t0)},
                                 {"clock", "steady_clock (CLOCK_MONOTONIC); ts 0 is t0_steady_ns"}};
  return nlohmann::json{{"traceEvents", events}, {"displayTimeUnit", "ms"}, {"otherData", other}}.dump();
}

void TraceRecorder::write(const std::string& path) const {
  lz::OutFile f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw InputError(path, "trace", "a trace file that can be written");
  f << json() << '\n';
  if (!f.good()) throw InputError(path, "trace", "a trace file that can be written (write failed)");
}

}  // namespace lz::pipeline
