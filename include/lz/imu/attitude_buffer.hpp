#pragma once
// A time-indexed ring of attitudes: one writer (the IMU node), many lock-free readers (the cloud
// node). at(t) interpolates (slerp) between the two samples around t, or returns the newest sample
// if it is within tolerance of t; nullopt means "no attitude" (too old, too new, or empty).
#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

namespace lz::imu {

class AttitudeBuffer {
 public:
  explicit AttitudeBuffer(size_t capacity = 1024);
  /// Writer only. t_ns must increase.
  void push(int64_t t_ns, const Eigen::Quaterniond& q_world_body);
  /// Any thread.
  std::optional<Eigen::Quaterniond> at(int64_t t_ns, int64_t tolerance_ns) const;
  int64_t newestTimeNs() const;   ///< 0 if empty

 private:
  struct Slot {
    std::atomic<uint64_t> version{0};  // odd while being written
    int64_t t_ns = 0;
    double q[4] = {1, 0, 0, 0};        // w x y z
  };
  bool read(size_t idx, int64_t& t, Eigen::Quaterniond& q) const;
  std::vector<Slot> slots_;
  std::atomic<uint64_t> count_{0};   // samples written
};

}  // namespace lz::imu
