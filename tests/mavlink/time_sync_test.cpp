// Autopilot clock to local clock from TIMESYNC round trips.
#include <gtest/gtest.h>

#include "lz/mavlink/time_sync.hpp"

namespace {

using namespace lz::mavlink;
constexpr int64_t kMs = 1'000'000;

/// The autopilot's answer to a request sent at local time t, its clock = local + offset, read
/// `there` ns after the request left.
Timesync answerOf(int64_t t, int64_t offset, int64_t there) {
  return TimeSync::answer(TimeSync::request(t), t + there + offset);
}

TEST(TimeSync, ASymmetricRoundTripGivesTheOffsetAndMapsTimesBack) {
  TimeSync s;
  EXPECT_FALSE(s.valid());
  const int64_t offset = 123'456'789'000;  // the autopilot booted long before us
  ASSERT_TRUE(s.onReply(answerOf(1000 * kMs, offset, 2 * kMs), 1004 * kMs));
  EXPECT_TRUE(s.valid());
  EXPECT_EQ(s.offsetNs(), offset);
  EXPECT_NEAR(s.lastRttMs(), 4.0, 1e-9);
  EXPECT_EQ(s.toLocalNs(offset + 5000 * kMs), 5000 * kMs);
}

TEST(TimeSync, SlowRepliesAndRequestsAreNotUsedAndARebootIsBelievedOnlyWhenItRepeats) {
  TimeSync s;
  const int64_t offset = 50 * kMs;
  EXPECT_FALSE(s.onReply(answerOf(0, offset, 20 * kMs), 40 * kMs));  // 40 ms round trip
  EXPECT_FALSE(s.onReply(TimeSync::request(5), 6));                   // tc1 = 0: a request, not a reply
  EXPECT_FALSE(s.valid());
  ASSERT_TRUE(s.onReply(answerOf(100 * kMs, offset, kMs), 102 * kMs));
  // Asymmetric jitter moves the estimate only by the smoothing share.
  ASSERT_TRUE(s.onReply(answerOf(200 * kMs, offset, 2 * kMs), 202 * kMs));  // reads 1 ms high
  EXPECT_NEAR(static_cast<double>(s.offsetNs() - offset), 0.2 * kMs, 1.0);
  // The autopilot rebooted: its clock is 10 s behind. Two replies are not believed, the third is.
  const int64_t rebooted = offset - 10'000 * kMs;
  EXPECT_FALSE(s.onReply(answerOf(300 * kMs, rebooted, kMs), 302 * kMs));
  EXPECT_FALSE(s.onReply(answerOf(400 * kMs, rebooted, kMs), 402 * kMs));
  EXPECT_TRUE(s.onReply(answerOf(500 * kMs, rebooted, kMs), 502 * kMs));
  EXPECT_EQ(s.offsetNs(), rebooted);
}

}  // namespace
