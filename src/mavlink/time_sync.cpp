#include "lz/mavlink/time_sync.hpp"

#include <cmath>
#include <cstdlib>

namespace lz::mavlink {

Timesync TimeSync::request(int64_t local_now_ns) {
  Timesync t;
  t.tc1 = 0;
  t.ts1 = local_now_ns;
  return t;
}

Timesync TimeSync::answer(const Timesync& req, int64_t local_now_ns) {
  Timesync t;
  t.tc1 = local_now_ns;
  t.ts1 = req.ts1;
  return t;
}

bool TimeSync::onReply(const Timesync& reply, int64_t local_now_ns) {
  const int64_t rtt = local_now_ns - reply.ts1;
  if (reply.tc1 == 0 || rtt < 0 || rtt > cfg_.max_rtt_ns) {
    ++rejected_;
    return false;
  }
  last_rtt_ns_ = rtt;
  const int64_t sample = reply.tc1 - (reply.ts1 + rtt / 2);
  if (samples_ == 0) {
    offset_ns_ = sample;
  } else if (std::llabs(sample - offset_ns_) > cfg_.reset_jump_ns) {
    // The autopilot rebooted or its clock was set: after three such replies, believe them.
    if (++far_in_a_row_ < 3) {
      ++rejected_;
      return false;
    }
    offset_ns_ = sample;
    far_in_a_row_ = 0;
  } else {
    offset_ns_ += static_cast<int64_t>(std::llround(cfg_.smoothing * static_cast<double>(sample - offset_ns_)));
    far_in_a_row_ = 0;
  }
  ++samples_;
  return true;
}

}  // namespace lz::mavlink
