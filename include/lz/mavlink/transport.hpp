#pragma once
// A byte link to the autopilot: UDP or a serial port. send() and receive() may be called from
// different threads at once (one receiver, any number of senders); a transport owns its socket or
// file descriptor and closes it on destruction.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace lz::mavlink {

class Transport {
 public:
  virtual ~Transport() = default;
  /// Sends one chunk (UDP: one datagram). False = not sent: no peer known yet (udpin before the
  /// first datagram), or the OS refused it. Never blocks for long (serial: a full buffer drops).
  virtual bool send(const uint8_t* data, size_t n) = 0;
  /// Waits up to timeout_ms for bytes; returns how many were read (0 = none came in time).
  /// Throws std::runtime_error when the link is gone for good (a serial device unplugged).
  virtual size_t receive(uint8_t* buf, size_t cap, int timeout_ms) = 0;
  /// udpin: from now on send to the sender of the last datagram received (called after it carried
  /// a valid frame from the autopilot, so that garbage from elsewhere cannot steal the link).
  /// Receive thread only. Other transports: nothing.
  virtual void confirmPeer() {}
  /// e.g. "udpout 127.0.0.1:14540 (local port 50123)"
  virtual std::string describe() const = 0;
};

/// Opens an endpoint:
///  - "udpin:HOST:PORT": listen on HOST:PORT and send to the latest sender of a valid frame
///    (confirmPeer; the autopilot streams to us, as PX4's onboard link does to port 14540);
///  - "udpout:HOST:PORT": send to HOST:PORT from an ephemeral local port, and read the replies there;
///  - "serial:DEVICE:BAUD": a serial port, 8N1, raw, e.g. "serial:/dev/ttyAMA0:921600".
/// Throws std::invalid_argument for a malformed endpoint and std::runtime_error when the OS
/// refuses it (the message names the endpoint and the reason).
std::unique_ptr<Transport> openTransport(const std::string& endpoint);

}  // namespace lz::mavlink
