#include "lz/pipeline/autopilot_link.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"

namespace lz::pipeline {
namespace {
constexpr double kDegToRad = M_PI / 180.0;
constexpr double kMilliG = 9.80665e-3;           // m/s^2 per mG
constexpr size_t kQueueCap = 200000;              // deterministic queues: 1000 s of 200 Hz IMU
constexpr uint8_t kSensorRotationDown = 25;       // MAV_SENSOR_ROTATION_PITCH_270
constexpr int kTxPeriodMs = 5;                    // send thread: heartbeat, retries and health this often

int valueOf(Decision d) {
  switch (d) {
    case Decision::Land: return 1;
    case Decision::Abort: return 0;
    case Decision::Unknown: return -1;
  }
  return -1;
}
}  // namespace

AutopilotLink::AutopilotLink(const MavlinkConfig& cfg, const std::string& file, bool deterministic)
    : cfg_(cfg), det_(deterministic), timesync_(cfg.time_base == "timesync"),
      autopilot_attitude_(cfg.attitude == "autopilot"),
      imu_msgid_(cfg.imu == "highres_imu" ? mavlink::HighresImu::kId
                 : cfg.imu == "scaled_imu" ? mavlink::ScaledImu::kId
                                           : kNoMessage),
      altitude_msgid_(cfg.altitude_hint == "distance_sensor" ? mavlink::DistanceSensor::kId
                      : cfg.altitude_hint == "altitude"      ? mavlink::Altitude::kId
                                                             : kNoMessage),
      t0_ns_(steadyNowNs()),
      commands_(mavlink::CommandSenderConfig{static_cast<int64_t>(cfg.ack_timeout_ms * 1e6), cfg.max_retries}),
      sync_(mavlink::TimeSyncConfig{static_cast<int64_t>(cfg.timesync_max_rtt_ms * 1e6)}) {
  R_imu_ap_ = (Eigen::AngleAxisd(cfg.imu_yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(cfg.imu_pitch_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(cfg.imu_roll_deg * kDegToRad, Eigen::Vector3d::UnitX()))
                  .toRotationMatrix();
  try {
    transport_ = mavlink::openTransport(cfg.endpoint);
  } catch (const std::exception& e) {
    throw InputError(file.empty() ? std::string("(defaults)") : file, "mavlink.endpoint", e.what());
  }
}

AutopilotLink::~AutopilotLink() { stop(); }

void AutopilotLink::start(Hooks hooks) {
  hooks_ = std::move(hooks);
  stop_.store(false);
  rx_ = std::thread([this] { rxLoop(); });
  tx_ = std::thread([this] { txLoop(); });
  if (!det_) pub_ = std::thread([this] { pubLoop(); });
}

void AutopilotLink::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);  // a waiter in takeUpTo sees it, never misses the wake-up
    stop_.store(true);
  }
  cv_.notify_all();
  {
    std::lock_guard<std::mutex> lock(box_mu_);  // the publish thread sees it, never misses the wake-up
  }
  box_cv_.notify_all();
  if (pub_.joinable()) pub_.join();
  if (rx_.joinable()) rx_.join();
  if (tx_.joinable()) tx_.join();
}

void AutopilotLink::pubLoop() {
  std::unique_lock<std::mutex> lock(box_mu_);
  for (;;) {
    box_cv_.wait(lock, [&] { return box_full_ || stop_.load(); });
    if (!box_full_) return;  // stopped, nothing left to send
    const DecisionRecord r = box_;
    box_full_ = false;
    lock.unlock();
    publishNow(r);
    pub_latency_.add(nsToMs(steadyNowNs() - (r.seq >= 0 ? r.t_ns : r.emit_ns)));
    lock.lock();
  }
}

template <class M>
void AutopilotLink::sendMessage(const M& m) {
  std::lock_guard<std::mutex> lock(tx_mu_);
  const auto bytes = mavlink::frameOf(m, tx_seq_++, static_cast<uint8_t>(cfg_.system_id), static_cast<uint8_t>(cfg_.component_id));
  const int64_t now = steadyNowNs();
  const bool stalled = stall_to_ns_ > stall_from_ns_ && now >= stall_from_ns_ && now < stall_to_ns_;
  if (!stalled && transport_->send(bytes.data(), bytes.size())) {
    ++tx_frames_;
    last_tx_ok_ns_.store(now);
    tx_fail_since_ns_.store(0);
  } else {
    ++tx_failed_;
    // Only once the autopilot was reached: udpin refuses every send until its first datagram.
    if (last_tx_ok_ns_.load() != 0 && tx_fail_since_ns_.load() == 0) tx_fail_since_ns_.store(now);
  }
}

