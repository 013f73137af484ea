#pragma once
// The MAVLink v2 link to the autopilot (PX4, ArduPilot): the graph file's `mavlink:` section.
//  In:  HEARTBEAT (link health), HIGHRES_IMU or SCALED_IMU (the Madgwick node's samples instead of
//       the source's IMU), ATTITUDE_QUATERNION (the attitude itself, when mavlink.attitude says so),
//       DISTANCE_SENSOR or ALTITUDE (the disparity band's altitude hint), TIMESYNC (autopilot clock
//       to steady_clock) and SYSTEM_TIME (recorded), COMMAND_ACK (the abort command's handshake).
//  Out: HEARTBEAT as an onboard controller, NAMED_VALUE_INT LZ_SAFE with every decision (1 LAND,
//       0 ABORT, -1 UNKNOWN; at most one per decision_period_ms unless it changes), STATUSTEXT when
//       the decision or its reason changes, and on each change to ABORT the configured command
//       (COMMAND_LONG, e.g. MAV_CMD_DO_PAUSE_CONTINUE = hold) with the ACK handshake and bounded retries.
//  Health: no autopilot heartbeat for heartbeat_timeout_ms, or (when the IMU or attitude comes from
//       the autopilot) no sample for imu_timeout_ms, makes the link unhealthy: the runner turns
//       every decision into ABORT "autopilot" until it is healthy again. It starts unhealthy: no
//       LAND before the autopilot is heard.
// Threads: a receive thread, a send thread and (live) a publish thread of its own (never TBB tasks).
// publish() may be called from any thread (the decision sink calls it under its lock): live, it
// leaves the decision in a one-slot mailbox for the publish thread (the newest wins: after a stall
// the autopilot gets the newest decision, never a backlog) and returns; deterministic, it sends at
// once. Nothing here writes to stdout or stderr: events go to Hooks::log, which must not block.
// Health also fails when nothing could be sent for heartbeat_timeout_ms after the autopilot was
// reached (a serial port that stops draining).
#include <Eigen/Geometry>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "lz/core/types.hpp"
#include "lz/mavlink/command_sender.hpp"
#include "lz/mavlink/frame.hpp"
#include "lz/mavlink/messages.hpp"
#include "lz/mavlink/time_sync.hpp"
#include "lz/mavlink/transport.hpp"
#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/latency_monitor.hpp"

namespace lz::pipeline {

struct MavlinkConfig {
  bool enabled = false;                        ///< off: no link at all
  std::string endpoint = "udpin:0.0.0.0:14540";  ///< udpin:HOST:PORT | udpout:HOST:PORT | serial:DEVICE:BAUD
  int system_id = 1;                           ///< ours: the autopilot's system
  int component_id = 191;                      ///< ours: MAV_COMP_ID_ONBOARD_COMPUTER
  int target_system = 1;                       ///< the autopilot's system id
  int target_component = 1;                    ///< the autopilot's component id (MAV_COMP_ID_AUTOPILOT1)
  std::string imu = "source";                  ///< source | highres_imu | scaled_imu: the Madgwick node's samples
  std::string attitude = "madgwick";           ///< madgwick | autopilot (ATTITUDE_QUATERNION, skipping Madgwick)
  std::string altitude_hint = "none";          ///< none | distance_sensor | altitude (bottom_clearance)
  std::string time_base = "autopilot";         ///< autopilot: frames carry its clock; timesync: map it to steady_clock
  double imu_roll_deg = 0;                     ///< autopilot body axes to the graph's IMU axes: roll (x) ...
  double imu_pitch_deg = 0;                    ///< ... then pitch (y) ...
  double imu_yaw_deg = 0;                      ///< ... then yaw (z). The IMU axes are cam0's: a camera looking
                                               ///< down, image top to the nose, is yaw -90 from FRD
  double heartbeat_timeout_ms = 1500;          ///< autopilot heartbeat older than this: ABORT autopilot
  double imu_timeout_ms = 100;                 ///< autopilot IMU/attitude older than this: ABORT autopilot
  double altitude_max_age_ms = 500;            ///< an older altitude hint is not used
  double heartbeat_period_ms = 1000;           ///< our HEARTBEAT
  double timesync_period_ms = 1000;            ///< time_base timesync: TIMESYNC request period
  double timesync_max_rtt_ms = 10;             ///< TIMESYNC replies slower than this are not used
  double statustext_period_ms = 1000;          ///< STATUSTEXT for a new reason, same decision: at most this often
  double decision_period_ms = 0;               ///< LZ_SAFE at most this often, changes at once (0 = every decision)
  int abort_command = 193;                     ///< COMMAND_LONG id sent on ABORT (193 = MAV_CMD_DO_PAUSE_CONTINUE; 0 = none)
  double abort_param1 = 0;                     ///< its param1 (DO_PAUSE_CONTINUE: 0 = hold)
  double abort_param2 = 0;                     ///< its param2
  double ack_timeout_ms = 250;                 ///< resend the command after this long without COMMAND_ACK
  int max_retries = 3;                         ///< resends before the command counts as failed
  double sync_wait_ms = 5000;                  ///< deterministic mode: how long a frame waits for the autopilot's IMU
};

class AutopilotLink {
 public:
  struct Hooks {
    std::function<void(const ImuSample&)> imu;  ///< live mode: each sample, on the receive thread
    std::function<void(int64_t t_ns, const Eigen::Quaterniond& q_world_imu)> attitude;  ///< mavlink.attitude autopilot
    std::function<void(const std::string& why)> health;  ///< on every change: "" = healthy, else why not
    std::function<void(const std::string&)> log;         ///< events worth a line (may be empty)
  };

