#include "serial_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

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
}  // namespace

SerialTransport::SerialTransport(const std::string& device, int baud) {
  name_ = "serial " + device + " at " + std::to_string(baud);
  const speed_t speed = speedOf(baud, name_);
  fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("mavlink " + name_ + ": open: " + std::strerror(errno));
  termios t{};
  if (::tcgetattr(fd_, &t) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("mavlink " + name_ + ": not a terminal device: " + why);
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB);
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  if (::tcsetattr(fd_, TCSANOW, &t) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("mavlink " + name_ + ": tcsetattr: " + why);
  }
}

SerialTransport::~SerialTransport() {
  if (fd_ >= 0) ::close(fd_);
}

bool SerialTransport::send(const uint8_t* data, size_t n) {
  std::lock_guard<std::mutex> lock(write_mu_);
  size_t done = 0;
  while (done < n) {
    const ssize_t r = ::write(fd_, data + done, n - done);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;  // EAGAIN: the UART is full; this frame is dropped, never waited for
    done += static_cast<size_t>(r);
  }
  return true;
}

size_t SerialTransport::receive(uint8_t* buf, size_t cap, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int pr = ::poll(&p, 1, timeout_ms);
  if (pr <= 0) return 0;
  if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) throw std::runtime_error("mavlink " + name_ + ": device gone");
  const ssize_t r = ::read(fd_, buf, cap);
  if (r < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  if (r <= 0) throw std::runtime_error("mavlink " + name_ + ": read: " + (r == 0 ? std::string("end of file") : std::strerror(errno)));
  return static_cast<size_t>(r);
}

std::string SerialTransport::describe() const { return name_; }

}  // namespace lz::mavlink