int64_t AutopilotLink::mapTimeNs(int64_t autopilot_ns) const {
  if (!timesync_) return autopilot_ns;
  return sync_.valid() ? sync_.toLocalNs(autopilot_ns) : std::numeric_limits<int64_t>::min();
}

void AutopilotLink::pushImu(const ImuSample& s) {
  // Called with mu_ held (deterministic queue only).
  if (imu_q_.size() >= kQueueCap) {
    imu_q_.pop_front();
    ++imu_queue_drops_;
  }
  imu_q_.push_back(s);
}

void AutopilotLink::handle(const mavlink::Frame& f) {
  const int64_t now = steadyNowNs();
  // The autopilot's system and component; a rangefinder or altimeter may be another component of it.
  const bool altitude_msg = f.msgid == mavlink::DistanceSensor::kId || f.msgid == mavlink::Altitude::kId;
  const bool from_autopilot = f.sysid == cfg_.target_system && (altitude_msg || f.compid == cfg_.target_component);
  std::string log_line;
  ImuSample sample;
  bool have_sample = false;
  std::optional<std::pair<int64_t, Eigen::Quaterniond>> att;
  {
    std::unique_lock<std::mutex> lock(mu_);
    if (!from_autopilot) {
      ++rx_foreign_;
      return;
    }
    switch (f.msgid) {
      case mavlink::Heartbeat::kId:
        ++rx_heartbeat_;
        last_hb_ns_.store(now);
        break;
      case mavlink::HighresImu::kId:
      case mavlink::ScaledImu::kId: {
        Eigen::Vector3d a, w;
        int64_t t_ap = 0;
        if (f.msgid == mavlink::HighresImu::kId) {
          mavlink::HighresImu m;
          mavlink::decode(f, m);
          if (imu_msgid_ != mavlink::HighresImu::kId) {
            ++rx_other_;
            break;
          }
          a = {m.xacc, m.yacc, m.zacc};
          w = {m.xgyro, m.ygyro, m.zgyro};
          t_ap = static_cast<int64_t>(m.time_usec) * 1000;
        } else {
          mavlink::ScaledImu m;
          mavlink::decode(f, m);
          if (imu_msgid_ != mavlink::ScaledImu::kId) {
            ++rx_other_;
            break;
          }
          a = Eigen::Vector3d(m.xacc, m.yacc, m.zacc) * kMilliG;
          w = Eigen::Vector3d(m.xgyro, m.ygyro, m.zgyro) * 1e-3;
          t_ap = static_cast<int64_t>(m.time_boot_ms) * 1'000'000;
        }
        ++rx_imu_;
        last_sample_rx_ns_ = now;
        const int64_t t = mapTimeNs(t_ap);
        if (t == std::numeric_limits<int64_t>::min()) {
          ++imu_unmapped_;
          break;
        }
        sample.t_ns = t;
        sample.accel_mps2 = R_imu_ap_ * a;
        sample.gyro_rad_s = R_imu_ap_ * w;
        newest_imu_t_ = std::max(newest_imu_t_, t);
        if (det_) {
          pushImu(sample);
        } else {
          have_sample = true;
        }
        break;
      }
      case mavlink::AttitudeQuaternion::kId: {
        mavlink::AttitudeQuaternion m;
        mavlink::decode(f, m);
        ++rx_attitude_;
        if (!autopilot_attitude_) break;
        last_sample_rx_ns_ = now;
        const int64_t t = mapTimeNs(static_cast<int64_t>(m.time_boot_ms) * 1'000'000);
        if (t == std::numeric_limits<int64_t>::min()) {
          ++imu_unmapped_;
          break;
        }
        const Eigen::Quaterniond q = attitudeFromAutopilot(m);
        newest_att_t_ = std::max(newest_att_t_, t);
        if (det_) {
          if (att_q_.size() >= kQueueCap) att_q_.pop_front();
          att_q_.emplace_back(t, q);
        } else {
          att = std::make_pair(t, q);
        }
        break;
      }
      case mavlink::DistanceSensor::kId: {
        mavlink::DistanceSensor m;
        mavlink::decode(f, m);
        ++rx_altitude_;
        if (altitude_msgid_ == mavlink::DistanceSensor::kId && m.orientation == kSensorRotationDown &&
            m.current_distance >= m.min_distance && m.current_distance <= m.max_distance && m.current_distance > 0) {
          recordAltitude(0.01 * m.current_distance, mapTimeNs(static_cast<int64_t>(m.time_boot_ms) * 1'000'000), now);
        }
        break;
      }
      case mavlink::Altitude::kId: {
        mavlink::Altitude m;
        mavlink::decode(f, m);
        ++rx_altitude_;
        if (altitude_msgid_ == mavlink::Altitude::kId && std::isfinite(m.bottom_clearance) && m.bottom_clearance > 0) {
          recordAltitude(m.bottom_clearance, mapTimeNs(static_cast<int64_t>(m.time_usec) * 1000), now);
        }
        break;
      }
      case mavlink::Timesync::kId: {
        mavlink::Timesync m;
        mavlink::decode(f, m);
        ++rx_timesync_;
        // Addressed to someone else (a ground station's sync): not ours to answer or use.
        const bool for_us = (m.target_system == 0 || m.target_system == cfg_.system_id) &&
                            (m.target_component == 0 || m.target_component == cfg_.component_id);
        if (!for_us) {
          ++rx_foreign_;
        } else if (m.tc1 == 0) {
          // The autopilot asks for our clock (PX4 does, to sync with the companion): answer it.
          mavlink::Timesync a = mavlink::TimeSync::answer(m, now);
          a.target_system = f.sysid;
          a.target_component = f.compid;
          lock.unlock();
          sendMessage(a);
          lock.lock();
        } else {
          sync_.onReply(m, now);
        }
        break;
      }
      case mavlink::SystemTime::kId:
        mavlink::decode(f, system_time_);
        ++rx_system_time_;
        break;
      case mavlink::CommandAck::kId: {
        mavlink::CommandAck m;
        mavlink::decode(f, m);
        ++rx_ack_;
        lock.unlock();
        bool answered = false;
        uint8_t result = 0;
        {
          std::lock_guard<std::mutex> tl(tx_mu_);
          answered = commands_.onAck(m, f.sysid, f.compid, static_cast<uint8_t>(cfg_.system_id),
                                     static_cast<uint8_t>(cfg_.component_id), now);
          result = commands_.lastResult();
        }
        lock.lock();
        if (answered && result != mavlink::kMavResultInProgress) {
          log_line = fmt::format("mavlink: command {} answered: MAV_RESULT {}", m.command, result);
        }
        break;
      }
      default:
        ++rx_other_;
        break;
    }
  }
  cv_.notify_all();
  if (!log_line.empty() && hooks_.log) hooks_.log(log_line);
  if (have_sample && hooks_.imu) hooks_.imu(sample);
  if (att && hooks_.attitude) hooks_.attitude(att->first, att->second);
}

