// The autopilot link's parts that need no MAVLink peer: the autopilot's attitude in our
// frames, the rangefinder altitude hint, and a hostile stream on the live socket.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "lz/mavlink/messages.hpp"
#include "lz/mavlink/transport.hpp"
#include "lz/core/error.hpp"
#include "lz/pipeline/autopilot_link.hpp"
#include "lz/pipeline/graph_config.hpp"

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
  cfg.altitude_max_age_ms = 1000;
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
  EXPECT_TRUE(std::isnan(link.altitudeHintM(0)));
  send(0, 250);  // forward-looking: not the height
  ASSERT_TRUE(eventually([&] { return link.framesReceived() == 1; }));
  EXPECT_TRUE(std::isnan(link.altitudeHintM(0)));
  send(25, 5000);  // beyond its max_distance: no reading
  send(25, 352);
  ASSERT_TRUE(eventually([&] { return link.framesReceived() == 3; }));
  EXPECT_NEAR(link.altitudeHintM(0), 3.52, 1e-9);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  EXPECT_TRUE(std::isnan(link.altitudeHintM(0))) << "older than altitude_max_age_ms";
  link.stop();

  // Deterministic: by the readings' own times against the frame's, whatever the replay speed.
  AutopilotLink det(cfg, "test.yaml", true);
  det.start({});
  auto ap2 = lz::mavlink::openTransport("udpout:127.0.0.1:" + std::to_string(portOf(det)));
  for (uint32_t t_ms : {1000u, 1500u}) {
    lz::mavlink::DistanceSensor d;
    d.time_boot_ms = t_ms;
    d.min_distance = 10;
    d.max_distance = 4000;
    d.current_distance = static_cast<uint16_t>(t_ms / 5);  // 2.00 m, then 3.00 m
    d.orientation = 25;
    const auto f = lz::mavlink::frameOf(d, 0, 1, 1);
    ASSERT_TRUE(ap2->send(f.data(), f.size()));
  }
  ASSERT_TRUE(eventually([&] { return det.framesReceived() == 2; }));
  EXPECT_TRUE(std::isnan(det.altitudeHintM(900'000'000))) << "no reading yet at 0.9 s";
  EXPECT_NEAR(det.altitudeHintM(1'200'000'000), 2.0, 1e-9) << "the reading at 1.0 s, not the newer one";
  EXPECT_NEAR(det.altitudeHintM(1'600'000'000), 3.0, 1e-9);
  EXPECT_TRUE(std::isnan(det.altitudeHintM(2'600'000'000))) << "1.1 s old: older than altitude_max_age_ms";
  det.stop();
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

TEST(AutopilotLinkParts, ImuMessagesReachTheGraphInSiUnitsAndCameraAxesAtTheirOwnTimes) {
  for (const std::string kind : {"highres_imu", "scaled_imu"}) {
    auto cfg = listenConfig();
    cfg.imu = kind;
    cfg.imu_roll_deg = 180;  // FRD -> (x, -y, -z)
    // Long enough for the receive thread on a loaded machine under a sanitizer (the negative case
    // below waits all of it).
    cfg.sync_wait_ms = 2000;
    AutopilotLink link(cfg, "test.yaml", true);  // deterministic: samples wait in the link's queue
    link.start({});
    auto ap = lz::mavlink::openTransport("udpout:127.0.0.1:" + std::to_string(portOf(link)));
    auto sendFrame = [&](const std::vector<uint8_t>& f) { ASSERT_TRUE(ap->send(f.data(), f.size())); };
    sendFrame(lz::mavlink::frameOf(lz::mavlink::Heartbeat{}, 0, 1, 1));
    for (int i = 1; i <= 3; ++i) {
      if (kind == "highres_imu") {
        lz::mavlink::HighresImu m;
        m.time_usec = static_cast<uint64_t>(i) * 5000;
        m.xacc = 0.5f;
        m.yacc = -0.25f;
        m.zacc = -9.75f;
        m.xgyro = 0.01f;
        m.ygyro = 0.02f;
        m.zgyro = -0.03f;
        sendFrame(lz::mavlink::frameOf(m, static_cast<uint8_t>(i), 1, 1));
      } else {
        lz::mavlink::ScaledImu m;
        m.time_boot_ms = static_cast<uint32_t>(i * 5);
        m.xacc = 51;  // mG
        m.yacc = -25;
        m.zacc = -994;
        m.xgyro = 10;  // mrad/s
        m.ygyro = 20;
        m.zgyro = -30;
        sendFrame(lz::mavlink::frameOf(m, static_cast<uint8_t>(i), 1, 1));
      }
    }
    std::vector<lz::ImuSample> got;
    ASSERT_TRUE(link.takeImuUpTo(10'000'000, got)) << kind << ": " << link.summary();
    ASSERT_EQ(got.size(), 2u) << kind << ": the samples up to 10 ms, the third stays queued";
    EXPECT_EQ(got[0].t_ns, 5'000'000);
    EXPECT_EQ(got[1].t_ns, 10'000'000);
    const double tol = kind == "highres_imu" ? 1e-6 : 1e-9;
    const double g = kind == "highres_imu" ? 1.0 : 9.80665e-3;
    const Eigen::Vector3d a_frd = kind == "highres_imu" ? Eigen::Vector3d(0.5, -0.25, -9.75) : Eigen::Vector3d(51, -25, -994) * g;
    const Eigen::Vector3d w_frd = kind == "highres_imu" ? Eigen::Vector3d(0.01, 0.02, -0.03) : Eigen::Vector3d(10, 20, -30) * 1e-3;
    EXPECT_TRUE(got[0].accel_mps2.isApprox(Eigen::Vector3d(a_frd.x(), -a_frd.y(), -a_frd.z()), tol)) << got[0].accel_mps2.transpose();
    EXPECT_TRUE(got[0].gyro_rad_s.isApprox(Eigen::Vector3d(w_frd.x(), -w_frd.y(), -w_frd.z()), tol)) << got[0].gyro_rad_s.transpose();
    got.clear();
    EXPECT_FALSE(link.takeImuUpTo(20'000'000, got)) << "no sample reaches 20 ms: the wait runs out";
    EXPECT_EQ(got.size(), 1u) << "but the one at 15 ms is handed over";
    link.stop();
  }
}

TEST(AutopilotLinkParts, TheAutopilotsAttitudeReachesTheGraphAtItsTime) {
  auto cfg = listenConfig();
  cfg.attitude = "autopilot";
  AutopilotLink link(cfg, "test.yaml", true);
  EXPECT_TRUE(link.imuFromAutopilot()) << "the source's IMU is not used with the autopilot's attitude";
  link.start({});
  auto ap = lz::mavlink::openTransport("udpout:127.0.0.1:" + std::to_string(portOf(link)));
  const auto hb = lz::mavlink::frameOf(lz::mavlink::Heartbeat{}, 0, 1, 1);
  ASSERT_TRUE(ap->send(hb.data(), hb.size()));
  lz::mavlink::AttitudeQuaternion m;
  m.time_boot_ms = 40;
  const auto f = lz::mavlink::frameOf(m, 1, 1, 1);
  ASSERT_TRUE(ap->send(f.data(), f.size()));
  std::vector<std::pair<int64_t, Eigen::Quaterniond>> got;
  ASSERT_TRUE(link.takeAttitudeUpTo(40'000'000, got)) << link.summary();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].first, 40'000'000);
  EXPECT_TRUE(got[0].second.isApprox(link.attitudeFromAutopilot(m)));
  link.stop();
}

TEST(AutopilotLinkParts, ASerialDeviceCarriesTheLinkBothWays) {
  // A pseudo-terminal pair stands in for the UART: the link opens the slave as its serial device.
  int master = -1, slave = -1;
  char name[128] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  termios t{};
  ASSERT_EQ(::tcgetattr(master, &t), 0);
  ::cfmakeraw(&t);
  ASSERT_EQ(::tcsetattr(master, TCSANOW, &t), 0);
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  auto cfg = listenConfig();
  cfg.endpoint = std::string("serial:") + name + ":921600";
  cfg.heartbeat_period_ms = 20;
  AutopilotLink link(cfg, "test.yaml", false);
  link.start({});
  EXPECT_NE(link.describe().find("serial"), std::string::npos);
  // The autopilot's heartbeat, split in two writes as a UART delivers it.
  const auto hb = lz::mavlink::frameOf(lz::mavlink::Heartbeat{}, 0, 1, 1);
  ASSERT_EQ(::write(master, hb.data(), 4), 4);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(::write(master, hb.data() + 4, hb.size() - 4), static_cast<ssize_t>(hb.size() - 4));
  EXPECT_TRUE(eventually([&] { return link.lastHeartbeatNs() != 0; })) << link.summary();
  // And ours comes out of the master side.
  lz::mavlink::Parser p;
  int ours = 0;
  const bool heard = eventually([&] {
    uint8_t buf[512];
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n > 0) {
      p.feed(buf, static_cast<size_t>(n), [&](const lz::mavlink::Frame& f) {
        lz::mavlink::Heartbeat h;
        if (lz::mavlink::decode(f, h) && h.type == lz::mavlink::kMavTypeOnboardController && f.compid == 191) ++ours;
      });
    }
    return ours > 0;
  });
  EXPECT_TRUE(heard);
  link.stop();
  ::close(master);
  ::close(slave);
}

/// COMMAND_LONGs read from t within timeout_ms.
std::vector<lz::mavlink::CommandLong> commandsFrom(lz::mavlink::Transport& t, int timeout_ms) {
  lz::mavlink::Parser p;
  std::vector<lz::mavlink::CommandLong> got;
  std::vector<uint8_t> buf(2048);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < end) {
    const size_t n = t.receive(buf.data(), buf.size(), 10);
    p.feed(buf.data(), n, [&](const lz::mavlink::Frame& f) {
      lz::mavlink::CommandLong c;
      if (lz::mavlink::decode(f, c)) got.push_back(c);
    });
  }
  return got;
}

TEST(AutopilotLinkParts, TheHoldCommandIsOwedForAnAbortThatOutlastsTheLinkAndAFinalRefusalIsNotRepeated) {
  // The autopilot listens (udpin); the link sends to it (udpout).
  auto ap = lz::mavlink::openTransport("udpin:127.0.0.1:0");
  const std::string d = ap->describe();
  const int ap_port = std::stoi(d.substr(d.find("local port ") + 11));
  auto cfg = listenConfig();
  cfg.endpoint = "udpout:127.0.0.1:" + std::to_string(ap_port);
  cfg.ack_timeout_ms = 3000;  // waiting for the ACK all through the test: no resend by the handshake
  cfg.max_retries = 0;
  AutopilotLink link(cfg, "test.yaml", false);
  link.start({});
  ASSERT_TRUE(eventually([&] {
    uint8_t b[512];
    return ap->receive(b, sizeof b, 10) > 0;  // the link's first heartbeat: now the peer is known
  }));
  ap->confirmPeer();
  auto record = [](lz::Decision d, const std::string& reason) {
    lz::pipeline::DecisionRecord r;
    r.decision = d;
    r.reason = reason;
    return r;
  };
  link.publish(record(lz::Decision::Abort, AutopilotLink::kReason));  // before the autopilot is heard
  EXPECT_TRUE(commandsFrom(*ap, 100).empty()) << "nobody to hold yet";
  const auto hb = lz::mavlink::frameOf(lz::mavlink::Heartbeat{}, 0, 1, 1);
  ASSERT_TRUE(ap->send(hb.data(), hb.size()));
  ASSERT_TRUE(eventually([&] { return link.lastHeartbeatNs() != 0; }));
  EXPECT_TRUE(commandsFrom(*ap, 100).empty()) << "the link's own ABORT is not a reason to hold";
  // The first real decision is ABORT: still ABORT, so no change, but the hold is owed.
  link.publish(record(lz::Decision::Abort, "stereo: slope 14.0 deg > 10.0 in cell (2,2)"));
  auto cmds = commandsFrom(*ap, 1000);  // a loaded machine's margin; no resend before the 3 s ACK timeout
  ASSERT_EQ(cmds.size(), 1u) << link.summary();
  EXPECT_EQ(cmds[0].command, lz::mavlink::kMavCmdDoPauseContinue);
  // A final refusal (MAV_RESULT_DENIED) is not repeated while ABORT lasts.
  lz::mavlink::CommandAck denied;
  denied.command = lz::mavlink::kMavCmdDoPauseContinue;
  denied.result = 2;
  const auto ack = lz::mavlink::frameOf(denied, 1, 1, 1);
  ASSERT_TRUE(ap->send(ack.data(), ack.size()));
  EXPECT_TRUE(commandsFrom(*ap, 1300).empty()) << link.summary();
  EXPECT_NE(link.summary().find("refused 1"), std::string::npos) << link.summary();
  link.stop();
}

TEST(AutopilotLinkParts, TheGraphFileRefusesCombinationsThatCannotWork) {
  auto error = [](const std::vector<std::string>& sets) -> std::string {
    try {
      lz::pipeline::parseGraphConfig("{}", "test.yaml", sets);
    } catch (const lz::InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error({"mavlink.enabled=true", "mavlink.attitude=autopilot", "mavlink.imu=highres_imu"})
                .find("test.yaml: mavlink.imu: expected source with mavlink.attitude autopilot"),
            std::string::npos);
  EXPECT_NE(error({"mavlink.enabled=true", "mavlink.time_base=timesync", "runtime.deterministic=true"})
                .find("test.yaml: mavlink.time_base: expected autopilot with runtime.deterministic"),
            std::string::npos);
  EXPECT_NE(error({"mavlink.imu=accel"}).find("mavlink.imu: expected one of source | highres_imu | scaled_imu"),
            std::string::npos);
  EXPECT_NE(error({"mavlink.max_retries=1000"}).find("mavlink.max_retries"), std::string::npos);
  EXPECT_EQ(error({"mavlink.enabled=true", "mavlink.attitude=autopilot"}), "");
}

}  // namespace
