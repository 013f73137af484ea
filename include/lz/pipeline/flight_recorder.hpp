#pragma once
// The flight recorder: an append-only JSONL log of every decision that survives a crash.
//  - Each line goes out in one write(2) on an O_APPEND descriptor, so once append() returns the line
//    is in the kernel and survives a kill -9 of the process. A torn line can only be the last one:
//    a power cut mid-write, or a kill -9 inside the write(2) (the kernel copies page by page and
//    stops at a fatal signal: seen once in 20 kills in CI). A truncated JSON object never parses
//    (readFlightLog stops there).
//  - fdatasync at most every fsync_interval_ms (and at close) bounds what a power cut can take.
//  - Opening never overwrites: a non-empty log already at the path (the last run's, or one a crash
//    left without its "end" line) is rotated to path.1 (path.1 -> path.2, ..., up to keep).
// The first line is {"event":"start",...}, the last {"event":"end",...} after close().
// Thread-safe (one mutex); never exits; errors are lz::InputError naming the file.
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace lz::pipeline {

struct FlightRecorderConfig {
  std::string path;                 ///< the log file ("" = no flight recorder)
  double fsync_interval_ms = 1000;  ///< fdatasync at most this often (0 = after every line)
  int keep = 5;                     ///< rotated logs kept (path.1 .. path.keep)
};

class FlightRecorder {
 public:
  /// Rotates an existing log, opens a new one and writes the start line. Throws
  /// lz::InputError(path, "outputs.flight_log", ...) when the file cannot be rotated or opened.
  explicit FlightRecorder(const FlightRecorderConfig& cfg);
  ~FlightRecorder();  ///< close()
  FlightRecorder(const FlightRecorder&) = delete;
  FlightRecorder& operator=(const FlightRecorder&) = delete;

  /// Appends one line (a newline inside it is replaced by a space). Throws lz::InputError on a
  /// failed write (disk full): the caller decides; the decision stream itself is not affected.
  void append(const std::string& line);
  /// Writes the end line, syncs and closes. Idempotent.
  void close();

  uint64_t lines() const;
  uint64_t syncs() const;
  /// Fault injection (faults.log_sync_ms): every fdatasync from now on takes this much longer (0 =
  /// none). Any thread.
  void setExtraSyncDelayMs(double ms) { extra_sync_ms_.store(ms); }
  const std::string& path() const { return cfg_.path; }
  /// Where a previous log was rotated to ("" = there was none); whether it lacked its end line.
  const std::string& rotatedTo() const { return rotated_to_; }
  bool previousCrashed() const { return previous_crashed_; }

 private:
  void writeLocked(const std::string& line);
  void syncLocked();
  FlightRecorderConfig cfg_;
  std::atomic<double> extra_sync_ms_{0};
  mutable std::mutex mu_;
  int fd_ = -1;
  uint64_t lines_ = 0, syncs_ = 0;
  int64_t last_sync_ns_ = 0;
  std::string rotated_to_;
  bool previous_crashed_ = false;
};

/// Reads a flight log: the lines that parse as JSON objects, in order, up to the first that does
/// not (a torn last line). torn (may be null) is set when such a line was found.
std::vector<std::string> readFlightLog(const std::string& path, bool* torn = nullptr);

}  // namespace lz::pipeline
