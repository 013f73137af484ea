#include "lz/pipeline/flight_recorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <thread>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"
#include "lz/core/file_io.hpp"

namespace lz::pipeline {

namespace {

const char* kKey = "outputs.flight_log";

/// The last complete line of a file (reads at most its last 64 KiB).
std::string lastLine(const std::string& path) {
  lz::InFile f(path, std::ios::binary);
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  const std::streamoff from = size > 65536 ? size - 65536 : 0;
  f.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  while (!tail.empty() && tail.back() == '\n') tail.pop_back();
  const size_t nl = tail.rfind('\n');
  return nl == std::string::npos ? tail : tail.substr(nl + 1);
}

}  // namespace

FlightRecorder::FlightRecorder(const FlightRecorderConfig& cfg) : cfg_(cfg) {
  namespace fs = std::filesystem;
  if (cfg_.path.empty()) throw InputError("(flight log)", kKey, "a file path");
  if (!(cfg_.fsync_interval_ms >= 0) || cfg_.keep < 1 || cfg_.keep > 1000) {
    throw InputError(cfg_.path, kKey, "fsync_interval_ms >= 0 and keep in [1, 1000]");
  }
  std::error_code ec;
  if (fs::exists(cfg_.path, ec) && fs::file_size(cfg_.path, ec) > 0) {
    const auto j = nlohmann::json::parse(lastLine(cfg_.path), nullptr, false);
    previous_crashed_ = j.is_discarded() || !j.is_object() || j.value("event", "") != "end";
    const std::string base = cfg_.path + ".";
    fs::remove(base + std::to_string(cfg_.keep), ec);
    for (int i = cfg_.keep - 1; i >= 1; --i) {
      if (fs::exists(base + std::to_string(i), ec)) fs::rename(base + std::to_string(i), base + std::to_string(i + 1), ec);
    }
    fs::rename(cfg_.path, base + "1", ec);
    if (ec) throw InputError(cfg_.path, kKey, "a log that can be rotated to " + base + "1 (" + ec.message() + ")");
    rotated_to_ = base + "1";
  }
  fd_ = ::open(cfg_.path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(cfg_.path, kKey, std::string("a log file that can be created (") + std::strerror(errno) + ")");
  nlohmann::json start = {{"event", "start"}, {"t_ns", steadyNowNs()}};
  if (!rotated_to_.empty()) start["previous"] = {{"path", rotated_to_}, {"crashed", previous_crashed_}};
  std::lock_guard<std::mutex> lock(mu_);
  writeLocked(start.dump());
  syncLocked();
}

void FlightRecorder::syncLocked() {
  ::fdatasync(fd_);
  const double extra = extra_sync_ms_.load();
  if (extra > 0) std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(extra * 1000)));
  ++syncs_;
  last_sync_ns_ = steadyNowNs();
}

FlightRecorder::~FlightRecorder() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; the lines written so far are on disk.
  }
}

void FlightRecorder::writeLocked(const std::string& line) {
  std::string buf = line;
  for (char& c : buf) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  buf.push_back('\n');
  size_t done = 0;
  while (done < buf.size()) {
    const ssize_t n = ::write(fd_, buf.data() + done, buf.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw InputError(cfg_.path, kKey, std::string("a writable log (") + std::strerror(errno) + ")");
    done += static_cast<size_t>(n);
  }
  ++lines_;
}

void FlightRecorder::append(const std::string& line) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ < 0) return;
  writeLocked(line);
  const int64_t now = steadyNowNs();
  if (static_cast<double>(now - last_sync_ns_) >= cfg_.fsync_interval_ms * 1e6) syncLocked();
}

void FlightRecorder::close() {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ < 0) return;
  writeLocked(nlohmann::json{{"event", "end"}, {"t_ns", steadyNowNs()}, {"lines", lines_ + 1}}.dump());
  syncLocked();
  ::close(fd_);
  fd_ = -1;
}

uint64_t FlightRecorder::lines() const {
  std::lock_guard<std::mutex> lock(mu_);
  return lines_;
}

uint64_t FlightRecorder::syncs() const {
  std::lock_guard<std::mutex> lock(mu_);
  return syncs_;
}

std::vector<std::string> readFlightLog(const std::string& path, bool* torn) {
  lz::InFile f(path, std::ios::binary);
  if (!f) throw InputError(path, "flight log", "a readable file");
  std::vector<std::string> out;
  if (torn) *torn = false;
  std::string line;
  while (std::getline(f, line)) {
    const bool complete = !f.eof();  // getline hit a newline
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (!complete || j.is_discarded() || !j.is_object()) {
      if (torn) *torn = !line.empty();
      break;
    }
    out.push_back(line);
  }
  return out;
}

}  // namespace lz::pipeline
