#include "lz/pipeline/decision_outputs.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <thread>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"
#include "lz/pipeline/fd_line_writer.hpp"
#include "lz/pipeline/flight_recorder.hpp"

namespace lz::pipeline {

struct DecisionOutputs::State {
  std::atomic<int64_t> first_emit_ns{0};  // the window's origin: the first line's decision
  LatencySeries stdout_latency, log_latency;
  std::atomic<uint64_t> stdout_late{0}, log_late{0};
  std::atomic<uint64_t> log_write_errors{0}, log_gaps{0};
  std::atomic<bool> stdout_stalled{false};  // faults.stdout_stall_ms: the one stall is over
  std::atomic<bool> abandon{false};         // close(): a stalled output gives up
  mutable std::mutex why_mu;
  std::string stdout_why;
  uint64_t log_lost = 0;       // lines lost to failed writes since the last gap marker (the log's thread)
  bool log_failing = false;    // the log's thread: the last write failed
};

DecisionOutputs::DecisionOutputs(DecisionOutputsConfig cfg) : cfg_(std::move(cfg)), st_(std::make_unique<State>()) {
  const size_t cap = cfg_.queue_lines < 1 ? 1 : cfg_.queue_lines;
  if (cfg_.stdout_fd >= 0) {
    out_fd_ = std::make_unique<FdLineWriter>(cfg_.stdout_fd);
    stdout_ = std::make_unique<OutputThread<Line>>("stdout", cap,
                                                   [this](Line& l, uint64_t gap) { return consumeStdout(l, gap); }, cfg_.lossless);
  }
  if (cfg_.recorder) {
    log_ = std::make_unique<OutputThread<Line>>("flight log", cap,
                                                [this](Line& l, uint64_t gap) { return consumeLog(l, gap); }, cfg_.lossless);
  }
}

DecisionOutputs::~DecisionOutputs() { close(std::chrono::milliseconds(0)); }

void DecisionOutputs::write(const DecisionRecord& r) {
  if (!stdout_ && !log_) return;
  Line l{toJsonLine(r), r.seq >= 0 ? r.t_ns : r.emit_ns, r.emit_ns};
  int64_t expected = 0;
  st_->first_emit_ns.compare_exchange_strong(expected, l.emit_ns);
  if (stdout_ && log_) {
    stdout_->push(l);
    log_->push(std::move(l));
  } else if (stdout_) {
    stdout_->push(std::move(l));
  } else {
    log_->push(std::move(l));
  }
}

bool DecisionOutputs::inWindow(int64_t emit_ns) const {
  const int64_t t0 = st_->first_emit_ns.load();
  const double s = 1e-9 * static_cast<double>(emit_ns - t0);
  return s >= cfg_.faults.from_s && s < cfg_.faults.to_s;
}

std::string DecisionOutputs::stamped(const Line& l, int64_t now_ns, bool& late) const {
  late = cfg_.deadline_ns > 0 && now_ns > l.t_ns + cfg_.deadline_ns;
  if (!late || l.json.empty() || l.json.back() != '}') return l.json;
  // Left after its frame's deadline: a reader can no longer act on it.
  std::string s = l.json;
  s.pop_back();
  s += fmt::format(",\"late_ms\":{:.1f}}}", 1e-6 * static_cast<double>(now_ns - l.emit_ns));
  return s;
}

bool DecisionOutputs::consumeStdout(Line& l, uint64_t /*dropped_before*/) {
  // faults.stdout_stall_ms: the reader stops for a while, once (in slices, so close() can end it).
  if (cfg_.faults.stdout_stall_ms > 0 && !st_->stdout_stalled.load() &&
      1e-9 * static_cast<double>(l.emit_ns - st_->first_emit_ns.load()) >= cfg_.faults.from_s) {
    st_->stdout_stalled.store(true);
    const int64_t until = steadyNowNs() + static_cast<int64_t>(cfg_.faults.stdout_stall_ms * 1e6);
    while (steadyNowNs() < until && !st_->abandon.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  bool late = false;
  const std::string text = stamped(l, steadyNowNs(), late);
  if (!out_fd_->writeLine(text)) {
    {
      std::lock_guard<std::mutex> lock(st_->why_mu);
      st_->stdout_why = out_fd_->errorText();
    }
    if (cfg_.log) cfg_.log("stdout: " + out_fd_->errorText() + "; the decisions go on to the other outputs");
    return false;
  }
  st_->stdout_latency.add(nsToMs(steadyNowNs() - l.t_ns));
  if (late) st_->stdout_late.fetch_add(1);
  return true;
}

bool DecisionOutputs::consumeLog(Line& l, uint64_t dropped_before) {
  State& st = *st_;
  cfg_.recorder->setExtraSyncDelayMs(cfg_.faults.log_sync_ms > 0 && inWindow(l.emit_ns) ? cfg_.faults.log_sync_ms : 0.0);
  try {
    if (cfg_.faults.log_enospc && inWindow(l.emit_ns)) {
      throw InputError(cfg_.recorder->path(), "outputs.flight_log",
                       std::string("a writable log (") + std::strerror(ENOSPC) + ", injected: faults.log_enospc)");
    }
    const uint64_t missing = dropped_before + st.log_lost;
    if (missing > 0) {
      cfg_.recorder->append(nlohmann::json{{"event", "gap"}, {"dropped", missing}, {"t_ns", steadyNowNs()}}.dump());
      st.log_gaps.fetch_add(1);
      st.log_lost = 0;
    }
    bool late = false;
    cfg_.recorder->append(stamped(l, steadyNowNs(), late));
    if (late) st.log_late.fetch_add(1);
    st.log_latency.add(nsToMs(steadyNowNs() - l.t_ns));
    if (st.log_failing && cfg_.log) cfg_.log("flight log: writing again");
    st.log_failing = false;
  } catch (const std::exception& e) {
    // A full disk: this line is lost (the next gap marker counts it), the log goes on trying.
    st.log_lost += dropped_before + 1;
    st.log_write_errors.fetch_add(1);
    if (!st.log_failing && cfg_.log) {
      cfg_.log(std::string("flight log: ") + e.what() + "; the decisions go on, the log resumes when writes succeed");
    }
    st.log_failing = true;
  }
  return true;
}

void DecisionOutputs::close(std::chrono::milliseconds drain) {
  // Both drain at once: each output gets the whole drain time, not a share after the other.
  std::thread other;
  if (stdout_ && log_) other = std::thread([&] { log_->close(drain); });
  if (stdout_) {
    // A reader that stalls past the drain time: its write's wait for room is ended (the line and
    // the rest count as dropped), so the program's end is not held by it.
    std::atomic<bool> closed{false};
    std::thread waker([&] {
      const auto until = std::chrono::steady_clock::now() + drain;
      while (!closed.load() && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      if (closed.load()) return;
      st_->abandon.store(true);
      out_fd_->abandon();
    });
    stdout_->close(drain);
    closed.store(true);
    waker.join();
  }
  if (other.joinable()) {
    other.join();
  } else if (log_) {
    log_->close(drain);
  }
}

OutputReport DecisionOutputs::stdoutReport() const {
  OutputReport r;
  if (!stdout_) return r;
  r.queue = stdout_->stats();
  r.latency = st_->stdout_latency.summary();
  r.late = st_->stdout_late.load();
  std::lock_guard<std::mutex> lock(st_->why_mu);
  r.ended_why = st_->stdout_why;
  return r;
}

OutputReport DecisionOutputs::flightLogReport() const {
  OutputReport r;
  if (!log_) return r;
  r.queue = log_->stats();
  r.latency = st_->log_latency.summary();
  r.late = st_->log_late.load();
  r.write_errors = st_->log_write_errors.load();
  r.gaps = st_->log_gaps.load();
  return r;
}

std::string DecisionOutputs::summary() const {
  std::string s;
  auto line = [&](const char* name, const OutputReport& r) {
    s += fmt::format("output {}: {} lines, {} dropped, {} late, max queue {}", name, r.queue.written, r.queue.dropped,
                     r.late, r.queue.max_depth);
    if (r.write_errors > 0 || r.gaps > 0) s += fmt::format(", {} write errors, {} gap markers", r.write_errors, r.gaps);
    s += fmt::format("; capture -> out p50 {:.2f} ms, p99 {:.2f}, max {:.2f}", r.latency.p50_ms, r.latency.p99_ms,
                     r.latency.max_ms);
    if (!r.ended_why.empty()) s += "; ended: " + r.ended_why;
    s += "\n";
  };
  if (stdout_) line("stdout", stdoutReport());
  if (log_) line("flight log", flightLogReport());
  return s;
}

}  // namespace lz::pipeline
