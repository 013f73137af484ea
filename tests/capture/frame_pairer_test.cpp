// FramePairer: left/right pairing by camera timestamp, host time and frame id (with the id offset
// learned, 16-bit wrap, and re-learned after a camera restart). Unpaired images are counted.
#include <gtest/gtest.h>

#include "lz/capture/frame_pairer.hpp"

namespace lz::capture {
namespace {

CameraImage img(uint64_t id, int64_t t_dev_ms, int64_t t_host_ms, int tag = 0) {
  CameraImage c;
  c.image = std::make_shared<const cv::Mat>(1, 1, CV_8UC1, cv::Scalar(tag));
  c.frame_id = id;
  c.t_device_ns = t_dev_ms * 1'000'000;
  c.t_host_ns = t_host_ms * 1'000'000;
  return c;
}

TEST(FramePairer, TimestampPairsNearestWithinTolerance) {
  FramePairer p(FramePairer::Mode::Timestamp, 5'000'000);
  p.add(0, img(1, 100, 0, 1));
  EXPECT_FALSE(p.pop());
  p.add(1, img(7, 130, 0, 2));  // 30 ms away: no pair
  EXPECT_FALSE(p.pop());
  p.add(0, img(2, 133, 0, 3));  // 3 ms from the right image
  auto pair = p.pop();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.frame_id, 2u);
  EXPECT_EQ(pair->right.frame_id, 7u);
  EXPECT_EQ(p.paired(), 1u);
  EXPECT_EQ(p.unpaired(), 1u);  // the left image at 100 ms can never pair now
}

TEST(FramePairer, HostTimestampIgnoresDeviceClocks) {
  FramePairer p(FramePairer::Mode::HostTimestamp, 2'000'000);
  p.add(0, img(1, 5'000'000, 100));
  p.add(1, img(1, 10, 101));  // device clocks far apart, host arrival 1 ms apart
  ASSERT_TRUE(p.pop());
}

TEST(FramePairer, FrameIdLearnsOffsetAndWraps) {
  FramePairer p(FramePairer::Mode::FrameId, 3'000'000);
  // Right camera's counter is 100 ahead; its ids wrap past 65535 to 1 (0 is skipped).
  p.add(0, img(65430, 0, 1000));
  p.add(1, img(65530, 0, 1001));
  ASSERT_TRUE(p.offsetKnown());
  ASSERT_TRUE(p.pop());
  for (uint64_t i = 1; i <= 10; ++i) {
    const uint64_t l = 65430 + i;
    uint64_t r = 65530 + i;
    if (r > 65535) r -= 65535;
    p.add(1, img(r, 0, 1000 + 40 * static_cast<int64_t>(i) + 20));  // host times no longer matter
    p.add(0, img(l, 0, 1000 + 40 * static_cast<int64_t>(i)));
    auto pair = p.pop();
    ASSERT_TRUE(pair) << "i=" << i;
    EXPECT_EQ(pair->left.frame_id, l);
    EXPECT_EQ(pair->right.frame_id, r);
  }
  EXPECT_EQ(p.paired(), 11u);
  EXPECT_EQ(p.unpaired(), 0u);
}

TEST(FramePairer, FrameIdLostFrameIsCountedNotMispaired) {
  FramePairer p(FramePairer::Mode::FrameId, 3'000'000);
  p.add(0, img(10, 0, 0));
  p.add(1, img(20, 0, 0));
  ASSERT_TRUE(p.pop());
  p.add(0, img(11, 0, 33));  // its right partner (21) was lost
  p.add(0, img(12, 0, 66));
  p.add(1, img(22, 0, 66));
  auto pair = p.pop();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.frame_id, 12u);
  EXPECT_EQ(pair->right.frame_id, 22u);
  EXPECT_EQ(p.unpaired(), 1u);
  EXPECT_FALSE(p.pop());
}

TEST(FramePairer, ResetRelearnsOffsetAfterRestart) {
  FramePairer p(FramePairer::Mode::FrameId, 3'000'000);
  p.add(0, img(500, 0, 0));
  p.add(1, img(900, 0, 0));
  ASSERT_TRUE(p.pop());
  p.reset();  // the right camera restarted: its ids begin again at 1
  EXPECT_FALSE(p.offsetKnown());
  p.add(0, img(530, 0, 1000));
  p.add(1, img(1, 0, 1001));
  auto pair = p.pop();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->right.frame_id, 1u);
  p.add(0, img(531, 0, 1033));
  p.add(1, img(2, 0, 1034));
  ASSERT_TRUE(p.pop());
}

TEST(FramePairer, OneSidedStreamIsBoundedAndCounted) {
  FramePairer p(FramePairer::Mode::Timestamp, 1'000'000, 4);
  for (int i = 0; i < 100; ++i) p.add(0, img(static_cast<uint64_t>(i), i * 33, 0));
  EXPECT_FALSE(p.pop());
  EXPECT_EQ(p.unpaired(), 96u);  // only max_pending wait
  p.add(1, img(0, 99 * 33, 0));
  ASSERT_TRUE(p.pop());
  EXPECT_EQ(p.unpaired(), 99u);
}

TEST(FramePairer, ParseMode) {
  EXPECT_EQ(FramePairer::parseMode("frame_id"), FramePairer::Mode::FrameId);
  EXPECT_EQ(FramePairer::parseMode("host_timestamp"), FramePairer::Mode::HostTimestamp);
  EXPECT_THROW(FramePairer::parseMode("nearest"), std::invalid_argument);
}

}  // namespace
}  // namespace lz::capture
