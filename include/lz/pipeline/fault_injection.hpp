#pragma once
// Fault injection: one stage throws or stalls, or the IMU stream or the frame pairs go
// bad, inside a window of sensor time. From the graph file's `faults:` section or --set, so that
// tests and users can check that every fault gives ABORT or UNKNOWN with a reason naming it, on
// time, and that the pipeline recovers by itself once the window is over.
#include <memory>
#include <string>

#include "lz/capture/source.hpp"

namespace lz::pipeline {

struct FaultConfig {
  std::string stage = "none";         ///< node that fails in the window: none|rectify|match|cloud|grid|homography
  std::string stage_fault = "throw";  ///< throw: the node throws | stall: the node sleeps stall_ms per frame
  double stall_ms = 300;              ///< stall: sleep per frame in the window (ms)
  std::string imu = "none";           ///< IMU fault in the window: none|stop|jump|repeat|nan|inf
  double imu_jump_s = 2;              ///< jump: the IMU clock reads this far ahead in the window (s)
  std::string frame = "none";         ///< frame fault: none|size_mismatch|time_mismatch|clock_backwards
  double time_mismatch_ms = 40;       ///< time_mismatch: the right image is this much older than the left (ms)
  double clock_backwards_s = 1;       ///< clock_backwards: sensor time steps back this far at from_s, once (s)
  double from_s = 1;                  ///< window start: seconds of sensor time after the first event
  double to_s = 2;                    ///< window end (s); clock_backwards ignores it
  // The outputs' faults (lz/pipeline/decision_outputs.hpp, autopilot_link.hpp); their window is
  // from_s..to_s after the first decision, on the steady clock.
  double stdout_stall_ms = 0;         ///< stdout stops taking lines this long, once, at from_s (0 = off): a reader that stopped
  double log_sync_ms = 0;             ///< each flight-log fdatasync in the window takes this much longer (0 = off): a slow SD card
  bool log_enospc = false;            ///< flight-log writes in the window fail with ENOSPC: a full disk
  double serial_stall_ms = 0;         ///< the autopilot link's sends stop this long, once, at from_s (0 = off): a port that stops draining

  /// A fault the source applies (stage, IMU, frame).
  bool active() const { return stage != "none" || imu != "none" || frame != "none"; }
  /// A fault an output applies.
  bool outputActive() const { return stdout_stall_ms > 0 || log_sync_ms > 0 || log_enospc || serial_stall_ms > 0; }
};

/// Wraps a source and applies the IMU and frame faults of cfg; marks the frames in the window for
/// the stage fault (SourceEvent::inject_stage_fault), which the graph's stage applies. Owns the
/// inner source. Not thread-safe, like any Source (requestStop is forwarded and is).
class FaultInjectingSource : public capture::Source {
 public:
  FaultInjectingSource(std::unique_ptr<capture::Source> inner, const FaultConfig& cfg);

  bool next(capture::SourceEvent& ev) override;
  const StereoCalibration& calibration() const override { return inner_->calibration(); }
  size_t frameCount() const override { return inner_->frameCount(); }
  std::string describe() const override;
  bool live() const override { return inner_->live(); }
  void requestStop() override { inner_->requestStop(); }
  std::string statsLine() const override { return inner_->statsLine(); }
  void setLog(capture::SourceLog log) override { inner_->setLog(std::move(log)); }

  /// Events the faults changed or removed so far.
  uint64_t injected() const { return injected_; }

 private:
  bool inWindow(int64_t t_sensor_ns) const;

  std::unique_ptr<capture::Source> inner_;
  FaultConfig cfg_;
  bool have_t0_ = false;
  int64_t t0_ns_ = 0;        // sensor time of the first event
  int64_t last_imu_t_ns_ = 0;
  bool stepped_back_ = false;  // clock_backwards: the step has happened
  uint64_t injected_ = 0;
};

}  // namespace lz::pipeline