void AutopilotLink::rxLoop() {
  std::vector<uint8_t> buf(65536);
  std::string last_error;
  while (!stop_.load()) {
    size_t n = 0;
    try {
      n = transport_->receive(buf.data(), buf.size(), 50);
      last_error.clear();
    } catch (const std::exception& e) {
      // A serial device that is gone: health says so (no heartbeat); the transport reopens it.
      if (e.what() != last_error && hooks_.log) hooks_.log(std::string("mavlink: ") + e.what());
      last_error = e.what();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    if (n == 0) continue;
    std::vector<mavlink::Frame> frames;
    {
      std::lock_guard<std::mutex> lock(mu_);
      parser_.feed(buf.data(), n, [&](const mavlink::Frame& f) { frames.push_back(f); });
    }
    bool autopilot_spoke = false;
    for (const auto& f : frames) autopilot_spoke |= f.sysid == cfg_.target_system && f.compid == cfg_.target_component;
    if (autopilot_spoke) transport_->confirmPeer();  // udpin: answer this sender from now on
    for (const auto& f : frames) handle(f);
  }
}

std::string AutopilotLink::healthAt(int64_t now) const {
  // Called with mu_ held.
  const int64_t hb = last_hb_ns_.load();
  if (hb == 0) return "no autopilot heartbeat yet";
  const double hb_age_ms = nsToMs(now - hb);
  if (hb_age_ms > cfg_.heartbeat_timeout_ms) return fmt::format("autopilot heartbeat lost ({:.0f} ms)", hb_age_ms);
  const int64_t fail_since = tx_fail_since_ns_.load();
  if (fail_since != 0 && nsToMs(now - fail_since) > cfg_.heartbeat_timeout_ms) {
    return fmt::format("nothing sent for {:.0f} ms (the link does not drain)", nsToMs(now - fail_since));
  }
  if (timesync_ && !sync_.valid()) return "no time sync with the autopilot yet";
  // Deterministic mode judges the IMU by its data (takeImuUpTo), not by the wall clock.
  if (imuFromAutopilot() && !det_) {
    if (last_sample_rx_ns_ == 0) return "no autopilot IMU yet";
    const double age_ms = nsToMs(now - last_sample_rx_ns_);
    if (age_ms > cfg_.imu_timeout_ms) return fmt::format("autopilot IMU lost ({:.0f} ms)", age_ms);
  }
  return "";
}

std::string AutopilotLink::health() const {
  std::lock_guard<std::mutex> lock(mu_);
  return healthAt(steadyNowNs());
}

void AutopilotLink::recordAltitude(double m, int64_t t_ns, int64_t rx_ns) {
  // Called with mu_ held.
  altitude_m_ = m;
  altitude_rx_ns_ = rx_ns;
  if (det_ && t_ns != std::numeric_limits<int64_t>::min()) {
    if (altitude_q_.size() >= 4096) altitude_q_.pop_front();
    altitude_q_.emplace_back(t_ns, m);
  }
}

double AutopilotLink::altitudeHintM(int64_t t_sensor_ns) const {
  std::lock_guard<std::mutex> lock(mu_);
  const double none = std::numeric_limits<double>::quiet_NaN();
  if (det_) {
    // By the readings' own times: the newest one at or before the frame, if recent enough. (A
    // reading still on its way when the frame is processed is not waited for.)
    for (auto it = altitude_q_.rbegin(); it != altitude_q_.rend(); ++it) {
      if (it->first <= t_sensor_ns) return nsToMs(t_sensor_ns - it->first) > cfg_.altitude_max_age_ms ? none : it->second;
    }
    return none;
  }
  if (!std::isfinite(altitude_m_) || nsToMs(steadyNowNs() - altitude_rx_ns_) > cfg_.altitude_max_age_ms) return none;
  return altitude_m_;
}

void AutopilotLink::txLoop() {
  int64_t next_hb = 0, next_sync = 0;
  bool first_health = true;
  while (!stop_.load()) {
    const int64_t now = steadyNowNs();
    std::string h;
    {
      std::lock_guard<std::mutex> lock(mu_);
      h = healthAt(now);
    }
    if (now >= next_hb) {
      mavlink::Heartbeat hb;
      hb.type = mavlink::kMavTypeOnboardController;
      hb.autopilot = mavlink::kMavAutopilotInvalid;
      hb.system_status = h.empty() ? mavlink::kMavStateActive : mavlink::kMavStateCritical;
      sendMessage(hb);
      next_hb = now + static_cast<int64_t>(cfg_.heartbeat_period_ms * 1e6);
    }
    if (timesync_ && now >= next_sync) {
      mavlink::Timesync req = mavlink::TimeSync::request(now);
      req.target_system = static_cast<uint8_t>(cfg_.target_system);
      req.target_component = static_cast<uint8_t>(cfg_.target_component);
      sendMessage(req);
      next_sync = now + static_cast<int64_t>(cfg_.timesync_period_ms * 1e6);
    }
    std::optional<mavlink::CommandLong> resend;
    mavlink::CommandSender::State st_before, st_after;
    {
      std::lock_guard<std::mutex> lock(tx_mu_);
      st_before = commands_.state();
      resend = commands_.poll(now);
      st_after = commands_.state();
    }
    if (resend) sendMessage(*resend);
    rearmHoldCommand(now);
    if (st_before == mavlink::CommandSender::State::Waiting && st_after == mavlink::CommandSender::State::Failed &&
        hooks_.log) {
      hooks_.log(fmt::format("mavlink: abort command {} not completed ({} retries, or IN_PROGRESS without a final ACK)",
                             cfg_.abort_command, cfg_.max_retries));
    }
    if (first_health || h != health_) {
      // Only the kind of problem counts as a change (the age in it grows every tick).
      const auto kind = [](const std::string& s) { return s.substr(0, s.find(" (")); };
      if (first_health || kind(h) != kind(health_)) {
        if (hooks_.health) hooks_.health(h);
        if (hooks_.log) hooks_.log(h.empty() ? std::string("mavlink: autopilot link healthy") : "mavlink: " + h);
      }
      health_ = h;
      first_health = false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kTxPeriodMs));
  }
}

