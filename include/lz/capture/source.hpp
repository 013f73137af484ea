#pragma once
// A source yields timestamped events (IMU samples and stereo frames) in sensor-time order.
// Pacing (real time or as fast as possible) is the runner's job, not the source's.
// Not thread-safe: one consumer calls next().
#include <memory>
#include <string>

#include "lz/core/stereo_calibration.hpp"
#include "lz/core/types.hpp"

namespace lz::capture {

struct SourceEvent {
  enum class Kind { Imu, Frame, BadFrame };
  Kind kind = Kind::Imu;
  int64_t t_sensor_ns = 0;
  ImuSample imu;                         ///< Kind::Imu
  std::shared_ptr<const cv::Mat> left;   ///< Kind::Frame: CV_8UC1
  std::shared_ptr<const cv::Mat> right;
  FrameTruth truth;                      ///< Kind::Frame, when the source knows it
  std::string error;                     ///< Kind::BadFrame: what was wrong, naming the file
};

class Source {
 public:
  virtual ~Source() = default;
  /// The next event; false at the end of the stream.
  virtual bool next(SourceEvent& ev) = 0;
  /// The calibration the source's images follow.
  virtual const StereoCalibration& calibration() const = 0;
  /// Frames the stream holds (for progress); 0 if unknown.
  virtual size_t frameCount() const = 0;
  virtual std::string describe() const = 0;
};

}  // namespace lz::capture
