#include "lz/pipeline/frame_admission.hpp"

#include <algorithm>

namespace lz::pipeline {

FrameAdmission::FrameAdmission(int max_in_flight, DecisionSink& sink, LatencyMonitor& mon, Submit submit)
    : max_in_flight_(std::max(1, max_in_flight)), sink_(sink), mon_(mon), submit_(std::move(submit)) {}

void FrameAdmission::admitted() {
  mon_.frames_admitted.fetch_add(1);
  mon_.in_flight.store(in_flight_);
  int seen = mon_.max_in_flight_seen.load();
  while (in_flight_ > seen && !mon_.max_in_flight_seen.compare_exchange_weak(seen, in_flight_)) {
  }
}

void FrameAdmission::offer(const StereoFrame& f) {
  mon_.frames_offered.fetch_add(1);
  sink_.registerFrame(f.seq, f.t_ns, f.truth);
  std::optional<uint64_t> superseded;
  bool admit = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (in_flight_ < max_in_flight_) {
      ++in_flight_;
      admitted();
      admit = true;
    } else {
      if (mailbox_) superseded = mailbox_->seq;
      mailbox_ = f;
    }
  }
  if (superseded && sink_.supersede(*superseded)) mon_.frames_dropped.fetch_add(1);
  if (admit) submit_(f);
}

void FrameAdmission::release() {
  std::optional<StereoFrame> next;
  {
    std::lock_guard<std::mutex> lock(mu_);
    while (mailbox_) {
      StereoFrame f = std::move(*mailbox_);
      mailbox_.reset();
      if (sink_.pending(f.seq)) {
        next = std::move(f);
        break;
      }
      mon_.frames_expired_waiting.fetch_add(1);  // its deadline ABORT is already out
    }
    if (next) {
      admitted();
    } else {
      --in_flight_;
      mon_.in_flight.store(in_flight_);
    }
  }
  if (next) submit_(*next);
}

int FrameAdmission::inFlight() const {
  std::lock_guard<std::mutex> lock(mu_);
  return in_flight_;
}

}  // namespace lz::pipeline
