#include "serial_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace lz::mavlink {
namespace {
speed_t speedOf(int baud, const std::string& name) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: throw std::runtime_error("mavlink " + name + ": unsupported baud rate " + std::to_string(baud));
  }
}

int64_t monoNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

SerialTransport::SerialTransport(const std::string& device, int baud) : device_(device), baud_(baud) {
  name_ = "serial " + device + " at " + std::to_string(baud);
  fd_ = openDevice();
}

int SerialTransport::openDevice() const {
  const speed_t speed = speedOf(baud_, name_);
  const int fd = ::open(device_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("mavlink " + name_ + ": open: " + std::strerror(errno));
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("mavlink " + name_ + ": not a terminal device: " + why);
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB);
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("mavlink " + name_ + ": tcsetattr: " + why);
  }
  return fd;
}

void SerialTransport::closeDevice() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  next_reopen_ns_ = monoNs() + static_cast<int64_t>(kReopenMs) * 1'000'000;
}

SerialTransport::~SerialTransport() {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ >= 0) ::close(fd_);
}

bool SerialTransport::send(const uint8_t* data, size_t n) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ < 0) return false;
  // A frame goes out whole or not at all, as far as the UART lets us: a full buffer gets up to
  // kWriteWaitMs to drain before the rest is dropped.
  size_t done = 0;
  const int64_t give_up = monoNs() + static_cast<int64_t>(kWriteWaitMs) * 1'000'000;
  while (done < n) {
    const ssize_t r = ::write(fd_, data + done, n - done);
    if (r > 0) {
      done += static_cast<size_t>(r);
      continue;
    }
    if (r < 0 && errno == EINTR) continue;
    if (r < 0 && errno == EAGAIN) {
      const int64_t left_ms = (give_up - monoNs()) / 1'000'000;
      if (left_ms <= 0) return false;
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, static_cast<int>(left_ms));
      continue;
    }
    return false;
  }
  return true;
}

size_t SerialTransport::receive(uint8_t* buf, size_t cap, int timeout_ms) {
  int fd;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (fd_ < 0 && monoNs() >= next_reopen_ns_) {
      try {
        fd_ = openDevice();
      } catch (const std::exception&) {
        next_reopen_ns_ = monoNs() + static_cast<int64_t>(kReopenMs) * 1'000'000;
      }
    }
    fd = fd_;
  }
  if (fd < 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return 0;
  }
  pollfd p{fd, POLLIN, 0};
  const int pr = ::poll(&p, 1, timeout_ms);
  if (pr <= 0) return 0;
  // Read what is there first: the last bytes may arrive together with the hang-up.
  const ssize_t r = (p.revents & POLLIN) ? ::read(fd, buf, cap) : 0;
  if (r > 0) return static_cast<size_t>(r);
  if (r < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) || r <= 0) {
    const std::string why = r < 0 ? std::strerror(errno) : std::string("device gone");
    std::lock_guard<std::mutex> lock(mu_);
    closeDevice();
    throw std::runtime_error("mavlink " + name_ + ": " + why + " (reopening every " + std::to_string(kReopenMs) + " ms)");
  }
  return 0;
}

std::string SerialTransport::describe() const { return name_; }

}  // namespace lz::mavlink
