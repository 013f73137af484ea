#pragma once
// A time-indexed ring of attitudes: one writer (the IMU node), many lock-free readers (the cloud
// node). at(t) interpolates (slerp) between the two samples around t, or returns the newest sample
// if it is within tolerance of t; nullopt means "no attitude" (too old, too new, or empty).
//
// Lock-free: every slot is a seqlock. Sample k lives in slot k % capacity, and that slot's version
// is 2 * (k / capacity + 1) once sample k is complete (odd while being written), so a reader knows
// exactly which sample it read and detects both a concurrent write and a completed overwrite.
// Slot fields are atomics (release stores, acquire loads; no fences), so there is no data race
// even when a read overlaps a write, and TSan understands every ordering used.
#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace lz::imu {

class AttitudeBuffer {
 public:
  explicit AttitudeBuffer(size_t capacity = 1024);   ///< capacity >= 2 (smaller values are raised)
  /// Writer only. t_ns must increase; a non-increasing t_ns is ignored.
  void push(int64_t t_ns, const Eigen::Quaterniond& q_world_body);
  /// Any thread. Between two stored samples: slerp. Newer than the newest by <= tolerance_ns:
  /// the newest. Otherwise (older than the oldest still stored, too new, empty, or the two samples
  /// around t further apart than max_gap_ns: an IMU dropout): nullopt.
  std::optional<Eigen::Quaterniond> at(int64_t t_ns, int64_t tolerance_ns,
                                       int64_t max_gap_ns = std::numeric_limits<int64_t>::max()) const;
  /// Why at() returned nullopt, with the stored sample times around t that decided it.
  struct Miss {
    enum class Kind { None, Empty, TooNew, TooOld, Gap };
    Kind kind = Kind::None;
    int64_t before_ns = 0;  ///< TooNew: the newest sample; Gap: the sample before t
    int64_t after_ns = 0;   ///< TooOld: the oldest stored sample when searched; Gap: the sample after t
    int64_t newest_ns = 0;  ///< the newest sample (0 if Empty)
  };
  /// As at(); on nullopt `why` says which case (on success its kind is None). Same snapshot, so
  /// the reason matches the answer even while the writer runs.
  std::optional<Eigen::Quaterniond> at(int64_t t_ns, int64_t tolerance_ns, int64_t max_gap_ns, Miss& why) const;
  int64_t newestTimeNs() const;   ///< 0 if empty
  /// Writer only. Forgets every stored sample (a clock that went backwards); the next push starts
  /// a new timeline. Readers see an empty buffer until then.
  void reset();
  size_t capacity() const { return slots_.size(); }

 private:
  struct Slot {
    std::atomic<uint64_t> version{0};  // odd while being written
    std::atomic<int64_t> t_ns{0};
    std::atomic<double> q[4] = {1.0, 0.0, 0.0, 0.0};  // w x y z
  };
  /// Reads logical sample k (k < count_). False if it has been overwritten (or is being).
  bool read(uint64_t k, int64_t& t, Eigen::Quaterniond& q) const;
  std::vector<Slot> slots_;
  std::atomic<uint64_t> count_{0};   // samples written
  std::atomic<uint64_t> first_{0};   // samples before this index were forgotten by reset()
  int64_t last_pushed_t_ns_ = 0;     // writer only
};

}  // namespace lz::imu
