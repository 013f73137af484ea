#pragma once
// First-order IIR low-pass filter driven by timestamps, for the homography error (paper, monocular
// approach: "a low pass filter is applied to homography error to remove the noise").
//
//   y_k = y_{k-1} + alpha (x_k - y_{k-1}),  alpha = dt / (RC + dt),  RC = 1 / (2 pi f_c)
//
// dt is the time since the previous sample, so an irregular frame rate keeps the same cut-off.
// Units: timestamps in int64 nanoseconds (any epoch, monotonic per stream), cut-off in hertz, the
// gap limit in nanoseconds; the filtered value has the unit of the input.
// Plain value type, not thread-safe; one instance per signal.
#include <cstdint>

namespace lz::mono {

class LowPassFilter {
 public:
  /// cutoff_hz > 0 and max_gap_ns > 0, else throws lz::InputError("mono", "mono.lowpass_*", ...).
  LowPassFilter(double cutoff_hz, int64_t max_gap_ns);

  /// Feeds one sample taken at t_ns and returns the filtered value.
  /// The first sample (or the first after reset()) initialises the output to x. A timestamp that is
  /// not after the previous one, or a gap longer than max_gap_ns, restarts the filter at x (counted
  /// in restarts()). A non-finite x changes nothing and returns value().
  double update(double x, int64_t t_ns);

  /// Forgets the state; the next update() initialises.
  void reset();

  bool initialised() const { return initialised_; }
  /// The last output; NaN before the first sample.
  double value() const;
  /// Time constant RC = 1 / (2 pi f_c), in seconds.
  double timeConstantS() const { return rc_s_; }
  double cutoffHz() const { return cutoff_hz_; }
  int64_t maxGapNs() const { return max_gap_ns_; }
  /// Restarts caused by a non-increasing timestamp or a gap (not by the first sample or reset()).
  uint64_t restarts() const { return restarts_; }

 private:
  double cutoff_hz_;
  double rc_s_;
  int64_t max_gap_ns_;
  bool initialised_ = false;
  double y_ = 0.0;
  int64_t last_t_ns_ = 0;
  uint64_t restarts_ = 0;
};

}  // namespace lz::mono
