#include "lz/mavlink/command_sender.hpp"

namespace lz::mavlink {

CommandLong CommandSender::start(const CommandLong& cmd, int64_t now_ns) {
  cmd_ = cmd;
  cmd_.confirmation = 0;
  state_ = State::Waiting;
  in_progress_ = false;
  first_sent_ns_ = last_sent_ns_ = now_ns;
  ++stats_.commands;
  ++stats_.sent;
  return cmd_;
}

bool CommandSender::onAck(const CommandAck& ack, uint8_t from_sysid, uint8_t from_compid, uint8_t our_sysid,
                          uint8_t our_compid, int64_t now_ns) {
  if (state_ != State::Waiting || ack.command != cmd_.command) return false;
  // Addressed to another sender of the same command (a ground station's): not our answer.
  if (ack.target_system != 0 && ack.target_system != our_sysid) return false;
  if (ack.target_component != 0 && ack.target_component != our_compid) return false;
  // A broadcast target (0) accepts an ACK from anyone; otherwise only the target may answer.
  if (cmd_.target_system != 0 && from_sysid != cmd_.target_system) return false;
  if (cmd_.target_component != 0 && from_compid != cmd_.target_component) return false;
  last_result_ = ack.result;
  if (ack.result == kMavResultInProgress) {
    in_progress_ = true;  // the target works on it: wait for the final ACK, do not resend
    last_sent_ns_ = now_ns;
    return true;
  }
  stats_.last_ack_ms = 1e-6 * static_cast<double>(now_ns - first_sent_ns_);
  if (ack.result == kMavResultAccepted) {
    state_ = State::Accepted;
    ++stats_.accepted;
  } else {
    state_ = State::Refused;
    ++stats_.refused;
  }
  return true;
}

std::optional<CommandLong> CommandSender::poll(int64_t now_ns) {
  if (state_ != State::Waiting) return std::nullopt;
  if (in_progress_) {
    if (now_ns - last_sent_ns_ >= cfg_.in_progress_timeout_ns) {
      state_ = State::Failed;
      ++stats_.failed;
    }
    return std::nullopt;
  }
  if (now_ns - last_sent_ns_ < cfg_.ack_timeout_ns) return std::nullopt;
  if (cmd_.confirmation >= cfg_.max_retries) {
    state_ = State::Failed;
    ++stats_.failed;
    return std::nullopt;
  }
  ++cmd_.confirmation;
  last_sent_ns_ = now_ns;
  ++stats_.sent;
  ++stats_.retries;
  return cmd_;
}

}  // namespace lz::mavlink
