#include "lz/pipeline/log_output.hpp"

#include <fmt/format.h>

#include <atomic>
#include <thread>

namespace lz::pipeline {

LogOutput::LogOutput(int fd, size_t capacity) : fd_(fd) {
  thread_ = std::make_unique<OutputThread<std::string>>("log", capacity, [this](std::string& s, uint64_t gap) {
    if (gap > 0 && !fd_.writeLine(fmt::format("lz: ({} log lines dropped: the log's reader was slow)", gap))) return false;
    return fd_.writeLine(s);
  });
}

LogOutput::~LogOutput() { close(std::chrono::milliseconds(0)); }

void LogOutput::line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  thread_->push(std::move(text));
}

void LogOutput::close(std::chrono::milliseconds drain) {
  std::atomic<bool> closed{false};
  std::thread waker([&] {
    const auto until = std::chrono::steady_clock::now() + drain;
    while (!closed.load() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (!closed.load()) fd_.abandon();
  });
  thread_->close(drain);
  closed.store(true);
  waker.join();
}

}  // namespace lz::pipeline