void AutopilotLink::publish(const DecisionRecord& r) {
  if (det_ || !pub_.joinable()) {
    publishNow(r);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(box_mu_);
    if (box_full_) pub_replaced_.fetch_add(1);
    box_ = r;
    box_full_ = true;
  }
  box_cv_.notify_one();
}

void AutopilotLink::publishNow(const DecisionRecord& r) {
  const int64_t now = steadyNowNs();
  std::lock_guard<std::mutex> lock(pub_mu_);
  const int value = valueOf(r.decision);
  const bool changed = value != last_value_;
  const bool due = cfg_.decision_period_ms <= 0 || now - last_value_ns_ >= static_cast<int64_t>(cfg_.decision_period_ms * 1e6);
  if (changed || due) {
    mavlink::NamedValueInt m;
    m.time_boot_ms = static_cast<uint32_t>((now - t0_ns_) / 1'000'000);
    m.value = value;
    m.name = "LZ_SAFE";
    sendMessage(m);
    ++tx_decisions_;
    last_value_ns_ = now;
  }
  // A new decision at once; a new reason for the same decision (the figures in it change every
  // frame) at most every statustext_period_ms, so that a telemetry radio is not flooded.
  const std::string text = fmt::format("LZ {}: {}", toString(r.decision), r.reason);
  const bool text_due = r.decision != last_text_decision_ || last_text_.empty() ||
                        now - last_text_ns_ >= static_cast<int64_t>(cfg_.statustext_period_ms * 1e6);
  if (text != last_text_ && text_due) {
    mavlink::StatusText st;
    st.severity = r.decision == Decision::Abort ? mavlink::kSeverityWarning
                  : r.decision == Decision::Land ? mavlink::kSeverityInfo
                                                 : mavlink::kSeverityNotice;
    st.text = text.substr(0, 50);
    sendMessage(st);
    ++tx_statustext_;
    last_text_ = text;
    last_text_decision_ = r.decision;
    last_text_ns_ = now;
  }
  // The hold command goes to an autopilot that has been heard: before its first heartbeat nobody
  // listens, and nothing is landing yet.
  if (changed && r.decision == Decision::Abort && cfg_.abort_command > 0 && last_hb_ns_.load() != 0) sendHoldCommand(now);
  last_value_ = value;
  last_abort_is_link_ = r.decision == Decision::Abort && r.reason == kReason;
}

