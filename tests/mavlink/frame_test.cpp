// MAVLink v2 framing: checksum, encoding and a parser that survives a hostile stream.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "lz/mavlink/frame.hpp"

namespace {

using lz::mavlink::Frame;
using lz::mavlink::Parser;

std::vector<uint8_t> fromHex(const std::string& hex) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) out.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  return out;
}

// Serialized by node-mavlink 2.3.0 (MavLinkProtocolV2, system 42, component 191), an independent
// implementation: HEARTBEAT seq 7 {custom_mode 0, type 18 onboard controller, autopilot 8 invalid,
// base_mode 0, system_status 4 active, mavlink_version 3}; HIGHRES_IMU seq 8 {time_usec 123456789,
// acc (0.5, -0.25, -9.81), gyro (0.01, 0.02, -0.03), mag 0, abs_pressure 1013.25, diff 0,
// pressure_alt 12.5, temperature 21, fields_updated 0x3f, id 0} (v2 drops its two trailing zeros).
const char* const kHeartbeatHex = "fd090000072abf00000000000000120800040338b0";
const char* const kHighresImuHex =
    "fd3d0000082abf69000015cd5b07000000000000003f000080bec3f51cc10ad7233c0ad7a33c8fc2f5bc000000000000000000000000"
    "00507d4400000000000048410000a8413f4bd6";

std::vector<uint8_t> heartbeatPayload() { return {0, 0, 0, 0, 18, 8, 0, 4, 3}; }

std::vector<uint8_t> highresImuPayload() {
  std::vector<uint8_t> p(63, 0);
  const uint64_t t = 123456789;
  std::memcpy(p.data(), &t, 8);
  const float f[13] = {0.5f, -0.25f, -9.81f, 0.01f, 0.02f, -0.03f, 0, 0, 0, 1013.25f, 0, 12.5f, 21};
  std::memcpy(p.data() + 8, f, sizeof f);
  const uint16_t fields = 0x3f;
  std::memcpy(p.data() + 60, &fields, 2);
  return p;  // id (byte 62) = 0
}

std::vector<Frame> parseAll(Parser& p, const std::vector<uint8_t>& bytes, size_t chunk = 0) {
  std::vector<Frame> out;
  auto sink = [&](const Frame& f) { out.push_back(f); };
  if (chunk == 0) {
    p.feed(bytes.data(), bytes.size(), sink);
  } else {
    for (size_t i = 0; i < bytes.size(); i += chunk) p.feed(bytes.data() + i, std::min(chunk, bytes.size() - i), sink);
  }
  return out;
}

TEST(MavlinkFrame, Crc16IsMcrf4xx) {
  const char* check = "123456789";  // the catalogue's check value for CRC-16/MCRF4XX: 0x6F91
  EXPECT_EQ(lz::mavlink::crc16(reinterpret_cast<const uint8_t*>(check), 9), 0x6F91);
}

TEST(MavlinkFrame, EncodingMatchesNodeMavlinkByteForByte) {
  const auto hb = heartbeatPayload();
  EXPECT_EQ(lz::mavlink::encodeFrame(0, hb.data(), hb.size(), 7, 42, 191), fromHex(kHeartbeatHex));
  const auto imu = highresImuPayload();
  EXPECT_EQ(lz::mavlink::encodeFrame(105, imu.data(), imu.size(), 8, 42, 191), fromHex(kHighresImuHex));
}

TEST(MavlinkFrame, ParserDecodesNodeMavlinkFramesZeroExtended) {
  Parser p;
  std::vector<uint8_t> stream = fromHex(kHeartbeatHex);
  const auto imu = fromHex(kHighresImuHex);
  stream.insert(stream.end(), imu.begin(), imu.end());
  const auto frames = parseAll(p, stream);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].msgid, 0u);
  EXPECT_EQ(frames[0].seq, 7);
  EXPECT_EQ(frames[0].sysid, 42);
  EXPECT_EQ(frames[0].compid, 191);
  EXPECT_EQ(frames[0].payload, heartbeatPayload());
  EXPECT_EQ(frames[1].msgid, 105u);
  EXPECT_EQ(frames[1].payload, highresImuPayload()) << "the dropped trailing zeros are restored";
  EXPECT_EQ(p.stats().frames, 2u);
  EXPECT_EQ(p.stats().garbage_bytes + p.stats().bad_crc + p.stats().unknown_id, 0u);
}

TEST(MavlinkFrame, EveryTableMessageRoundTripsInAnyChunking) {
  std::mt19937 rng(3);
  std::vector<uint8_t> stream;
  std::vector<std::vector<uint8_t>> sent;
  std::vector<uint32_t> ids;
  for (const uint32_t id : {0u, 2u, 26u, 31u, 76u, 77u, 105u, 111u, 132u, 141u, 252u, 253u}) {
    const auto* info = lz::mavlink::messageInfo(id);
    ASSERT_NE(info, nullptr) << id;
    std::vector<uint8_t> payload(info->max_len);
    for (auto& b : payload) b = static_cast<uint8_t>(rng());
    payload.back() = 0;  // exercise the truncation
    const auto f = lz::mavlink::encodeFrame(id, payload.data(), payload.size(), static_cast<uint8_t>(id), 1, 1);
    stream.insert(stream.end(), f.begin(), f.end());
    sent.push_back(payload);
    ids.push_back(id);
  }
  for (const size_t chunk : {size_t{0}, size_t{1}, size_t{7}, size_t{64}}) {
    Parser p;
    const auto frames = parseAll(p, stream, chunk);
    ASSERT_EQ(frames.size(), sent.size()) << "chunk " << chunk;
    for (size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(frames[i].msgid, ids[i]);
      EXPECT_EQ(frames[i].payload, sent[i]) << lz::mavlink::messageInfo(ids[i])->name;
    }
  }
}

