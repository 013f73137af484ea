#pragma once
// Two Aravis cameras as one stereo source (source.type: aravis).
//  - Each camera runs its own fixed buffer pool and one-slot mailbox (see aravis_camera.hpp);
//    next() converts the newest images, pairs them (frame id or timestamp within the graph file's
//    tolerance) and returns the oldest complete pair. Unpaired images are counted and dropped.
//  - Trigger: free_running (the cameras' own rate), hardware (a line; the rig's trigger generator
//    sets the rate), software (this source fires both cameras at source.camera.frame_rate, or once
//    per next() call in on-demand mode, which deterministic runs use: no frame is ever lost then).
//  - Camera loss: a camera quiet for longer than source.camera.timeout_ms is detached and reopened
//    every reconnect_ms by a supervisor thread. When no pair came for timeout_ms, next() returns a
//    Kind::Fault event once; the next pair ends the fault.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "lz/capture/aravis_camera.hpp"
#include "lz/capture/frame_pairer.hpp"
#include "lz/capture/source.hpp"

namespace lz::capture {

struct StereoCaptureStats {
  CameraCounters left, right;
  uint64_t paired = 0, unpaired = 0;
  uint64_t faults = 0;        ///< Kind::Fault events (no pair for timeout_ms)
  uint64_t triggers = 0;      ///< software trigger rounds fired
  uint64_t trigger_errors = 0;
  uint64_t stale = 0;         ///< on demand: images that came before their request's trigger, dropped
};

class AravisStereoSource : public Source {
 public:
  /// Opens both cameras (throws lz::InputError naming the graph file, key, camera id and feature;
  /// a camera that cannot be reached at start is an InputError on source.camera.<side>_id).
  /// The cameras' image size must match the calibration's.
  AravisStereoSource(const CameraSettings& s, StereoCalibration calib, const std::string& file, bool on_demand,
                     size_t max_frames = 0);
  ~AravisStereoSource() override;

  bool next(SourceEvent& ev) override;
  const StereoCalibration& calibration() const override { return calib_; }
  size_t frameCount() const override { return max_frames_; }
  std::string describe() const override;
  bool live() const override { return true; }
  void requestStop() override;
  std::string statsLine() const override;
  void setLog(SourceLog log) override;

  StereoCaptureStats stats() const;

 private:
  void log(const std::string& m);
  void superviseLoop();
  void triggerLoop();
  bool triggerBoth();

  CameraSettings s_;
  StereoCalibration calib_;
  std::string file_;
  const bool on_demand_;
  const size_t max_frames_;
  FramePairer pairer_;  // next()'s thread only

  std::mutex wake_mu_;
  std::condition_variable wake_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> resync_{false};
  std::atomic<uint64_t> paired_{0}, unpaired_{0}, faults_{0}, triggers_{0}, trigger_errors_{0}, stale_{0};
  size_t delivered_ = 0;
  int64_t last_pair_ns_ = 0;
  int64_t grace_until_ns_ = 0;
  bool fault_ = false;
  bool awaiting_ = false;
  int64_t trig_ns_ = 0;

  mutable std::mutex log_mu_;
  SourceLog log_;
  std::thread supervisor_, trigger_thread_;
  std::unique_ptr<AravisCamera> cams_[2];  // last: destroyed first (their stream threads notify wake_)
};

}  // namespace lz::capture