  /// Opens the endpoint. Throws lz::InputError(file, "mavlink.endpoint", why).
  AutopilotLink(const MavlinkConfig& cfg, const std::string& file, bool deterministic);
  ~AutopilotLink();
  AutopilotLink(const AutopilotLink&) = delete;
  AutopilotLink& operator=(const AutopilotLink&) = delete;

  /// Starts the threads; the first HEARTBEAT goes out at once.
  void start(Hooks hooks);
  void stop();

  /// A decision for the autopilot. Any thread; never blocks on the link.
  void publish(const DecisionRecord& r);
  /// Fault injection (faults.serial_stall_ms): from steady time from_ns, for for_ns, every send is
  /// refused as by a port that stopped draining. Before start().
  void injectSendStall(int64_t from_ns, int64_t for_ns) {
    stall_from_ns_ = from_ns;
    stall_to_ns_ = from_ns + for_ns;
  }
  /// Live: capture -> the decision's LZ_SAFE handed to the transport (ms), and the decisions the
  /// mailbox replaced before they were sent.
  LatencySeries::Summary publishLatency() const { return pub_latency_.summary(); }
  uint64_t publishReplaced() const { return pub_replaced_.load(); }

  /// True when the source's own IMU samples are not used (they come from the autopilot).
  bool imuFromAutopilot() const { return imu_msgid_ != kNoMessage || autopilot_attitude_; }
  /// time_base timesync: frames are looked up at their steady_clock capture time.
  bool steadyTimeBase() const { return timesync_; }

  /// Deterministic mode: waits (at most sync_wait_ms) until a heartbeat has come and an autopilot
  /// IMU sample at or after t_ns is in, then moves the samples up to t_ns into out, in order.
  /// False = the wait ran out (out holds what came).
  bool takeImuUpTo(int64_t t_ns, std::vector<ImuSample>& out);
  /// Deterministic mode: the attitudes up to t_ns (mavlink.attitude autopilot), same waiting.
  bool takeAttitudeUpTo(int64_t t_ns, std::vector<std::pair<int64_t, Eigen::Quaterniond>>& out);

  /// "" when healthy, else why not (e.g. "autopilot heartbeat lost 1.6 s").
  std::string health() const;
  /// The latest altitude hint (m above ground) if fresher than altitude_max_age_ms, else NaN. Live:
  /// its age by the wall clock. Deterministic: by its own (mapped) time against the frame's t_sensor_ns.
  double altitudeHintM(int64_t t_sensor_ns) const;
  /// Frames the parser delivered so far (any thread).
  uint64_t framesReceived() const;
  /// steady_clock of the last autopilot heartbeat (0 = none yet).
  int64_t lastHeartbeatNs() const { return last_hb_ns_.load(); }
  std::string describe() const;
  /// Counters, one line: rx per message, parser rejects, tx, command handshake, time sync.
  std::string summary() const;
  /// The rotation from the autopilot's body axes to the graph's IMU axes.
  const Eigen::Matrix3d& R_imu_autopilot() const { return R_imu_ap_; }
  /// ATTITUDE_QUATERNION (body FRD in NED) to the attitude of the IMU in the z-up world.
  Eigen::Quaterniond attitudeFromAutopilot(const mavlink::AttitudeQuaternion& m) const;

  static constexpr const char* kReason = "autopilot";