TEST(MavlinkFrame, GarbageBadChecksumsUnknownIdsAndTruncationAreCountedAndSkipped) {
  std::mt19937 rng(11);
  const auto hb = heartbeatPayload();
  const auto good = lz::mavlink::encodeFrame(0, hb.data(), hb.size(), 1, 1, 1);
  std::vector<uint8_t> stream;
  int expected = 0, corrupted = 0;
  for (int i = 0; i < 200; ++i) {
    const int kind = static_cast<int>(rng() % 4);
    if (kind == 0) {  // random garbage, STX bytes included
      for (int k = 0; k < 1 + static_cast<int>(rng() % 40); ++k) stream.push_back(static_cast<uint8_t>(rng() % 3 == 0 ? 0xFD : rng()));
    } else if (kind == 1) {  // a frame with one payload bit flipped: must never be delivered
      auto f = good;
      f[lz::mavlink::kHeaderV2 + rng() % hb.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
      stream.insert(stream.end(), f.begin(), f.end());
      ++corrupted;
    } else if (kind == 2) {  // an unknown message id (a valid-looking frame of message 9999)
      auto f = good;
      f[7] = 0x0F;
      f[8] = 0x27;
      stream.insert(stream.end(), f.begin(), f.end());
    } else {
      stream.insert(stream.end(), good.begin(), good.end());
      ++expected;
    }
  }
  // A frame cut short at the end of the stream.
  stream.insert(stream.end(), good.begin(), good.begin() + 6);
  Parser p;
  const auto frames = parseAll(p, stream, 5);
  // Garbage may end in a false STX that swallows the frame behind it, so count what came through:
  // every delivered frame is an intact heartbeat, and nearly all good ones came through.
  for (const auto& f : frames) {
    EXPECT_EQ(f.msgid, 0u);
    EXPECT_EQ(f.payload, hb);
  }
  EXPECT_GE(static_cast<int>(frames.size()), expected * 9 / 10);
  EXPECT_LE(static_cast<int>(frames.size()), expected);
  EXPECT_GE(p.stats().bad_crc, static_cast<uint64_t>(corrupted));
  EXPECT_GT(p.stats().unknown_id, 0u);
  EXPECT_GT(p.stats().garbage_bytes, 0u);
  std::printf("%d good, %d corrupted: %zu delivered; %llu garbage bytes, %llu bad checksums, %llu unknown ids\n", expected,
              corrupted, frames.size(), static_cast<unsigned long long>(p.stats().garbage_bytes),
              static_cast<unsigned long long>(p.stats().bad_crc), static_cast<unsigned long long>(p.stats().unknown_id));
}

TEST(MavlinkFrame, SignedFramesAreParsedWithoutVerifyingTheSignature) {
  const auto hb = heartbeatPayload();
  auto f = lz::mavlink::encodeFrame(0, hb.data(), hb.size(), 1, 1, 1);
  f[2] = lz::mavlink::kIncompatSigned;  // the checksum covers the flags: recompute it
  const size_t n = f[1];
  uint16_t crc = lz::mavlink::crc16(f.data() + 1, lz::mavlink::kHeaderV2 - 1 + n);
  const uint8_t extra = lz::mavlink::messageInfo(0)->crc_extra;
  crc = lz::mavlink::crc16(&extra, 1, crc);
  f[lz::mavlink::kHeaderV2 + n] = static_cast<uint8_t>(crc & 0xFF);
  f[lz::mavlink::kHeaderV2 + n + 1] = static_cast<uint8_t>(crc >> 8);
  f.insert(f.end(), lz::mavlink::kSignatureLen, 0xAB);
  const auto again = lz::mavlink::encodeFrame(0, hb.data(), hb.size(), 2, 1, 1);
  f.insert(f.end(), again.begin(), again.end());
  Parser p;
  const auto frames = parseAll(p, f, 3);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(frames[0].signed_frame);
  EXPECT_FALSE(frames[1].signed_frame);
  EXPECT_EQ(frames[1].seq, 2) << "the signature's 13 bytes were skipped, not parsed as garbage";
  EXPECT_EQ(p.stats().garbage_bytes, 0u);
}

TEST(MavlinkFrame, EncodingRejectsUnknownIdsAndOverlongPayloads) {
  const std::vector<uint8_t> big(64, 1);
  EXPECT_THROW(lz::mavlink::encodeFrame(9999, big.data(), 4, 0, 1, 1), std::invalid_argument);
  EXPECT_THROW(lz::mavlink::encodeFrame(0, big.data(), 10, 0, 1, 1), std::invalid_argument) << "HEARTBEAT is 9 bytes";
  EXPECT_EQ(lz::mavlink::messageInfo(9999), nullptr);
}

}  // namespace
