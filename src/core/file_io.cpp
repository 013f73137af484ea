#include "lz/core/file_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

namespace lz {
namespace {

constexpr size_t kBufferBytes = 1 << 16;

int openFlags(std::ios::openmode mode, bool output) {
  if (!output) return O_RDONLY | O_CLOEXEC;
  return O_WRONLY | O_CREAT | O_CLOEXEC | ((mode & std::ios::app) ? O_APPEND : O_TRUNC);
}

// A filebuf owning fd (closed with it), or null (fd closed) when it cannot be made.
std::unique_ptr<__gnu_cxx::stdio_filebuf<char>> bufferOver(int fd, std::ios::openmode mode) {
  auto buf = std::make_unique<__gnu_cxx::stdio_filebuf<char>>(fd, mode, kBufferBytes);
  if (!buf->is_open()) {
    ::close(fd);
    return nullptr;
  }
  return buf;
}

// Closes fd after a failed read or write, keeping the errno that says why; false.
bool failKeepingErrno(int fd) {
  const int e = errno;
  ::close(fd);
  errno = e;
  return false;
}

}  // namespace

InFile::InFile() : std::istream(nullptr) {}

InFile::InFile(const std::string& path, std::ios::openmode mode) : std::istream(nullptr) { open(path, mode); }

bool InFile::open(const std::string& path, std::ios::openmode mode) {
  close();
  const int fd = ::open(path.c_str(), openFlags(mode, false));
  auto buf = fd >= 0 ? bufferOver(fd, mode | std::ios::in) : nullptr;
  rdbuf(buf.get());  // clears the state; with no buffer, badbit
  buf_ = std::move(buf);
  if (!buf_) setstate(std::ios::failbit);
  return buf_ != nullptr;
}

void InFile::close() {
  if (buf_ && buf_->is_open()) buf_->close();  // kept (closed) as rdbuf, as std::ifstream keeps its filebuf
}

OutFile::OutFile() : std::ostream(nullptr) {}

OutFile::OutFile(const std::string& path, std::ios::openmode mode) : std::ostream(nullptr) { open(path, mode); }

bool OutFile::open(const std::string& path, std::ios::openmode mode) {
  close();
  const int fd = ::open(path.c_str(), openFlags(mode, true), 0644);
  auto buf = fd >= 0 ? bufferOver(fd, mode | std::ios::out) : nullptr;
  rdbuf(buf.get());
  buf_ = std::move(buf);
  if (!buf_) setstate(std::ios::failbit);
  return buf_ != nullptr;
}

void OutFile::close() {
  if (!buf_ || !buf_->is_open()) return;
  const bool flushed = buf_->pubsync() == 0;
  const bool closed = buf_->close() != nullptr;  // kept (closed) as rdbuf, as std::ofstream keeps its filebuf
  if (!flushed || !closed) setstate(std::ios::failbit);
}

bool readFile(const std::string& path, std::string& bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  bytes.clear();
  char buf[kBufferBytes];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return failKeepingErrno(fd);
    if (n == 0) break;
    bytes.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return true;
}

bool writeFile(const std::string& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return failKeepingErrno(fd);
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) return false;
  return true;
}

}  // namespace lz
