#pragma once
// A source yields timestamped events (IMU samples and stereo frames) in sensor-time order.
// Pacing (real time or as fast as possible) is the runner's job, not the source's, except for a
// live source (a camera), whose frames come at their own pace and are never waited for.
// Not thread-safe: one consumer calls next(); requestStop() may come from any thread.
#include <functional>
#include <memory>
#include <string>

#include "lz/core/stereo_calibration.hpp"
#include "lz/core/types.hpp"

namespace lz::capture {

struct SourceEvent {
  /// Fault: a live source lost its camera(s); frames resume with the next Kind::Frame.
  enum class Kind { Imu, Frame, BadFrame, Fault };
  Kind kind = Kind::Imu;
  int64_t t_sensor_ns = 0;
  ImuSample imu;                         ///< Kind::Imu
  std::shared_ptr<const cv::Mat> left;   ///< Kind::Frame: CV_8UC1
  std::shared_ptr<const cv::Mat> right;
  FrameTruth truth;                      ///< Kind::Frame, when the source knows it
  std::string error;                     ///< Kind::BadFrame / Fault: what was wrong
  int64_t t_capture_ns = 0;              ///< live sources: steady_clock when the frame was complete (0 = at hand-over)
  uint64_t frame_id = 0;                 ///< live sources: the left camera's frame id
  /// Kind::Frame: the right image's sensor time when the source knows it apart (0 = the same as
  /// t_sensor_ns). The runner rejects a pair further apart than runtime.max_pair_skew_ms.
  int64_t t_right_sensor_ns = 0;
  bool inject_stage_fault = false;       ///< fault injection: faults.stage fails on this frame
};

/// Where a live source writes what happens to its cameras (lost, reconnected); may be empty.
using SourceLog = std::function<void(const std::string&)>;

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
  /// A camera: no pacing, and frames are dropped (latest wins), never waited for.
  virtual bool live() const { return false; }
  /// Thread-safe: next() returns false soon after.
  virtual void requestStop() {}
  /// Capture counters (buffers, pairing, faults) for the stats line and the summary; "" = none.
  virtual std::string statsLine() const { return ""; }
  virtual void setLog(SourceLog log) { (void)log; }
};

}  // namespace lz::capture
