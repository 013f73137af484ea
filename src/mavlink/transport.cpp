#include "lz/mavlink/transport.hpp"

#include <stdexcept>

#include "udp_transport.hpp"
#include "serial_transport.hpp"

namespace lz::mavlink {

namespace {
// "kind:rest:last" -> kind, rest, last (rest may contain ':' only for serial device paths).
bool splitEndpoint(const std::string& e, std::string& kind, std::string& middle, std::string& last) {
  const auto a = e.find(':');
  const auto b = e.rfind(':');
  if (a == std::string::npos || b == a) return false;
  kind = e.substr(0, a);
  middle = e.substr(a + 1, b - a - 1);
  last = e.substr(b + 1);
  return !last.empty();
}

int parseNumber(const std::string& s, const std::string& endpoint, const char* what, long lo, long hi) {
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || v < lo || v > hi) {
    throw std::invalid_argument("mavlink endpoint '" + endpoint + "': expected " + what + " (" + std::to_string(lo) + ".." +
                                std::to_string(hi) + "), got '" + s + "'");
  }
  return static_cast<int>(v);
}
}  // namespace

std::unique_ptr<Transport> openTransport(const std::string& endpoint) {
  std::string kind, middle, last;
  if (!splitEndpoint(endpoint, kind, middle, last)) {
    throw std::invalid_argument("mavlink endpoint '" + endpoint +
                                "': expected udpin:HOST:PORT, udpout:HOST:PORT or serial:DEVICE:BAUD");
  }
  if (kind == "udpin" || kind == "udpout") {
    const int port = parseNumber(last, endpoint, "a UDP port", kind == "udpin" ? 0 : 1, 65535);
    return std::make_unique<UdpTransport>(kind == "udpin" ? UdpTransport::Mode::Listen : UdpTransport::Mode::Connect,
                                          middle.empty() ? std::string("0.0.0.0") : middle, port);
  }
  if (kind == "serial") {
    const int baud = parseNumber(last, endpoint, "a baud rate", 1200, 4000000);
    if (middle.empty()) throw std::invalid_argument("mavlink endpoint '" + endpoint + "': expected a device path");
    return std::make_unique<SerialTransport>(middle, baud);
  }
  throw std::invalid_argument("mavlink endpoint '" + endpoint + "': expected udpin:, udpout: or serial:, got '" + kind + ":'");
}

}  // namespace lz::mavlink
