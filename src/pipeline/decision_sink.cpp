#include "lz/pipeline/decision_sink.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "lz/core/time.hpp"

namespace lz::pipeline {
namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double round3(double v) { return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : v; }

}  // namespace

std::string toJsonLine(const DecisionRecord& r) {
  nlohmann::json j;
  j["seq"] = r.seq;
  j["t_ns"] = r.t_ns;
  j["decision"] = toString(r.decision);
  j["reason"] = r.reason;
  if (r.hold) j["hold"] = true;
  if (r.resolving) j["resolving"] = true;
  j["latency_ms"] = round3(r.latency_ms);
  j["slope_deg"] = num(round3(r.slope_deg));
  j["roughness_m"] = num(std::isfinite(r.roughness_m) ? std::round(r.roughness_m * 1e5) / 1e5 : r.roughness_m);
  j["coverage"] = num(round3(r.coverage));
  j["height_m"] = num(round3(r.height_m));
  if (std::isfinite(r.homography_error_px)) j["homography_error_px"] = round3(r.homography_error_px);
  if (std::isfinite(r.homography_error_footprint_px)) {
    j["homography_error_footprint_px"] = round3(r.homography_error_footprint_px);
  }
  if (std::isfinite(r.tracked_fraction)) j["tracked_fraction"] = round3(r.tracked_fraction);
  if (r.stereo_alone.set) j["stereo_alone"] = {{"decision", toString(r.stereo_alone.decision)}, {"reason", r.stereo_alone.reason}};
  if (r.mono_alone.set) j["mono_alone"] = {{"decision", toString(r.mono_alone.decision)}, {"reason", r.mono_alone.reason}};
  if (std::isfinite(r.truth.altitude_m)) j["gt_altitude_m"] = round3(r.truth.altitude_m);
  if (r.truth.footprint_safe >= 0) j["gt_safe"] = r.truth.footprint_safe == 1;
  if (r.truth.nonrigid >= 0) j["gt_nonrigid"] = r.truth.nonrigid == 1;
  return j.dump();
}

DecisionSink::DecisionSink(int64_t deadline_ns, int64_t heartbeat_ns, LatencyMonitor& mon, DecisionWriter writer)
    : deadline_ns_(deadline_ns), heartbeat_ns_(heartbeat_ns > 0 ? heartbeat_ns : deadline_ns), mon_(mon),
      writer_(std::move(writer)) {}

DecisionSink::~DecisionSink() { stop(); }

void DecisionSink::registerFrame(uint64_t seq, int64_t t_ns, const FrameTruth& truth) {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t dl = deadline_ns_ > 0 ? t_ns + deadline_ns_ : std::numeric_limits<int64_t>::max();
  pending_.push_back(Entry{seq, t_ns, dl, truth, false, {}});
  if (last_emit_ns_ == 0) last_emit_ns_ = steadyNowNs();
  cv_.notify_all();
}

bool DecisionSink::supersede(uint64_t seq) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Entry& e) { return e.seq == seq; });
  if (it == pending_.end() || it->done) return false;  // already decided (e.g. ABORT deadline)
  pending_.erase(it);
  flushLocked();
  return true;
}

bool DecisionSink::pending(uint64_t seq) const {
  std::lock_guard<std::mutex> lock(mu_);
  return std::any_of(pending_.begin(), pending_.end(), [&](const Entry& e) { return e.seq == seq && !e.done; });
}

bool DecisionSink::complete(const DecisionMsg& msg) {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t now = steadyNowNs();
  expireLocked(now);
  auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Entry& e) { return e.seq == msg.hdr.seq; });
  if (it == pending_.end() || it->done) {
    mon_.late_results.fetch_add(1);
    return false;
  }
  it->done = true;
  DecisionRecord& r = it->rec;
  r.seq = static_cast<int64_t>(msg.hdr.seq);
  r.t_ns = msg.hdr.t_ns;
  r.decision = msg.decision;
  r.reason = msg.reason;
  r.hold = msg.hold;
  r.resolving = msg.resolving;
  r.slope_deg = msg.slope_deg;
  r.roughness_m = msg.roughness_m;
  r.coverage = msg.coverage;
  r.height_m = msg.height_m;
  r.homography_error_px = msg.homography_error_px;
  r.homography_error_footprint_px = msg.homography_error_footprint_px;
  r.tracked_fraction = msg.tracked_fraction;
  r.stereo_alone = msg.stereo_alone;
  r.mono_alone = msg.mono_alone;
  r.truth = msg.hdr.truth;
  flushLocked();
  return true;
}

