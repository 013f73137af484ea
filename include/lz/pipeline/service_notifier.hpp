#pragma once
// systemd's service protocol for the onboard service (packaging/lz-pipeline.service, Type=notify):
// READY=1 once the graph is built, WATCHDOG=1 only while decisions flow, STOPPING=1 at the end.
// A pipeline whose stages hang still emits ABORT "deadline" on time, but those are the watchdog's,
// not decisions: the pings stop, and systemd (WatchdogSec=) kills and restarts the service.
//
// Without NOTIFY_SOCKET in the environment (not started by systemd) every call does nothing. The
// watchdog period comes from systemd (WATCHDOG_USEC, sd_watchdog_enabled); without one no pings are
// sent. Messages go through libsystemd's sd_notify (a datagram to NOTIFY_SOCKET).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace lz::pipeline {

class ServiceNotifier {
 public:
  /// fresh_within_ns: a ping goes out only when a frame was decided (decided()) within this long;
  /// the pipeline passes its decision deadline, so the pings stop within two deadlines of a stall
  /// (the check runs every fresh_within/2, or half systemd's watchdog period if that is shorter).
  explicit ServiceNotifier(int64_t fresh_within_ns);
  /// Stops the ping thread (sends nothing more).
  ~ServiceNotifier();
  ServiceNotifier(const ServiceNotifier&) = delete;
  ServiceNotifier& operator=(const ServiceNotifier&) = delete;

  /// NOTIFY_SOCKET is set: systemd (or a test standing in for it) listens.
  bool active() const { return active_; }
  /// systemd asked for watchdog pings; 0 = none.
  int64_t watchdogPeriodNs() const { return watchdog_ns_; }

  /// READY=1 with a status line, and the ping thread starts. Once; any thread.
  void ready(const std::string& status);
  /// A frame was decided (not a deadline ABORT nor a heartbeat) at steady_clock emit_ns. Any thread,
  /// lock-free: called from the decision writer.
  void decided(int64_t emit_ns) { last_decided_ns_.store(emit_ns, std::memory_order_relaxed); }
  /// STOPPING=1; the ping thread stops.
  void stopping();

  uint64_t pings() const { return pings_.load(); }
  /// "" when inactive, else e.g. "systemd: READY, 412 watchdog pings (every 75 ms while decisions flow)".
  std::string summary() const;

 private:
  void pingLoop();
  void stopThread();

  const int64_t fresh_within_ns_;
  bool active_ = false;
  int64_t watchdog_ns_ = 0;
  int64_t check_ns_ = 0;
  std::atomic<int64_t> last_decided_ns_{INT64_MIN};
  std::atomic<uint64_t> pings_{0};
  std::atomic<bool> readied_{false};
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;  // under mu_
  std::thread thread_;
};

}  // namespace lz::pipeline
