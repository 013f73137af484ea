#pragma once
// MAVLink's command protocol for one command at a time: COMMAND_LONG, then wait for the target's
// COMMAND_ACK; with no ACK within ack_timeout the command is sent again with confirmation + 1, at
// most max_retries times, then the command has failed. After MAV_RESULT_IN_PROGRESS the target is
// working on it: no more resends, and the final ACK is awaited for in_progress_timeout. Plain state
// machine, no I/O, no clock of its own (every call gets now_ns), not thread-safe.
#include <cstdint>
#include <optional>

#include "lz/mavlink/messages.hpp"

namespace lz::mavlink {

struct CommandSenderConfig {
  int64_t ack_timeout_ns = 250'000'000;  ///< wait this long for an ACK before resending
  int max_retries = 3;                   ///< resends after the first attempt
  int64_t in_progress_timeout_ns = 5'000'000'000;  ///< after IN_PROGRESS, the final ACK within this
};

class CommandSender {
 public:
  enum class State { Idle, Waiting, Accepted, Refused, Failed };
  struct Stats {
    uint64_t commands = 0;   ///< start() calls
    uint64_t sent = 0;       ///< COMMAND_LONG frames, retries included
    uint64_t retries = 0;
    uint64_t accepted = 0;   ///< ACK with MAV_RESULT_ACCEPTED
    uint64_t refused = 0;    ///< ACK with another final result
    uint64_t failed = 0;     ///< no ACK after every retry
    double last_ack_ms = 0;  ///< first send to ACK of the last acknowledged command
  };

  explicit CommandSender(CommandSenderConfig cfg = {}) : cfg_(cfg) {}
  /// Starts cmd (abandoning one still waiting); returns the first frame to send (confirmation 0).
  CommandLong start(const CommandLong& cmd, int64_t now_ns);
  /// An ACK from (from_sysid, from_compid) to us (our_sysid, our_compid). True if it answers the
  /// command in flight: same command, from its target, and addressed to us (or to nobody in particular).
  bool onAck(const CommandAck& ack, uint8_t from_sysid, uint8_t from_compid, uint8_t our_sysid, uint8_t our_compid,
             int64_t now_ns);
  /// A resend that is due now, if any; moves to Failed once the retries are spent.
  std::optional<CommandLong> poll(int64_t now_ns);

  State state() const { return state_; }
  uint8_t lastResult() const { return last_result_; }  ///< MAV_RESULT of the last ACK
  const Stats& stats() const { return stats_; }

 private:
  CommandSenderConfig cfg_;
  State state_ = State::Idle;
  CommandLong cmd_;
  int64_t first_sent_ns_ = 0, last_sent_ns_ = 0;
  uint8_t last_result_ = 0;
  bool in_progress_ = false;
  Stats stats_;
};

}  // namespace lz::mavlink