void AutopilotLink::sendHoldCommand(int64_t now) {
  mavlink::CommandLong c;
  c.command = static_cast<uint16_t>(cfg_.abort_command);
  c.param[0] = static_cast<float>(cfg_.abort_param1);
  c.param[1] = static_cast<float>(cfg_.abort_param2);
  c.target_system = static_cast<uint8_t>(cfg_.target_system);
  c.target_component = static_cast<uint8_t>(cfg_.target_component);
  mavlink::CommandLong first;
  {
    std::lock_guard<std::mutex> tl(tx_mu_);
    first = commands_.start(c, now);
    hold_started_ns_ = now;
  }
  sendMessage(first);
}

void AutopilotLink::rearmHoldCommand(int64_t now) {
  // While ABORT lasts, the hold command is (re)sent every kHoldRearmNs when it is owed: never sent
  // (ABORT began before the autopilot was heard), not acknowledged, or TEMPORARILY_REJECTED. A
  // final refusal (DENIED, UNSUPPORTED, FAILED) is not repeated. pub_mu_ is held throughout, so a
  // LAND published meanwhile cannot be followed by a stale hold.
  if (cfg_.abort_command <= 0 || last_hb_ns_.load() == 0) return;
  std::lock_guard<std::mutex> pl(pub_mu_);
  // Not for the link's own ABORT: while it lasts nobody hears, and it ends when the autopilot is back.
  if (last_value_ != 0 || last_abort_is_link_) return;
  bool due;
  {
    std::lock_guard<std::mutex> tl(tx_mu_);
    using St = mavlink::CommandSender::State;
    const auto st = commands_.state();
    const bool owed = st == St::Idle || st == St::Failed ||
                      (st == St::Refused && commands_.lastResult() == mavlink::kMavResultTemporarilyRejected);
    due = owed && (st == St::Idle || now - hold_started_ns_ >= kHoldRearmNs);
  }
  if (due) sendHoldCommand(now);
}

