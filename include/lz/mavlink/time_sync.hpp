#pragma once
// Autopilot clock to local clock, from MAVLink TIMESYNC round trips (both clocks in ns). We send
// {tc1 = 0, ts1 = local now}; the autopilot answers {tc1 = its now, ts1 = our ts1}. With the round
// trip r, the autopilot read its clock at local time ts1 + r/2, so offset = tc1 - (ts1 + r/2).
// Replies with a long round trip are not used; the offset is smoothed. Plain, not thread-safe.
#include <cstdint>

#include "lz/mavlink/messages.hpp"

namespace lz::mavlink {

struct TimeSyncConfig {
  int64_t max_rtt_ns = 10'000'000;     ///< a reply slower than this says little about the offset
  double smoothing = 0.2;              ///< weight of a new sample in the running offset
  int64_t reset_jump_ns = 100'000'000; ///< an offset this far off three times in a row: start again
};

class TimeSync {
 public:
  explicit TimeSync(TimeSyncConfig cfg = {}) : cfg_(cfg) {}
  /// The request to send now.
  static Timesync request(int64_t local_now_ns);
  /// Our answer to the peer's request (tc1 == 0).
  static Timesync answer(const Timesync& req, int64_t local_now_ns);
  /// A reply to one of our requests (tc1 != 0). False when not used (too slow, from the future).
  bool onReply(const Timesync& reply, int64_t local_now_ns);
  bool valid() const { return samples_ > 0; }
  /// autopilot time - local time (ns); 0 until valid().
  int64_t offsetNs() const { return offset_ns_; }
  int64_t toLocalNs(int64_t autopilot_ns) const { return autopilot_ns - offset_ns_; }
  double lastRttMs() const { return 1e-6 * static_cast<double>(last_rtt_ns_); }
  uint64_t samples() const { return samples_; }
  uint64_t rejected() const { return rejected_; }

 private:
  TimeSyncConfig cfg_;
  int64_t offset_ns_ = 0, last_rtt_ns_ = 0;
  uint64_t samples_ = 0, rejected_ = 0;
  int far_in_a_row_ = 0;
};

}  // namespace lz::mavlink
