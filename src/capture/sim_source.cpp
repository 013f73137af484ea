#include "lz/capture/sim_source.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <chrono>


namespace lz::capture {

SimSource::SimSource(const sim::SimConfig& cfg, size_t max_frames, bool render_ahead)
    : sim_(cfg), render_ahead_(render_ahead) {
  size_t n = sim_.frameCount();
  if (max_frames > 0 && max_frames < n) n = max_frames;
  frames_.resize(n);
  if (!render_ahead_) return;
  const auto t0 = std::chrono::steady_clock::now();
  {
    tbb::parallel_for(size_t{0}, n, [&](size_t i) {
      ensureRendered(i);
    });
  }
  render_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void SimSource::ensureRendered(size_t i) {
  if (frames_[i].left) return;
  sim::SimFrame f = sim_.renderFrame(i);
  frames_[i] = Frame{f.t_ns, std::make_shared<const cv::Mat>(std::move(f.left)),
                     std::make_shared<const cv::Mat>(std::move(f.right)), f.truth};
}

void SimSource::rewind() {
  next_frame_ = 0;
  next_imu_ = 0;
  stop_.store(false);
}

bool SimSource::next(SourceEvent& ev) {
  const auto& imu = sim_.imu();
  const bool have_frame = next_frame_ < frames_.size();
  const bool have_imu = next_imu_ < imu.size();
  if (!have_frame || stop_.load()) return false;  // the stream ends with the last frame
  // IMU samples at or before the frame come first.
  if (have_imu && imu[next_imu_].t_ns <= sim_.frameTimeNs(next_frame_)) {
    ev = SourceEvent{};
    ev.kind = SourceEvent::Kind::Imu;
    ev.imu = imu[next_imu_++];
    ev.t_sensor_ns = ev.imu.t_ns;
    return true;
  }
  if (!frames_[next_frame_].left) {
    const auto t0 = std::chrono::steady_clock::now();
    ensureRendered(next_frame_);
    render_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  Frame& f = frames_[next_frame_++];
  ev = SourceEvent{};
  ev.kind = SourceEvent::Kind::Frame;
  ev.t_sensor_ns = f.t_ns;
  ev.left = f.left;
  ev.right = f.right;
  ev.truth = f.truth;
  if (!render_ahead_) f = Frame{};  // rendered on demand: nothing holds on to it after hand-over
  return true;
}

std::string SimSource::describe() const {
  const auto& c = sim_.config();
  return fmt::format("sim scene={} {}x{} f={}px B={}m {:.1f}->{:.1f} m, {} frames at {} Hz ({})",
                     c.scene.type, c.rig.width, c.rig.height, c.rig.focal_px, c.rig.baseline_m,
                     c.trajectory.start_alt_m, c.trajectory.end_alt_m, frames_.size(), c.fps,
                     render_ahead_ ? fmt::format("rendered in {:.1f} s", render_s_) : std::string("rendered on demand"));
}

}  // namespace lz::capture
