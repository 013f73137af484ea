// The command handshake: COMMAND_LONG until COMMAND_ACK, bounded retries.
#include <gtest/gtest.h>

#include "lz/mavlink/command_sender.hpp"

namespace {

using namespace lz::mavlink;
constexpr int64_t kMs = 1'000'000;

CommandLong pause() {
  CommandLong c;
  c.command = kMavCmdDoPauseContinue;
  c.target_system = 1;
  c.target_component = 1;
  return c;
}

CommandAck ackOf(uint16_t command, uint8_t result) {
  CommandAck a;
  a.command = command;
  a.result = result;
  return a;
}

TEST(CommandSender, ResendsWithRisingConfirmationThenFailsAfterTheRetries) {
  CommandSender s({100 * kMs, 2});
  const CommandLong first = s.start(pause(), 0);
  EXPECT_EQ(first.confirmation, 0);
  EXPECT_FALSE(s.poll(99 * kMs).has_value());
  const auto r1 = s.poll(100 * kMs);
  ASSERT_TRUE(r1.has_value());
  EXPECT_EQ(r1->confirmation, 1);
  EXPECT_EQ(r1->command, kMavCmdDoPauseContinue);
  const auto r2 = s.poll(200 * kMs);
  ASSERT_TRUE(r2.has_value());
  EXPECT_EQ(r2->confirmation, 2);
  EXPECT_FALSE(s.poll(299 * kMs).has_value());
  EXPECT_EQ(s.state(), CommandSender::State::Waiting);
  EXPECT_FALSE(s.poll(300 * kMs).has_value());
  EXPECT_EQ(s.state(), CommandSender::State::Failed);
  EXPECT_EQ(s.stats().sent, 3u);
  EXPECT_EQ(s.stats().retries, 2u);
  EXPECT_EQ(s.stats().failed, 1u);
}

TEST(CommandSender, AnAckFromTheTargetEndsItAndOthersAreIgnored) {
  CommandSender s({100 * kMs, 3});
  s.start(pause(), 0);
  EXPECT_FALSE(s.onAck(ackOf(kMavCmdDoPauseContinue, kMavResultAccepted), 2, 1, 1, 191, 10 * kMs));  // another system
  EXPECT_FALSE(s.onAck(ackOf(400, kMavResultAccepted), 1, 1, 1, 191, 10 * kMs));                     // another command
  EXPECT_EQ(s.state(), CommandSender::State::Waiting);
  ASSERT_TRUE(s.poll(100 * kMs).has_value());
  EXPECT_TRUE(s.onAck(ackOf(kMavCmdDoPauseContinue, kMavResultAccepted), 1, 1, 1, 191, 130 * kMs));
  EXPECT_EQ(s.state(), CommandSender::State::Accepted);
  EXPECT_NEAR(s.stats().last_ack_ms, 130.0, 1e-9);
  EXPECT_FALSE(s.poll(1000 * kMs).has_value());  // nothing more to send
  EXPECT_EQ(s.stats().accepted, 1u);
}

TEST(CommandSender, InProgressStopsTheResendsAndARefusalIsFinal) {
  CommandSender s({100 * kMs, 3, 1000 * kMs});
  s.start(pause(), 0);
  EXPECT_TRUE(s.onAck(ackOf(kMavCmdDoPauseContinue, kMavResultInProgress), 1, 1, 1, 191, 90 * kMs));
  EXPECT_FALSE(s.poll(190 * kMs).has_value()) << "the target works on it: no resend";
  EXPECT_FALSE(s.poll(1000 * kMs).has_value());
  EXPECT_EQ(s.state(), CommandSender::State::Waiting);
  EXPECT_TRUE(s.onAck(ackOf(kMavCmdDoPauseContinue, 4 /* MAV_RESULT_FAILED */), 1, 1, 1, 191, 1050 * kMs));
  EXPECT_EQ(s.state(), CommandSender::State::Refused);
  EXPECT_EQ(s.lastResult(), 4);
  EXPECT_EQ(s.stats().refused, 1u);
  // And an IN_PROGRESS that never finishes fails after in_progress_timeout.
  CommandSender t({100 * kMs, 3, 1000 * kMs});
  t.start(pause(), 0);
  EXPECT_TRUE(t.onAck(ackOf(kMavCmdDoPauseContinue, kMavResultInProgress), 1, 1, 1, 191, 10 * kMs));
  EXPECT_FALSE(t.poll(1010 * kMs).has_value());
  EXPECT_EQ(t.state(), CommandSender::State::Failed);
}

TEST(CommandSender, AnAckAddressedToAnotherSenderIsNotOurs) {
  CommandSender s({100 * kMs, 3});
  s.start(pause(), 0);
  CommandAck a = ackOf(kMavCmdDoPauseContinue, kMavResultAccepted);
  a.target_system = 255;  // a ground station's
  a.target_component = 190;
  EXPECT_FALSE(s.onAck(a, 1, 1, 1, 191, 10 * kMs));
  a.target_system = 1;
  a.target_component = 191;
  EXPECT_TRUE(s.onAck(a, 1, 1, 1, 191, 20 * kMs));
  EXPECT_EQ(s.state(), CommandSender::State::Accepted);
}

}  // namespace
