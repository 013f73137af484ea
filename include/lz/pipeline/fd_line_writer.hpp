#pragma once
// Whole lines to a file descriptor with write(2), never through stdio's buffer: a reader sees each
// line as soon as it is written (a pipe reader of stdio's block-buffered stdout saw decisions up to
// half a second late). While the descriptor has no room (a pipe nobody reads) it waits in poll()
// slices, so that abandon() ends the wait: a stalled reader cannot hold the program's end.
// Threading: writeLine() from one thread at a time; abandon() from any thread.
#include <atomic>
#include <string>
#include <string_view>

namespace lz::pipeline {

class FdLineWriter {
 public:
  /// Does not own fd (stdout, stderr: the process does).
  explicit FdLineWriter(int fd) : fd_(fd) {}

  /// Writes line and a newline. False when the output is gone (EPIPE: the reader left; another
  /// write error) or abandon() was called while it waited: errorText() says which.
  bool writeLine(std::string_view line);
  /// Ends any wait for room now and every later writeLine() at once.
  void abandon() { abandoned_.store(true); }
  /// "" while fine; else what ended it ("EPIPE: the reader closed the pipe", "abandoned", ...).
  std::string errorText() const;

 private:
  const int fd_;
  std::atomic<bool> abandoned_{false};
  std::atomic<int> errno_{0};
};

}  // namespace lz::pipeline