 private:
  void rxLoop();
  void txLoop();
  void pubLoop();
  void publishNow(const DecisionRecord& r);
  std::string publishLine() const;  // the publish output's line of summary() ("" deterministic)
  void handle(const mavlink::Frame& f);
  template <class M>
  void sendMessage(const M& m);
  int64_t mapTimeNs(int64_t autopilot_ns) const;  // INT64_MIN = not mappable yet
  void pushImu(const ImuSample& s);
  std::string healthAt(int64_t now_ns) const;
  void sendHoldCommand(int64_t now_ns);   // takes tx_mu_ (publish() calls it holding pub_mu_: that order)
  void rearmHoldCommand(int64_t now_ns);  // send thread
  void recordAltitude(double m, int64_t t_ns, int64_t rx_ns);
  static constexpr int64_t kHoldRearmNs = 1'000'000'000;
  // Deterministic mode: waits for newest_t >= t_ns (and a heartbeat), then moves q's items up to t_ns.
  template <class T, class TimeOf>
  bool takeUpTo(std::deque<T>& q, const int64_t& newest_t, int64_t t_ns, std::vector<T>& out, TimeOf time_of);

  const MavlinkConfig cfg_;
  const bool det_;
  // The config's choices, resolved once (the receive thread checks them for every frame).
  static constexpr uint32_t kNoMessage = 0xFFFFFFFF;
  const bool timesync_;             // time_base timesync
  const bool autopilot_attitude_;   // attitude autopilot
  const uint32_t imu_msgid_;        // HIGHRES_IMU or SCALED_IMU feeds Madgwick; kNoMessage = the source's IMU
  const uint32_t altitude_msgid_;   // DISTANCE_SENSOR or ALTITUDE gives the hint; kNoMessage = none
  Eigen::Matrix3d R_imu_ap_ = Eigen::Matrix3d::Identity();
  std::unique_ptr<mavlink::Transport> transport_;
  Hooks hooks_;
  const int64_t t0_ns_;
  std::atomic<bool> stop_{false};
  std::thread rx_, tx_, pub_;
  // The publish mailbox (live): the newest decision not yet sent.
  std::mutex box_mu_;
  std::condition_variable box_cv_;
  DecisionRecord box_;
  bool box_full_ = false;
  std::atomic<uint64_t> pub_replaced_{0};
  LatencySeries pub_latency_;
  int64_t stall_from_ns_ = 0, stall_to_ns_ = 0;  // injectSendStall (0, 0 = none)
  std::atomic<int64_t> last_tx_ok_ns_{0};        // the last send the transport took
  std::atomic<int64_t> tx_fail_since_ns_{0};     // first refused send since then (0 = none)

  // Lock order: pub_mu_ before tx_mu_; mu_ alone. No hook is called with any of them held.
  mutable std::mutex tx_mu_;  // the sequence number, the command sender and the tx counters
  uint8_t tx_seq_ = 0;
  mavlink::CommandSender commands_;
  uint64_t tx_frames_ = 0, tx_failed_ = 0;
  int64_t hold_started_ns_ = 0;  // the hold command's last start

  mutable std::mutex mu_;  // everything below
  std::condition_variable cv_;
  mavlink::Parser parser_;
  mavlink::TimeSync sync_;
  std::deque<ImuSample> imu_q_;  // deterministic mode
  std::deque<std::pair<int64_t, Eigen::Quaterniond>> att_q_;
  int64_t newest_imu_t_ = INT64_MIN, newest_att_t_ = INT64_MIN;
  uint64_t rx_heartbeat_ = 0, rx_imu_ = 0, rx_attitude_ = 0, rx_altitude_ = 0, rx_timesync_ = 0, rx_ack_ = 0,
           rx_system_time_ = 0, rx_other_ = 0, rx_foreign_ = 0, imu_unmapped_ = 0, imu_queue_drops_ = 0;
  double altitude_m_ = std::numeric_limits<double>::quiet_NaN();
  int64_t altitude_rx_ns_ = 0;
  std::deque<std::pair<int64_t, double>> altitude_q_;  // deterministic: (own time mapped like the IMU's, m)
  int64_t last_sample_rx_ns_ = 0;  // steady_clock of the last IMU or attitude message
  std::atomic<int64_t> last_hb_ns_{0};
  mavlink::SystemTime system_time_;
  mutable std::mutex pub_mu_;  // publish() state
  int last_value_ = 2;  // not a decision
  std::string last_text_;
  int64_t last_value_ns_ = 0;
  Decision last_text_decision_ = Decision::Unknown;
  bool last_abort_is_link_ = false;  // the last decision was ABORT "autopilot" (the link's own)
  int64_t last_text_ns_ = 0;
  uint64_t tx_decisions_ = 0, tx_statustext_ = 0;
  std::string health_;  // the last one reported to hooks_.health (send thread only)
};

}  // namespace lz::pipeline
