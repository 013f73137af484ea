#pragma once
// UDP transport (see openTransport). Thread-safe as the Transport contract says.
#include <netinet/in.h>

#include <mutex>

#include "lz/mavlink/transport.hpp"

namespace lz::mavlink {

class UdpTransport final : public Transport {
 public:
  enum class Mode { Listen, Connect };
  /// Listen: bind host:port (0 = an ephemeral port), peer = the latest confirmed sender. Connect: peer =
  /// host:port, bound to an ephemeral local port. Throws std::runtime_error.
  UdpTransport(Mode mode, const std::string& host, int port);
  ~UdpTransport() override;
  bool send(const uint8_t* data, size_t n) override;
  size_t receive(uint8_t* buf, size_t cap, int timeout_ms) override;
  void confirmPeer() override;
  std::string describe() const override;
  int localPort() const { return local_port_; }

 private:
  Mode mode_;
  int fd_ = -1;
  int local_port_ = 0;
  std::string name_;
  mutable std::mutex mu_;
  sockaddr_in peer_{};
  bool have_peer_ = false;
  sockaddr_in last_from_{};  // receive thread only
  bool have_from_ = false;
};

}  // namespace lz::mavlink
