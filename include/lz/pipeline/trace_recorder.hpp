#pragma once
// Chrome trace-event recording of the graph's node runs (lz-profile --trace): one slice per stage
// run with the frame seq, one track per node, written as the JSON object format that Perfetto and
// chrome://tracing open ({"traceEvents": [...]}).
//
// Threading: add() may be called from any thread (short mutex); write() after the run. Memory is
// bounded: beyond max_events further slices are counted in dropped() and not kept.
// Units: steady_clock nanoseconds in, microseconds in the file (the format's unit).
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace lz::pipeline {

class TraceRecorder {
 public:
  struct Slice {
    int track = 0;           ///< node index (the track the slice is drawn on)
    int64_t start_ns = 0;    ///< steady_clock
    int64_t dur_ns = 0;
    int64_t seq = -1;        ///< frame seq (-1 = none)
    int64_t cpu_ns = -1;     ///< CPU time of the calling thread during the slice (-1 = not measured)
    int64_t faults = -1;     ///< page faults the calling thread took during the slice (-1 = not measured)
    int64_t os_tid = -1;     ///< kernel id of the thread that ran the slice, as perf shows it (-1 = not recorded)
  };

  /// track_names[i] names track i (e.g. the stage names); max_events bounds memory.
  explicit TraceRecorder(std::vector<std::string> track_names, size_t max_events = 1'000'000);

  void add(const Slice& s);
  /// Slices kept so far, in the order they were added.
  std::vector<Slice> slices() const;
  size_t size() const;
  uint64_t dropped() const;

  /// Writes the trace; timestamps are relative to the earliest slice, whose steady_clock time
  /// (CLOCK_MONOTONIC, ns) is otherData.t0_steady_ns, a decimal string: add it to ts * 1000 to line
  /// a slice up with `perf record -k CLOCK_MONOTONIC`. A slice's args.os_tid names its thread.
  /// Throws lz::InputError (path, "trace", ...) when the file cannot be written.
  void write(const std::string& path) const;
  /// The same JSON as a string.
  std::string json() const;

 private:
  std::vector<std::string> names_;
  size_t max_events_;
  mutable std::mutex mu_;
  std::vector<Slice> slices_;
  uint64_t dropped_ = 0;
};

}  // namespace lz::pipeline
