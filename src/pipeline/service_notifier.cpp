#include "lz/pipeline/service_notifier.hpp"

#include <fmt/format.h>
#include <systemd/sd-daemon.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "lz/core/time.hpp"

namespace lz::pipeline {

ServiceNotifier::ServiceNotifier(int64_t fresh_within_ns) : fresh_within_ns_(std::max<int64_t>(fresh_within_ns, 1'000'000)) {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  active_ = sock != nullptr && *sock != '\0';
  if (!active_) return;
  uint64_t usec = 0;
  // 0: do not unset the variables (a child started by us is not the service).
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) watchdog_ns_ = static_cast<int64_t>(usec) * 1000;
  if (watchdog_ns_ > 0) check_ns_ = std::min(fresh_within_ns_ / 2, watchdog_ns_ / 2);
}

ServiceNotifier::~ServiceNotifier() { stopThread(); }

void ServiceNotifier::ready(const std::string& status) {
  if (!active_ || readied_.exchange(true)) return;
  sd_notify(0, fmt::format("READY=1\nSTATUS={}", status).c_str());
  if (watchdog_ns_ > 0) thread_ = std::thread([this] { pingLoop(); });
}

void ServiceNotifier::stopping() {
  if (!active_) return;
  stopThread();
  sd_notify(0, "STOPPING=1");
}

void ServiceNotifier::stopThread() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ServiceNotifier::pingLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    cv_.wait_for(lock, std::chrono::nanoseconds(check_ns_), [this] { return stop_; });
    if (stop_) break;
    const int64_t last = last_decided_ns_.load(std::memory_order_relaxed);
    // Only while frames are decided: a hung stage leaves the deadline ABORTs, and no ping.
    if (last != INT64_MIN && steadyNowNs() - last <= fresh_within_ns_) {
      sd_notify(0, "WATCHDOG=1");
      pings_.fetch_add(1);
    }
  }
}

std::string ServiceNotifier::summary() const {
  if (!active_) return "";
  if (watchdog_ns_ == 0) return fmt::format("systemd: {}, no watchdog asked for\n", readied_ ? "READY" : "not ready");
  return fmt::format("systemd: {}, {} watchdog pings (checked every {:.0f} ms, sent while a frame was decided within {:.0f} ms)\n",
                     readied_ ? "READY" : "not ready", pings_.load(), static_cast<double>(check_ns_) * 1e-6,
                     static_cast<double>(fresh_within_ns_) * 1e-6);
}

}  // namespace lz::pipeline
