#pragma once
// The simulated descent as a source. Every frame is rendered ahead into memory at construction
// (in parallel), so the simulator is never what a profile measures.
#include <atomic>
#include <vector>

#include "lz/capture/source.hpp"
#include "lz/sim/simulator.hpp"

namespace lz::capture {

class SimSource : public Source {
 public:
  /// max_frames > 0 renders only the first max_frames frames. render_ahead: render every frame in
  /// the constructor (oneTBB, in parallel), so that a paced run is never held up by the renderer;
  /// false: render each frame when next() reaches it, so that a run stopped early (requestStop)
  /// never pays for the frames it did not use.
  explicit SimSource(const sim::SimConfig& cfg, size_t max_frames = 0, bool render_ahead = true);
  bool next(SourceEvent& ev) override;
  /// Thread-safe: next() returns false from its next call on.
  void requestStop() override { stop_.store(true); }
  /// Back to the first frame and IMU sample, stop cleared: the same descent again, for a second
  /// graph on the same frames (rendered-ahead frames are kept; others are rendered again, the same).
  /// Not while a run reads from this source.
  void rewind();
  const StereoCalibration& calibration() const override { return sim_.calibration(); }
  size_t frameCount() const override { return frames_.size(); }
  std::string describe() const override;
  const sim::Simulator& simulator() const { return sim_; }
  /// Pre-rendering time (seconds), for the log.
  double renderSeconds() const { return render_s_; }

 private:
  sim::Simulator sim_;
  struct Frame {
    int64_t t_ns;
    std::shared_ptr<const cv::Mat> left, right;
    FrameTruth truth;
  };
  /// frames_[i].left is null until frame i is rendered (render_ahead = false).
  void ensureRendered(size_t i);
  std::vector<Frame> frames_;
  size_t next_frame_ = 0, next_imu_ = 0;
  double render_s_ = 0;
  bool render_ahead_ = true;
  std::atomic<bool> stop_{false};
};

}  // namespace lz::capture