void DecisionSink::writeLocked(DecisionRecord& r) {
  if (!override_.empty() && (r.decision != Decision::Abort || r.reason != override_)) {
    r.decision = Decision::Abort;
    r.reason = override_;
    r.hold = false;
    r.resolving = false;
    ++override_aborts_;
  }
  r.emit_ns = steadyNowNs();
  r.latency_ms = nsToMs(r.emit_ns - r.t_ns);
  last_emit_ns_ = r.emit_ns;
  mon_.decisions.fetch_add(1);
  switch (r.decision) {
    case Decision::Land: mon_.decisions_land.fetch_add(1); break;
    case Decision::Abort: mon_.decisions_abort.fetch_add(1); break;
    case Decision::Unknown: mon_.decisions_unknown.fetch_add(1); break;
  }
  if (r.seq >= 0) mon_.decision(r.latency_ms);
  if (writer_) writer_(r);
}

void DecisionSink::flushLocked() {
  while (!pending_.empty() && pending_.front().done) {
    writeLocked(pending_.front().rec);
    pending_.pop_front();
  }
}

void DecisionSink::expireLocked(int64_t now) {
  // Deadlines increase with seq, so expiry always happens at the front.
  while (!pending_.empty() && !pending_.front().done && pending_.front().deadline_ns <= now) {
    Entry& e = pending_.front();
    DecisionRecord r;
    r.seq = static_cast<int64_t>(e.seq);
    r.t_ns = e.t_ns;
    r.decision = Decision::Abort;
    // Name the stages still at work (a stalled node shows here), so the ABORT says where time went.
    std::string busy;
    for (int i = 0; i < static_cast<int>(Stage::Imu); ++i) {
      const auto s = static_cast<Stage>(i);
      if (mon_.started(s) > mon_.finished(s)) busy += std::string(busy.empty() ? "" : ", ") + stageName(s);
    }
    r.reason = busy.empty() ? std::string("deadline") : "deadline (" + busy + " still running)";
    r.truth = e.truth;
    mon_.deadline_aborts.fetch_add(1);
    pending_.pop_front();
    writeLocked(r);
    flushLocked();
  }
  if (running_ && heartbeat_ns_ > 0 && last_emit_ns_ > 0 && now - last_emit_ns_ >= heartbeat_ns_) {
    DecisionRecord r;
    r.seq = -1;
    r.t_ns = now;
    r.decision = Decision::Abort;
    if (fault_.empty()) {
      r.reason = "stale";
      mon_.stale_aborts.fetch_add(1);
    } else {
      r.reason = fault_;
      ++fault_aborts_;
    }
    writeLocked(r);
  }
}

void DecisionSink::setFault(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mu_);
  fault_ = reason.empty() ? std::string("fault") : reason;
  ++fault_aborts_;
  abortNowLocked(fault_);
}

void DecisionSink::abortNowLocked(const std::string& reason) {
  DecisionRecord r;
  r.seq = -1;
  r.t_ns = steadyNowNs();
  r.decision = Decision::Abort;
  r.reason = reason;
  writeLocked(r);
  cv_.notify_all();
}

void DecisionSink::clearFault() {
  std::lock_guard<std::mutex> lock(mu_);
  fault_.clear();
}

void DecisionSink::setOverride(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mu_);
  if (reason == override_) return;
  override_ = reason;
  if (override_.empty()) return;
  ++override_aborts_;
  abortNowLocked(override_);
}

uint64_t DecisionSink::overrideAborts() const {
  std::lock_guard<std::mutex> lock(mu_);
  return override_aborts_;
}

bool DecisionSink::faulted() const {
  std::lock_guard<std::mutex> lock(mu_);
  return !fault_.empty();
}

uint64_t DecisionSink::faultAborts() const {
  std::lock_guard<std::mutex> lock(mu_);
  return fault_aborts_;
}

void DecisionSink::start() {
  if (deadline_ns_ <= 0) return;
  std::lock_guard<std::mutex> lock(mu_);
  if (running_) return;
  running_ = true;
  stop_ = false;
  last_emit_ns_ = steadyNowNs();  // a source that never delivers still gets "stale" heartbeats
  watchdog_ = std::thread([this] { watchdogLoop(); });
}

void DecisionSink::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!running_) return;
    stop_ = true;
    running_ = false;
    cv_.notify_all();
  }
  if (watchdog_.joinable()) watchdog_.join();
  std::lock_guard<std::mutex> lock(mu_);
  // Whatever is still waiting can only be past its deadline or never started: fail safe.
  expireLocked(std::numeric_limits<int64_t>::max());
  flushLocked();
}

void DecisionSink::watchdogLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    const int64_t now = steadyNowNs();
    expireLocked(now);
    int64_t wake = now + heartbeat_ns_;
    if (last_emit_ns_ > 0) wake = std::min(wake, last_emit_ns_ + heartbeat_ns_);
    for (const Entry& e : pending_) {
      if (!e.done) {
        wake = std::min(wake, e.deadline_ns);
        break;
      }
    }
    wake = std::max(wake, now + 100'000);  // at most every 0.1 ms
    cv_.wait_until(lock, std::chrono::steady_clock::time_point(std::chrono::nanoseconds(wake)));
  }
}

}  // namespace lz::pipeline