template <class T, class TimeOf>
bool AutopilotLink::takeUpTo(std::deque<T>& q, const int64_t& newest_t, int64_t t_ns, std::vector<T>& out, TimeOf time_of) {
  std::unique_lock<std::mutex> lock(mu_);
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<int64_t>(cfg_.sync_wait_ms * 1000));
  const bool ok = cv_.wait_until(lock, until, [&] { return stop_.load() || (last_hb_ns_.load() != 0 && newest_t >= t_ns); });
  while (!q.empty() && time_of(q.front()) <= t_ns) {
    out.push_back(q.front());
    q.pop_front();
  }
  return ok && !stop_.load();
}

bool AutopilotLink::takeImuUpTo(int64_t t_ns, std::vector<ImuSample>& out) {
  return takeUpTo(imu_q_, newest_imu_t_, t_ns, out, [](const ImuSample& s) { return s.t_ns; });
}

bool AutopilotLink::takeAttitudeUpTo(int64_t t_ns, std::vector<std::pair<int64_t, Eigen::Quaterniond>>& out) {
  return takeUpTo(att_q_, newest_att_t_, t_ns, out, [](const std::pair<int64_t, Eigen::Quaterniond>& a) { return a.first; });
}

Eigen::Quaterniond AutopilotLink::attitudeFromAutopilot(const mavlink::AttitudeQuaternion& m) const {
  // q: body FRD -> NED. Our world is z-up (ENU: x east, y north, z up); the graph's IMU axes are
  // R_imu_autopilot * FRD. q_world_imu = R_enu_ned * q_ned_frd * R_frd_imu.
  Eigen::Matrix3d R_enu_ned;
  R_enu_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Eigen::Quaterniond q_ned_frd(m.q1, m.q2, m.q3, m.q4);
  const Eigen::Matrix3d R = R_enu_ned * q_ned_frd.normalized().toRotationMatrix() * R_imu_ap_.transpose();
  return Eigen::Quaterniond(R).normalized();
}

uint64_t AutopilotLink::framesReceived() const {
  std::lock_guard<std::mutex> lock(mu_);
  return parser_.stats().frames;
}

std::string AutopilotLink::describe() const { return transport_->describe(); }

std::string AutopilotLink::summary() const {
  uint64_t txf, txe;
  mavlink::CommandSender::Stats cs;
  uint64_t decisions, texts;
  {
    std::lock_guard<std::mutex> pl(pub_mu_);
    decisions = tx_decisions_;
    texts = tx_statustext_;
  }
  {
    std::lock_guard<std::mutex> tl(tx_mu_);
    txf = tx_frames_;
    txe = tx_failed_;
    cs = commands_.stats();
  }
  std::lock_guard<std::mutex> lock(mu_);
  const auto& ps = parser_.stats();
  return fmt::format(
      "mavlink: {} | rx {} frames: heartbeat {}, imu {}, attitude {}, altitude {}, timesync {}, system_time {}, ack {}, "
      "other {}, other systems {}; rejected: garbage {} B, bad crc {}, unknown id {}, bad length {}; imu unmapped {}, "
      "queue drops {} | tx {} frames ({} failed), LZ_SAFE {}, STATUSTEXT {} | abort commands {}, sent {}, retries {}, "
      "accepted {}, refused {}, failed {}, last ack {:.1f} ms | time sync {} (offset {:.3f} ms, rtt {:.2f} ms)\n",
      transport_->describe(), ps.frames, rx_heartbeat_, rx_imu_, rx_attitude_, rx_altitude_, rx_timesync_, rx_system_time_,
      rx_ack_, rx_other_, rx_foreign_, ps.garbage_bytes, ps.bad_crc, ps.unknown_id, ps.bad_length, imu_unmapped_,
      imu_queue_drops_, txf, txe, decisions, texts, cs.commands, cs.sent, cs.retries, cs.accepted, cs.refused,
      cs.failed, cs.last_ack_ms, sync_.valid() ? "valid" : "none", 1e-6 * static_cast<double>(sync_.offsetNs()),
      sync_.lastRttMs()) + publishLine();
}

std::string AutopilotLink::publishLine() const {
  if (det_) return "";
  const auto l = pub_latency_.summary();
  return fmt::format("output mavlink: {} decisions sent, {} replaced by a newer one before sending; capture -> out p50 "
                     "{:.2f} ms, p99 {:.2f}, max {:.2f}\n",
                     l.count, pub_replaced_.load(), l.p50_ms, l.p99_ms, l.max_ms);
}

}  // namespace lz::pipeline
