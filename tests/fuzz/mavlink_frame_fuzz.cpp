// libFuzzer: the MAVLink v2 stream parser. The first byte sets the chunk size the rest is fed in.
// Every delivered frame must be a known message, zero-extended to its full length, and must come
// back identical through encodeFrame and a fresh parser; exactly one typed decode() must take it;
// nothing may read past the input.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "lz/mavlink/frame.hpp"
#include "lz/mavlink/messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const size_t chunk = 1 + data[0] % 64;
  lz::mavlink::Parser parser;
  uint64_t delivered = 0;
  auto check = [&](const lz::mavlink::Frame& f) {
    ++delivered;
    const auto* info = lz::mavlink::messageInfo(f.msgid);
    if (!info || f.payload.size() != info->max_len) std::abort();
    const auto bytes = lz::mavlink::encodeFrame(f.msgid, f.payload.data(), f.payload.size(), f.seq, f.sysid, f.compid);
    lz::mavlink::Parser again;
    int n = 0;
    again.feed(bytes.data(), bytes.size(), [&](const lz::mavlink::Frame& g) {
      ++n;
      if (g.msgid != f.msgid || g.payload != f.payload || g.seq != f.seq) std::abort();
    });
    if (n != 1) std::abort();
    using namespace lz::mavlink;
    Heartbeat a; SystemTime b; ScaledImu c; AttitudeQuaternion d; CommandLong e; CommandAck g; HighresImu h; Timesync i;
    DistanceSensor j; Altitude k; NamedValueInt l; StatusText m;
    const int taken = decode(f, a) + decode(f, b) + decode(f, c) + decode(f, d) + decode(f, e) + decode(f, g) + decode(f, h) +
                      decode(f, i) + decode(f, j) + decode(f, k) + decode(f, l) + decode(f, m);
    if (taken != 1 || l.name.size() > 10 || m.text.size() > 50) std::abort();
  };
  for (size_t i = 1; i < size; i += chunk) parser.feed(data + i, std::min(chunk, size - i), check);
  if (parser.stats().frames != delivered) std::abort();
  return 0;
}
