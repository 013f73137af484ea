#pragma once
// Serial transport (see openTransport): raw 8N1, no flow control. Thread-safe as the Transport
// contract says (writes are serialised). A device that goes away (a USB adapter unplugged) is
// reopened by receive(), at most every kReopenMs, until it is back.
#include <mutex>

#include "lz/mavlink/transport.hpp"

namespace lz::mavlink {

class SerialTransport final : public Transport {
 public:
  /// Throws std::runtime_error when the device cannot be opened or the baud rate set.
  SerialTransport(const std::string& device, int baud);
  ~SerialTransport() override;
  bool send(const uint8_t* data, size_t n) override;
  /// Throws std::runtime_error once when the device goes away; then 0 until it is reopened.
  size_t receive(uint8_t* buf, size_t cap, int timeout_ms) override;
  std::string describe() const override;

  static constexpr int kReopenMs = 500;
  /// A full UART buffer: wait this long for room, then drop the rest of the frame. Short: send()
  /// runs on the decision path (under the decision sink's lock).
  static constexpr int kWriteWaitMs = 2;

 private:
  int openDevice() const;  // the configured fd, or throws
  void closeDevice();      // under mu_
  std::string device_, name_;
  int baud_;
  std::mutex mu_;  // fd_ (writes, close and reopen)
  int fd_ = -1;
  int64_t next_reopen_ns_ = 0;
};

}  // namespace lz::mavlink
