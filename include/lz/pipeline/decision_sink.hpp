#pragma once
// The decision sink and its deadline watchdog.
//  - Every frame the source delivers is registered with a deadline t_ns + D.
//  - Decisions are written in seq order. A frame without a result by its deadline gets ABORT
//    "deadline" at the deadline (from the watchdog thread, which is not a TBB task, so it fires even
//    when every worker is busy). A result that comes later is dropped and counted: never a late LAND.
//  - A frame superseded before admission is removed (counted as dropped, no decision).
//  - Heartbeat: when no decision has been written for heartbeat_ms, ABORT "stale" (seq -1).
//  - Override (setOverride("autopilot")): every decision becomes ABORT with that reason until cleared.
//  - Source fault (setFault("camera")): ABORT "camera" (seq -1) at once and as every heartbeat
//    until the source delivers again (clearFault()).
// Thread-safe. Writers are called under the sink's lock, in order.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "lz/pipeline/latency_monitor.hpp"
#include "lz/pipeline/messages.hpp"

namespace lz::pipeline {

struct DecisionRecord {
  int64_t seq = -1;            ///< -1 for a heartbeat
  int64_t t_ns = 0;            ///< capture time of the frame (heartbeat: emit time)
  int64_t emit_ns = 0;         ///< steady_clock when written
  Decision decision = Decision::Abort;
  std::string reason;
  bool hold = false;           ///< UNKNOWN from the fusion's non-rigid hold (wait; bounded by the pipeline)
  bool resolving = false;      ///< UNKNOWN only from depth noise at this height: descend to resolve
  double latency_ms = 0;       ///< emit - capture
  double slope_deg = std::nan("");
  double roughness_m = std::nan("");
  double coverage = std::nan("");
  double height_m = std::nan("");
  double homography_error_px = std::nan("");
  double homography_error_footprint_px = std::nan("");
  double tracked_fraction = std::nan("");
  CueAlone stereo_alone, mono_alone;  ///< both cues on: each cue's own decision (set = false otherwise)
  FrameTruth truth;
};

/// Receives decisions in order. Called with the sink's lock held: keep it short, never call back.
using DecisionWriter = std::function<void(const DecisionRecord&)>;

/// JSON object per line: seq, t_ns, decision, reason, latency_ms, slope_deg, roughness_m, ...
std::string toJsonLine(const DecisionRecord& r);

class DecisionSink {
 public:
  /// deadline_ns <= 0 disables deadlines and heartbeats (deterministic mode).
  DecisionSink(int64_t deadline_ns, int64_t heartbeat_ns, LatencyMonitor& mon, DecisionWriter writer);
  ~DecisionSink();

  void registerFrame(uint64_t seq, int64_t t_ns, const FrameTruth& truth);
  /// The frame was replaced by a newer one before admission. False if it had already been decided
  /// (its deadline ABORT is out), so it is not a drop.
  bool supersede(uint64_t seq);
  /// True while the frame still waits for a decision (not expired, not superseded).
  bool pending(uint64_t seq) const;
  /// A result from the graph. False if it came too late (dropped).
  bool complete(const DecisionMsg& msg);

  /// A source fault, e.g. "camera" (a camera stopped delivering): writes ABORT <reason> (seq -1)
  /// at once, and every heartbeat carries the reason instead of "stale" until clearFault().
  void setFault(const std::string& reason);
  void clearFault();
  bool faulted() const;
  /// ABORT decisions written for a fault (the first one and its heartbeats).
  uint64_t faultAborts() const;

  /// While set ("" clears it), every decision written is ABORT with this reason, e.g. "autopilot"
  /// (the autopilot link is down): written at once, then as every frame's and heartbeat's decision.
  void setOverride(const std::string& reason);
  /// Decisions turned into ABORT by the override (the first one included).
  uint64_t overrideAborts() const;

  /// Starts/stops the watchdog thread (no-op without deadlines).
  void start();
  void stop();

 private:
  struct Entry {
    uint64_t seq;
    int64_t t_ns, deadline_ns;
    FrameTruth truth;
    bool done = false;
    DecisionRecord rec;
  };
  void flushLocked();
  void writeLocked(DecisionRecord& r);
  void expireLocked(int64_t now);
  void abortNowLocked(const std::string& reason);  // ABORT (seq -1) written now
  void watchdogLoop();

  const int64_t deadline_ns_, heartbeat_ns_;
  LatencyMonitor& mon_;
  DecisionWriter writer_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Entry> pending_;   // in seq order
  int64_t last_emit_ns_ = 0;
  bool running_ = false, stop_ = false;
  std::string fault_;            // "" = none
  uint64_t fault_aborts_ = 0;
  std::string override_;         // "" = none
  uint64_t override_aborts_ = 0;
  std::thread watchdog_;
};

}  // namespace lz::pipeline
