#pragma once
// `lz-pipeline --record DIR`: the source's raw inputs (the cam0/cam1 images and imu0) as an EuRoC/ASL
// folder (lz::io::EurocWriter: the layout lz-sim writes and `source.type: euroc` replays), so that
// any flight can be replayed in deterministic mode. Written on threads of their own behind bounded
// queues (lz/pipeline/output_thread.hpp), niced, so recording never slows deciding:
//  - frames: a short queue (PNG writes cost milliseconds); when it is full the oldest frame is
//    dropped and counted: a replay then has a gap in its images;
//  - IMU samples: a long queue (20 s at 200 Hz) of microsecond writes; a drop is counted too.
// Threading: frame() and imu() from the source's thread (they only queue); close() once, from the
// owner. A write error (disk full) ends the recording, counted and reported, never the run.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include <opencv2/core.hpp>

#include "lz/core/stereo_calibration.hpp"
#include "lz/core/types.hpp"

namespace lz::pipeline {

class InputRecorder {
 public:
  /// Creates dir's EuRoC tree and its calibration (throws lz::InputError naming dir when it cannot).
  InputRecorder(const std::string& dir, const StereoCalibration& calib, double cam_rate_hz, double imu_rate_hz,
                size_t frame_queue = 8, size_t imu_queue = 4096);
  ~InputRecorder();
  InputRecorder(const InputRecorder&) = delete;
  InputRecorder& operator=(const InputRecorder&) = delete;

  /// Queues one stereo pair (the images are shared, not copied). Never waits for the disk.
  void frame(int64_t t_ns, std::shared_ptr<const cv::Mat> left, std::shared_ptr<const cv::Mat> right,
             const FrameTruth& truth);
  /// Queues one IMU sample. Never waits for the disk.
  void imu(const ImuSample& s);
  /// Writes what is queued (at most 5 s), closes the files. Idempotent.
  void close();
  /// "record DIR: F frames (D dropped), I IMU samples (J dropped)[; error: ...]\n".
  std::string summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lz::pipeline
