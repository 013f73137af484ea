#pragma once
// Pairs left and right camera images into stereo frames. Pure logic, no threads, no Aravis: the
// source feeds it images as they arrive and takes pairs out.
//  - FrameId: the cameras count the same triggers. Two cameras' counters need not agree (each
//    starts wherever it was), so the id offset right - left is learned from the first images whose
//    host arrival times lie within the tolerance, and learned again after reset() (a camera came
//    back). Ids are 16-bit on GigE Vision and wrap, skipping 0: the pairer compares them modulo
//    65535 when wrap16 is set.
//  - Timestamp / HostTimestamp: the nearest image of the other side within the tolerance, using the
//    camera's clock (both cameras on one clock: PTP, or the fake cameras) or the host arrival time.
// An image that cannot be paired any more (the other side moved past it, or more than max_pending
// wait on one side) is dropped and counted.
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace lz::capture {

/// One image as the camera delivered it (already 8-bit grey).
struct CameraImage {
  std::shared_ptr<const cv::Mat> image;
  uint64_t frame_id = 0;
  int64_t t_device_ns = 0;   ///< the camera's timestamp
  int64_t t_host_ns = 0;     ///< steady_clock when the buffer completed on the host
};

struct StereoPair {
  CameraImage left, right;
};

class FramePairer {
 public:
  enum class Mode { FrameId, Timestamp, HostTimestamp };
  static Mode parseMode(const std::string& s);  ///< "frame_id" | "timestamp" | "host_timestamp"

  FramePairer(Mode mode, int64_t tolerance_ns, size_t max_pending = 4, bool wrap16 = true);

  /// side 0 = left, 1 = right.
  void add(int side, CameraImage img);
  /// The oldest complete pair, if any.
  std::optional<StereoPair> pop();
  /// Forget pending images and the learned id offset (a camera restarted). Pending images count as
  /// unpaired.
  void reset();

  uint64_t paired() const { return paired_; }
  uint64_t unpaired() const { return unpaired_; }
  bool offsetKnown() const { return offset_known_; }

 private:
  bool matches(const CameraImage& l, const CameraImage& r) const;
  int64_t key(const CameraImage& img) const;
  void tryPair();
  Mode mode_;
  int64_t tol_ns_;
  size_t max_pending_;
  bool wrap16_;
  std::deque<CameraImage> side_[2];
  std::deque<StereoPair> out_;
  bool offset_known_ = false;
  int64_t offset_ = 0;  // right id - left id
  uint64_t paired_ = 0, unpaired_ = 0;
};

}  // namespace lz::capture
