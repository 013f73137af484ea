#include "lz/pipeline/fd_line_writer.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <string>

namespace lz::pipeline {

namespace {
constexpr int kPollSliceMs = 50;  // how soon a waiting write sees abandon()
}  // namespace

bool FdLineWriter::writeLine(std::string_view line) {
  if (abandoned_.load() || errno_.load() != 0) return false;
  std::string buf;
  buf.reserve(line.size() + 1);
  buf.append(line);
  buf.push_back('\n');
  size_t done = 0;
  while (done < buf.size()) {
    // Wait for room without blocking in write(2): a blocked write cannot be abandoned.
    pollfd p{fd_, POLLOUT, 0};
    const int r = ::poll(&p, 1, kPollSliceMs);
    if (abandoned_.load()) return false;
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) continue;  // no room yet
    if (r < 0) {
      errno_.store(errno);
      return false;
    }
    if ((p.revents & (POLLERR | POLLNVAL)) != 0 && (p.revents & POLLOUT) == 0) {
      errno_.store((p.revents & POLLNVAL) != 0 ? EBADF : EPIPE);
      return false;
    }
    // At most one pipe buffer's atomic size at a time: poll() promised room for that much, so
    // the write does not block on a pipe (a regular file or a terminal never does for long).
    const size_t chunk = std::min<size_t>(buf.size() - done, PIPE_BUF);
    const ssize_t n = ::write(fd_, buf.data() + done, chunk);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      errno_.store(n < 0 ? errno : EIO);
      return false;
    }
    done += static_cast<size_t>(n);
  }
  return true;
}

std::string FdLineWriter::errorText() const {
  const int e = errno_.load();
  if (e == EPIPE) return "EPIPE: the reader closed the pipe";
  if (e != 0) return std::string(std::strerror(e));
  return abandoned_.load() ? std::string("abandoned (stalled at the end)") : std::string();
}

}  // namespace lz::pipeline
