// The autopilot link's parts that need no MAVLink peer (issue 10): the autopilot's attitude in our
// frames, the rangefinder altitude hint, and a hostile stream on the live socket.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "lz/mavlink/messages.hpp"
#include "lz/mavlink/transport.hpp"
#include "lz/pipeline/autopilot_link.hpp"

namespace {

using lz::pipeline::AutopilotLink;
using lz::pipeline::MavlinkConfig;

MavlinkConfig listenConfig() {
  MavlinkConfig c;
  c.enabled = true;
  c.endpoint = "udpin:127.0.0.1:0";
  return c;
}

int portOf(const AutopilotLink& l) {
  const std::string d = l.describe();
  return std::stoi(d.substr(d.find("local port ") + 11));
}

/// Waits until pred() holds, at most 2 s.
template <class P>
bool eventually(P pred) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

TEST(AutopilotLinkParts, TheAutopilotsAttitudePutsTheCameraAxesInTheZUpWorld) {
  auto cfg = listenConfig();
  cfg.imu_yaw_deg = -90;  // camera looking down, image top toward the nose
  AutopilotLink link(cfg, "test.yaml", true);
  // Level, heading north (FRD = NED).
  lz::mavlink::AttitudeQuaternion level;
  const Eigen::Matrix3d R = link.attitudeFromAutopilot(level).toRotationMatrix();  // world <- cam0
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d(0, 0, -1), 1e-9)) << "the view (z) points down\n" << R;
  EXPECT_TRUE(R.col(0).isApprox(Eigen::Vector3d(1, 0, 0), 1e-9)) << "image right (x) is the drone's right: east\n" << R;
  EXPECT_TRUE(R.col(1).isApprox(Eigen::Vector3d(0, -1, 0), 1e-9)) << "image down (y) is the drone's back: south\n" << R;
  // Pitched nose-up by 10 deg (about FRD's y): the belly, and the view with it, swings toward the nose.
  const Eigen::Quaterniond q_ned_frd(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitY()));
  lz::mavlink::AttitudeQuaternion pitched;
  pitched.q1 = static_cast<float>(q_ned_frd.w());
  pitched.q2 = static_cast<float>(q_ned_frd.x());
  pitched.q3 = static_cast<float>(q_ned_frd.y());
  pitched.q4 = static_cast<float>(q_ned_frd.z());
  const Eigen::Vector3d view = link.attitudeFromAutopilot(pitched).toRotationMatrix().col(2);
  EXPECT_NEAR(std::acos(-view.z()) * 180 / M_PI, 10.0, 1e-4) << "10 deg off the vertical";
  EXPECT_GT(view.y(), 0) << "toward the nose (north) when the nose goes up";
  EXPECT_NEAR(view.x(), 0, 1e-6) << "no sideways tilt";
}

TEST(AutopilotLinkParts, ADownwardRangefinderGivesTheAltitudeHintUntilItIsOld) {
  auto cfg = listenConfig();
  cfg.altitude_hint = "distance_sensor";
  cfg.altitude_max_age_ms = 150;
  AutopilotLink link(cfg, "test.yaml", false);
  link.start({});
  auto ap = lz::mavlink::openTransport("udpout:127.0.0.1:" + std::to_string(portOf(link)));
  auto send = [&](uint8_t orientation, uint16_t cm) {
    lz::mavlink::DistanceSensor d;
    d.min_distance = 10;
    d.max_distance = 4000;
    d.current_distance = cm;
    d.orientation = orientation;
    const auto f = lz::mavlink::frameOf(d, 0, 1, 1);
    ASSERT_TRUE(ap->send(f.data(), f.size()));
  };
  EXPECT_TRUE(std::isnan(link.altitudeHintM()));
  send(0, 250);  // forward-looking: not the height
  ASSERT_TRUE(eventually([&] { return link.framesReceived() == 1; }));
  EXPECT_TRUE(std::isnan(link.altitudeHintM()));
  send(25, 5000);  // beyond its max_distance: no reading
  send(25, 352);
  ASSERT_TRUE(eventually([&] { return link.framesReceived() == 3; }));
  EXPECT_NEAR(link.altitudeHintM(), 3.52, 1e-9);
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  EXPECT_TRUE(std::isnan(link.altitudeHintM())) << "older than altitude_max_age_ms";
  link.stop();
}

TEST(AutopilotLinkParts, AHostileStreamIsCountedAndTheHeartbeatsInItStillKeepTheLinkHealthy) {
  auto cfg = listenConfig();
  cfg.heartbeat_timeout_ms = 500;
  AutopilotLink link(cfg, "test.yaml", false);
  std::vector<std::string> health;
  std::mutex mu;
  AutopilotLink::Hooks hooks;
  hooks.health = [&](const std::string& h) {
    std::lock_guard<std::mutex> lock(mu);
    health.push_back(h);
  };
  link.start(hooks);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(mu);
    return !health.empty();
  })) << "the link reports its first state before the autopilot is heard";
  auto ap = lz::mavlink::openTransport("udpout:127.0.0.1:" + std::to_string(portOf(link)));
  std::mt19937 rng(3);
  lz::mavlink::Heartbeat hb;
  hb.type = 2;
  hb.autopilot = 12;
  uint64_t heartbeats = 0;
  for (int i = 0; i < 300; ++i) {
    std::vector<uint8_t> d;
    for (int k = 0; k < 40; ++k) d.push_back(static_cast<uint8_t>(rng()));  // garbage
    auto bad = lz::mavlink::frameOf(hb, 0, 1, 1);
    bad.back() ^= 0x5A;  // bad checksum
    d.insert(d.end(), bad.begin(), bad.end());
    const uint8_t unknown[] = {0xFD, 2, 0, 0, 0, 1, 1, 0x39, 0x30, 0, 7, 7, 0xAA, 0xBB};  // id 12345
    d.insert(d.end(), unknown, unknown + sizeof unknown);
    d.push_back(0xFD);  // a frame cut off at the end of the datagram, completed by the next one's garbage
    if (i % 10 == 0) {
      const auto good = lz::mavlink::frameOf(hb, static_cast<uint8_t>(i), 1, 1);
      d.insert(d.begin(), good.begin(), good.end());
      ++heartbeats;
    }
    ASSERT_TRUE(ap->send(d.data(), d.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(eventually([&] { return link.framesReceived() >= heartbeats; }));
  EXPECT_EQ(link.framesReceived(), heartbeats) << link.summary();
  EXPECT_EQ(link.health(), "") << link.summary();
  const std::string s = link.summary();
  EXPECT_NE(s.find("heartbeat " + std::to_string(heartbeats)), std::string::npos) << s;
  EXPECT_EQ(s.find("bad crc 0,"), std::string::npos) << s;
  EXPECT_EQ(s.find("unknown id 0,"), std::string::npos) << s;
  link.stop();
  std::lock_guard<std::mutex> lock(mu);
  ASSERT_FALSE(health.empty());
  EXPECT_EQ(health.front(), "no autopilot heartbeat yet");
  EXPECT_EQ(health.back(), "");
}

}  // namespace
