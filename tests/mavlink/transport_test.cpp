// UDP transport on loopback and endpoint strings.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "lz/mavlink/messages.hpp"
#include "lz/mavlink/transport.hpp"

namespace {

using namespace lz::mavlink;

/// Reads until one frame parses or timeout_ms passes.
std::vector<Frame> readFrames(Transport& t, int timeout_ms) {
  Parser p;
  std::vector<Frame> got;
  std::vector<uint8_t> buf(2048);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (got.empty() && std::chrono::steady_clock::now() < end) {
    const size_t n = t.receive(buf.data(), buf.size(), 20);
    p.feed(buf.data(), n, [&](const Frame& f) { got.push_back(f); });
  }
  return got;
}

TEST(MavlinkTransport, UdpinAnswersTheConfirmedSenderAndUdpoutHearsTheReply) {
  auto listen = openTransport("udpin:127.0.0.1:0");
  const std::string d = listen->describe();
  const auto at = d.find("local port ");
  ASSERT_NE(at, std::string::npos) << d;
  const int port = std::stoi(d.substr(at + 11));
  ASSERT_GT(port, 0);
  const auto hb = frameOf(Heartbeat{}, 0, 1, 1);
  EXPECT_FALSE(listen->send(hb.data(), hb.size())) << "no peer yet: nothing to send to";

  auto out = openTransport("udpout:127.0.0.1:" + std::to_string(port));
  ASSERT_TRUE(out->send(hb.data(), hb.size()));
  auto got = readFrames(*listen, 2000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].msgid, Heartbeat::kId);
  EXPECT_FALSE(listen->send(hb.data(), hb.size())) << "a datagram alone does not make its sender the peer";
  listen->confirmPeer();  // the link does this once the datagram held a valid frame from the autopilot

  NamedValueInt v;
  v.value = 1;
  v.name = "LZ_SAFE";
  const auto reply = frameOf(v, 1, 1, 191);
  ASSERT_TRUE(listen->send(reply.data(), reply.size()));
  got = readFrames(*out, 2000);
  ASSERT_EQ(got.size(), 1u);
  NamedValueInt back;
  ASSERT_TRUE(decode(got[0], back));
  EXPECT_EQ(back.name, "LZ_SAFE");
  EXPECT_EQ(back.value, 1);
  EXPECT_EQ(out->receive(nullptr, 0, 30), 0u) << "nothing more came";

  // Garbage from a third socket is received but does not take the link over unless confirmed.
  auto intruder = openTransport("udpout:127.0.0.1:" + std::to_string(port));
  const uint8_t junk[] = {1, 2, 3};
  ASSERT_TRUE(intruder->send(junk, sizeof junk));
  std::vector<uint8_t> buf(64);
  size_t n = 0;
  for (int i = 0; i < 50 && n == 0; ++i) n = listen->receive(buf.data(), buf.size(), 20);
  ASSERT_EQ(n, sizeof junk);
  ASSERT_TRUE(listen->send(reply.data(), reply.size()));
  EXPECT_EQ(readFrames(*out, 2000).size(), 1u) << "the reply still goes to the confirmed peer";
  EXPECT_EQ(intruder->receive(buf.data(), buf.size(), 50), 0u);
}

TEST(MavlinkTransport, MalformedEndpointsAreRefusedWithTheReason) {
  auto message = [](const std::string& e) -> std::string {
    try {
      openTransport(e);
    } catch (const std::exception& ex) {
      return ex.what();
    }
    return "";
  };
  EXPECT_NE(message("14540").find("expected udpin:HOST:PORT"), std::string::npos);
  EXPECT_NE(message("udpout:127.0.0.1:99999").find("expected a UDP port"), std::string::npos);
  EXPECT_NE(message("udpout:127.0.0.1:abc").find("got 'abc'"), std::string::npos);
  EXPECT_NE(message("tcp:127.0.0.1:5760").find("expected udpin:, udpout: or serial:"), std::string::npos);
  EXPECT_NE(message("serial:/dev/ttyUSB0:12").find("expected a baud rate"), std::string::npos);
  EXPECT_NE(message("serial:/nonexistent/tty:57600").find("open"), std::string::npos);
  EXPECT_NE(message("serial:/dev/null:57600").find("not a terminal"), std::string::npos);
}

}  // namespace
