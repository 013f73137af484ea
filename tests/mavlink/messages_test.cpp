// The typed MAVLink messages: byte-exact against node-mavlink 2.3.0, an independent
// implementation, and decode(encode(m)) == m for every message the link uses.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lz/mavlink/messages.hpp"

namespace {

using namespace lz::mavlink;

std::vector<uint8_t> fromHex(const std::string& hex) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) out.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  return out;
}

/// The one frame in bytes, parsed.
Frame parseOne(const std::vector<uint8_t>& bytes) {
  Parser p;
  std::vector<Frame> got;
  p.feed(bytes.data(), bytes.size(), [&](const Frame& f) { got.push_back(f); });
  EXPECT_EQ(got.size(), 1u);
  return got.empty() ? Frame{} : got.front();
}

// Each serialized by node-mavlink 2.3.0 (MavLinkProtocolV2.serialize) from the values in the test.
TEST(MavlinkMessages, WhatWeSendIsByteForByteWhatNodeMavlinkSends) {
  NamedValueInt nvi;
  nvi.time_boot_ms = 123456;
  nvi.value = -1;
  nvi.name = "LZ_SAFE";
  EXPECT_EQ(frameOf(nvi, 7, 1, 191), fromHex("fd0f00000701bffc000040e20100ffffffff4c5a5f534146453d41"));

  StatusText st;
  st.severity = kSeverityWarning;
  st.text = "LZ ABORT: stereo: slope 14.2 deg";
  EXPECT_EQ(frameOf(st, 8, 1, 191),
            fromHex("fd2100000801bffd0000044c5a2041424f52543a2073746572656f3a20736c6f70652031342e3220646567e901"));

  CommandLong cl;
  cl.command = kMavCmdDoPauseContinue;
  cl.target_system = 1;
  cl.target_component = 1;
  cl.confirmation = 2;
  EXPECT_EQ(frameOf(cl, 9, 1, 191),
            fromHex("fd2100000901bf4c000000000000000000000000000000000000000000000000000000000000c100010102d705"));

  Timesync ts;
  ts.tc1 = 0;
  ts.ts1 = 1234567890123;
  EXPECT_EQ(frameOf(ts, 10, 1, 191), fromHex("fd0e00000a01bf6f00000000000000000000cb04fb711f01e023"));

  Heartbeat hb;
  hb.type = kMavTypeOnboardController;
  hb.autopilot = kMavAutopilotInvalid;
  hb.system_status = kMavStateActive;
  EXPECT_EQ(frameOf(hb, 11, 1, 191), fromHex("fd0900000b01bf0000000000000012080004034b0c"));
}

