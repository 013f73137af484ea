#pragma once
// Log lines (the live stats, warnings, the autopilot link's and the source's messages) to a file
// descriptor (stderr) on a thread of their own, so that no thread that logs (the link's send
// thread, the producer, the watchdog) waits for a terminal or a pipe: a stalled stderr once kept
// the autopilot's heartbeat from going out. Lines beyond the queue drop the oldest, counted, and
// the next line written says how many.
// Threading: line() from any thread; close() from the owner.
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "lz/pipeline/fd_line_writer.hpp"
#include "lz/pipeline/output_thread.hpp"

namespace lz::pipeline {

class LogOutput {
 public:
  /// fd is not owned; capacity in lines.
  explicit LogOutput(int fd, size_t capacity = 512);
  ~LogOutput();  ///< close(0)
  LogOutput(const LogOutput&) = delete;
  LogOutput& operator=(const LogOutput&) = delete;

  /// Queues one message (trailing newlines dropped; inner ones kept: a multi-line summary goes out
  /// as one write). Never waits for the descriptor.
  void line(std::string text);
  /// A callable for the hooks that take one (the runner, the link, the source).
  std::function<void(const std::string&)> fn() {
    return [this](const std::string& s) { line(s); };
  }
  /// Writes what is queued for at most `drain`, then abandons a stalled descriptor. Idempotent.
  void close(std::chrono::milliseconds drain = std::chrono::milliseconds(2000));
  OutputStats stats() const { return thread_->stats(); }

 private:
  FdLineWriter fd_;
  std::unique_ptr<OutputThread<std::string>> thread_;
};

}  // namespace lz::pipeline
