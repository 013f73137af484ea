#pragma once
// Serial transport (see openTransport): raw 8N1, no flow control. Thread-safe as the Transport
// contract says (writes are serialised).
#include <mutex>

#include "lz/mavlink/transport.hpp"

namespace lz::mavlink {

class SerialTransport final : public Transport {
 public:
  /// Throws std::runtime_error when the device cannot be opened or the baud rate set.
  SerialTransport(const std::string& device, int baud);
  ~SerialTransport() override;
  bool send(const uint8_t* data, size_t n) override;
  size_t receive(uint8_t* buf, size_t cap, int timeout_ms) override;
  std::string describe() const override;

 private:
  int fd_ = -1;
  std::string name_;
  std::mutex write_mu_;
};

}  // namespace lz::mavlink
