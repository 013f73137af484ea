#include "lz/pipeline/input_recorder.hpp"

#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <exception>

#include "lz/io/euroc.hpp"
#include "lz/pipeline/output_thread.hpp"

namespace lz::pipeline {

namespace {

struct FrameItem {
  int64_t t_ns = 0;
  std::shared_ptr<const cv::Mat> left, right;
  FrameTruth truth;
};

/// The recording threads yield to the graph's: nice 10 on this thread alone.
void niceThisThread() { (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10); }

}  // namespace

struct InputRecorder::Impl {
  std::string dir;
  io::EurocWriter writer;
  std::mutex writer_mu;  // the frame and IMU threads share the writer
  std::string error;     // under writer_mu: the first write error (the recording ended)
  bool niced_frames = false, niced_imu = false;  // each thread's own flag
  std::unique_ptr<OutputThread<FrameItem>> frames;
  std::unique_ptr<OutputThread<ImuSample>> imus;
  bool closed = false;

  Impl(const std::string& d, const StereoCalibration& calib, double cam_hz, double imu_hz)
      : dir(d), writer(d, calib, cam_hz, imu_hz) {}

  /// One write under the writer's lock; false (and the error kept) once any write failed.
  template <class F>
  bool guarded(F&& f) {
    std::lock_guard<std::mutex> lock(writer_mu);
    if (!error.empty()) return false;
    try {
      f();
      return true;
    } catch (const std::exception& e) {
      error = e.what();
      return false;
    }
  }
};

InputRecorder::InputRecorder(const std::string& dir, const StereoCalibration& calib, double cam_rate_hz,
                             double imu_rate_hz, size_t frame_queue, size_t imu_queue)
    : impl_(std::make_unique<Impl>(dir, calib, cam_rate_hz, imu_rate_hz)) {
  Impl* m = impl_.get();
  m->frames = std::make_unique<OutputThread<FrameItem>>("record frames", frame_queue, [m](FrameItem& f, uint64_t) {
    if (!m->niced_frames) {
      niceThisThread();
      m->niced_frames = true;
    }
    return m->guarded([&] { m->writer.writeFrame(f.t_ns, *f.left, *f.right, f.truth); });
  });
  m->imus = std::make_unique<OutputThread<ImuSample>>("record imu", imu_queue, [m](ImuSample& s, uint64_t) {
    if (!m->niced_imu) {
      niceThisThread();
      m->niced_imu = true;
    }
    return m->guarded([&] { m->writer.writeImu({s}); });
  });
}

InputRecorder::~InputRecorder() { close(); }

void InputRecorder::frame(int64_t t_ns, std::shared_ptr<const cv::Mat> left, std::shared_ptr<const cv::Mat> right,
                          const FrameTruth& truth) {
  if (!left || !right) return;
  impl_->frames->push(FrameItem{t_ns, std::move(left), std::move(right), truth});
}

void InputRecorder::imu(const ImuSample& s) { impl_->imus->push(s); }

void InputRecorder::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  m.frames->close(std::chrono::milliseconds(5000));
  m.imus->close(std::chrono::milliseconds(5000));
  std::lock_guard<std::mutex> lock(m.writer_mu);
  try {
    m.writer.close();
  } catch (const std::exception& e) {
    if (m.error.empty()) m.error = e.what();
  }
}

std::string InputRecorder::summary() const {
  const Impl& m = *impl_;
  const OutputStats f = m.frames->stats(), i = m.imus->stats();
  std::string err;
  {
    std::lock_guard<std::mutex> lock(const_cast<Impl&>(m).writer_mu);
    err = m.error;
  }
  return fmt::format("record {}: {} frames ({} dropped), {} IMU samples ({} dropped){}\n", m.dir, f.written, f.dropped,
                     i.written, i.dropped, err.empty() ? std::string() : "; recording ended: " + err);
}

}  // namespace lz::pipeline