TEST(MavlinkMessages, WhatTheAutopilotSendsDecodesToNodeMavlinksValues) {
  CommandAck ack;
  ASSERT_TRUE(decode(parseOne(fromHex("fd0a00000301014d0000c10000000000000001bf7a23")), ack));
  EXPECT_EQ(ack.command, kMavCmdDoPauseContinue);
  EXPECT_EQ(ack.result, kMavResultAccepted);
  EXPECT_EQ(ack.target_system, 1);
  EXPECT_EQ(ack.target_component, 191);

  DistanceSensor ds;
  ASSERT_TRUE(decode(parseOne(fromHex("fd0d0000040101840000e80300000a00a00f60010000191eac")), ds));
  EXPECT_EQ(ds.time_boot_ms, 1000u);
  EXPECT_EQ(ds.min_distance, 10);
  EXPECT_EQ(ds.max_distance, 4000);
  EXPECT_EQ(ds.current_distance, 352);
  EXPECT_EQ(ds.orientation, 25);

  ScaledImu si;
  ASSERT_TRUE(decode(parseOne(fromHex("fd0f00000501011a0000d0070000f4ff050017fc5a00dcff267190")), si));
  EXPECT_EQ(si.time_boot_ms, 2000u);
  EXPECT_EQ(si.xacc, -12);
  EXPECT_EQ(si.yacc, 5);
  EXPECT_EQ(si.zacc, -1001);
  EXPECT_EQ(si.xgyro, 90);
  EXPECT_EQ(si.ygyro, -36);
  EXPECT_EQ(si.zgyro, 38);

  AttitudeQuaternion aq;
  ASSERT_TRUE(decode(parseOne(fromHex("fd1400000601011f0000b80b00000000003f0000003f000000bf0000003fb767")), aq));
  EXPECT_EQ(aq.time_boot_ms, 3000u);
  EXPECT_FLOAT_EQ(aq.q1, 0.5f);
  EXPECT_FLOAT_EQ(aq.q2, 0.5f);
  EXPECT_FLOAT_EQ(aq.q3, -0.5f);
  EXPECT_FLOAT_EQ(aq.q4, 0.5f);

  Altitude alt;
  ASSERT_TRUE(decode(parseOne(fromHex("fd2000000701018d000000093d0000000000000000000000000000000000000000000000000000002040218d")), alt));
  EXPECT_EQ(alt.time_usec, 4000000u);
  EXPECT_FLOAT_EQ(alt.bottom_clearance, 2.5f);

  SystemTime sys;
  ASSERT_TRUE(decode(parseOne(fromHex("fd0a000008010102000000a84711e5450600881355fb")), sys));
  EXPECT_EQ(sys.time_unix_usec, 1765700000000000u);
  EXPECT_EQ(sys.time_boot_ms, 5000u);

  HighresImu hi;
  ASSERT_TRUE(decode(parseOne(fromHex("fd3d00000c01bf690000c8550f0000000000636addbe8d91293e63051c41cdf4b83df35214bd70431c3d00000000"
                                      "0000000000000000000000000000000000000000000000003f94ff")),
                     hi));
  EXPECT_EQ(hi.time_usec, 1005000u);
  EXPECT_FLOAT_EQ(hi.xacc, -0.4324523f);
  EXPECT_FLOAT_EQ(hi.zacc, 9.751315f);
  EXPECT_FLOAT_EQ(hi.ygyro, -0.03621192f);
  EXPECT_EQ(hi.fields_updated, 0x3f);
}

TEST(MavlinkMessages, DecodeRefusesAnotherMessageAndRoundTripsEveryField) {
  Heartbeat hb;
  hb.custom_mode = 0xDEADBEEF;
  hb.type = 2;
  hb.autopilot = 12;
  hb.base_mode = 81;
  hb.system_status = 5;
  const Frame f = parseOne(frameOf(hb, 0, 1, 1));
  HighresImu wrong;
  EXPECT_FALSE(decode(f, wrong));
  Heartbeat back;
  ASSERT_TRUE(decode(f, back));
  EXPECT_EQ(back.custom_mode, hb.custom_mode);
  EXPECT_EQ(back.type, 2);
  EXPECT_EQ(back.autopilot, 12);
  EXPECT_EQ(back.base_mode, 81);
  EXPECT_EQ(back.system_status, 5);

  DistanceSensor ds;
  ds.time_boot_ms = 77;
  ds.current_distance = 1234;
  ds.horizontal_fov = 0.5f;
  ds.quaternion = {1, 0, 0, 0};
  ds.signal_quality = 99;  // the last extension byte: not truncated
  DistanceSensor dback;
  ASSERT_TRUE(decode(parseOne(frameOf(ds, 1, 1, 1)), dback));
  EXPECT_EQ(dback.current_distance, 1234);
  EXPECT_FLOAT_EQ(dback.horizontal_fov, 0.5f);
  EXPECT_FLOAT_EQ(dback.quaternion[0], 1.0f);
  EXPECT_EQ(dback.signal_quality, 99);

  StatusText st;
  st.text = std::string(80, 'x');  // longer than the field: cut to 50
  StatusText sback;
  ASSERT_TRUE(decode(parseOne(frameOf(st, 2, 1, 1)), sback));
  EXPECT_EQ(sback.text, std::string(50, 'x'));

  // A v2 sender truncated the trailing zeros: the missing fields read as zero.
  Timesync ts;
  ts.tc1 = 5;
  Timesync tback;
  ASSERT_TRUE(decode(parseOne(frameOf(ts, 3, 1, 1)), tback));
  EXPECT_EQ(tback.tc1, 5);
  EXPECT_EQ(tback.ts1, 0);
}

}  // namespace
