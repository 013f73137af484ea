#pragma once
// The decision stream's outputs besides the autopilot: JSON lines on stdout and the flight recorder,
// each on an OutputThread of its own, so that the decision path (the nodes, the sink, the watchdog)
// never waits for a pipe, a disk or an fdatasync, and never takes a lock an output holds.
//  - write() formats the line once and queues it for each output; it never blocks on I/O.
//  - Back-pressure drops an output's oldest lines and counts them; the flight log then writes a gap
//    marker {"event":"gap","dropped":N} before the next line, so a reader knows what is missing.
//  - A line that leaves after its frame's deadline (capture + runtime.decision_deadline_ms) carries
//    "late_ms" (how long after its decision it left): a reader can no longer act on it.
//  - stdout: whole lines with write(2) (lz::pipeline::FdLineWriter), no stdio buffer. EPIPE (the
//    reader left) ends that output alone, counted; the flight log and the autopilot go on.
//  - The flight log: a failed write (a full disk) is reported once through `log` and counted; the
//    lines lost are a gap, and the log resumes when writes succeed again.
//  - Each output's latency: capture to the moment its line left.
//  - Faults (FaultConfig, the `faults:` section), for tests and drills: stdout_stall_ms,
//    log_sync_ms (each fdatasync that much slower), log_enospc (writes fail in the window).
// Threading: write() from the sink (any thread, one at a time); close() and the readers from the
// owner. The outputs' own threads are internal.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/fault_injection.hpp"
#include "lz/pipeline/latency_monitor.hpp"
#include "lz/pipeline/output_thread.hpp"

namespace lz::pipeline {

class FlightRecorder;
class FdLineWriter;

struct DecisionOutputsConfig {
  int stdout_fd = -1;                  ///< JSON lines to this descriptor (-1 = none; not owned)
  FlightRecorder* recorder = nullptr;  ///< appended on its own thread (null = none; not owned, outlives close())
  size_t queue_lines = 1024;           ///< per output: lines queued before the oldest is dropped (about 30 s at 30 Hz)
  int64_t deadline_ns = 0;             ///< a line leaving after capture + this is marked late (0 = never)
  bool lossless = false;               ///< deterministic mode: write() waits for room instead of dropping
  FaultConfig faults;                  ///< the output faults (stdout_stall_ms, log_enospc); the window from the first line
  /// One-off reports (the disk is full, the reader left). Called on an output's thread: must not block.
  std::function<void(const std::string&)> log;
};

/// One output's figures for the summary.
struct OutputReport {
  OutputStats queue;             ///< pushed, written, dropped, max depth, ended
  LatencySeries::Summary latency;  ///< capture -> the line left (ms)
  uint64_t late = 0;             ///< lines that left after their deadline (marked "late_ms")
  uint64_t write_errors = 0;     ///< the flight log: failed writes (each line lost is also in the next gap marker)
  uint64_t gaps = 0;             ///< the flight log: gap markers written
  std::string ended_why;         ///< "" while the output lives
};

class DecisionOutputs {
 public:
  explicit DecisionOutputs(DecisionOutputsConfig cfg);
  ~DecisionOutputs();  ///< close(0)
  DecisionOutputs(const DecisionOutputs&) = delete;
  DecisionOutputs& operator=(const DecisionOutputs&) = delete;

  /// The sink's writer: never waits for I/O.
  void write(const DecisionRecord& r);
  /// Lets each output write what it holds for at most `drain`, then abandons a stalled one (its
  /// remaining lines count as dropped). Idempotent. The flight recorder itself stays open.
  void close(std::chrono::milliseconds drain = std::chrono::milliseconds(2000));

  bool hasStdout() const { return static_cast<bool>(stdout_); }
  bool hasFlightLog() const { return static_cast<bool>(log_); }
  OutputReport stdoutReport() const;
  OutputReport flightLogReport() const;
  /// One line per output: "output stdout: 391 lines, 0 dropped, 0 late; capture -> out p50 .. p99 .. max .. ms".
  std::string summary() const;

 private:
  struct Line {
    std::string json;
    int64_t t_ns = 0;     ///< the frame's capture time (a heartbeat's: its emit time)
    int64_t emit_ns = 0;  ///< when the sink decided
  };
  struct State;  // the outputs' counters, shared with their threads
  bool consumeStdout(Line& l, uint64_t dropped_before);
  bool consumeLog(Line& l, uint64_t dropped_before);
  bool inWindow(int64_t emit_ns) const;
  std::string stamped(const Line& l, int64_t now_ns, bool& late) const;

  DecisionOutputsConfig cfg_;
  std::unique_ptr<State> st_;
  std::unique_ptr<FdLineWriter> out_fd_;
  std::unique_ptr<OutputThread<Line>> stdout_, log_;
};

}  // namespace lz::pipeline
