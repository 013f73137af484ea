#include "udp_transport.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace lz::mavlink {
namespace {
sockaddr_in resolve(const std::string& host, int port, const std::string& name) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) == 1) return a;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res) {
    throw std::runtime_error("mavlink " + name + ": cannot resolve host '" + host + "'");
  }
  a.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return a;
}
}  // namespace

UdpTransport::UdpTransport(Mode mode, const std::string& host, int port) : mode_(mode) {
  name_ = std::string(mode == Mode::Listen ? "udpin " : "udpout ") + host + ":" + std::to_string(port);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("mavlink " + name_ + ": socket: " + std::strerror(errno));
  sockaddr_in local{};
  local.sin_family = AF_INET;
  if (mode == Mode::Listen) {
    local = resolve(host, port, name_);
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  } else {
    peer_ = resolve(host, port, name_);
    have_peer_ = true;
    local.sin_addr.s_addr = htonl(INADDR_ANY);
    local.sin_port = 0;
  }
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof(local)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("mavlink " + name_ + ": bind: " + why);
  }
  sockaddr_in got{};
  socklen_t len = sizeof(got);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&got), &len);
  local_port_ = ntohs(got.sin_port);
}

UdpTransport::~UdpTransport() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpTransport::send(const uint8_t* data, size_t n) {
  sockaddr_in to;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!have_peer_) return false;
    to = peer_;
  }
  const ssize_t r = ::sendto(fd_, data, n, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<sockaddr*>(&to), sizeof(to));
  return r == static_cast<ssize_t>(n);
}

size_t UdpTransport::receive(uint8_t* buf, size_t cap, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int pr = ::poll(&p, 1, timeout_ms);
  if (pr <= 0) return 0;  // timeout, or EINTR: the caller polls again
  sockaddr_in from{};
  socklen_t len = sizeof(from);
  const ssize_t r = ::recvfrom(fd_, buf, cap, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
  if (r <= 0) return 0;  // ICMP port unreachable from an earlier send, and the like: not fatal on UDP
  last_from_ = from;
  have_from_ = true;
  return static_cast<size_t>(r);
}

void UdpTransport::confirmPeer() {
  if (mode_ != Mode::Listen || !have_from_) return;
  std::lock_guard<std::mutex> lock(mu_);
  peer_ = last_from_;
  have_peer_ = true;
}

std::string UdpTransport::describe() const { return name_ + " (local port " + std::to_string(local_port_) + ")"; }

}  // namespace lz::mavlink
