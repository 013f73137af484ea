#pragma once
// MAVLink v2 framing: the X.25 checksum with each message's CRC_EXTRA,
// frame encoding with v2's trailing-zero payload truncation, and a streaming parser that counts and
// skips garbage, bad checksums and unknown message ids. Table-driven: the messages the pipeline
// reads or sends (CRC_EXTRA and lengths as in the official common.xml, cross-checked against
// node-mavlink's tables). No I/O and no threads: one Parser per byte stream, not thread-safe.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace lz::mavlink {

constexpr uint8_t kStxV2 = 0xFD;
constexpr size_t kHeaderV2 = 10;     ///< STX, len, incompat, compat, seq, sysid, compid, msgid (3)
constexpr size_t kSignatureLen = 13;  ///< present when incompat_flags & 1
constexpr uint8_t kIncompatSigned = 0x01;

/// CRC-16/MCRF4XX (MAVLink's X.25 accumulate), continuing from crc.
uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF);

struct MessageInfo {
  uint32_t id;
  uint8_t crc_extra;
  uint8_t min_len;  ///< the payload without extension fields
  uint8_t max_len;  ///< with every extension field
  const char* name;
};

/// The table entry for a message id; nullptr = not one this endpoint knows.
const MessageInfo* messageInfo(uint32_t id);

struct Frame {
  uint8_t seq = 0, sysid = 0, compid = 0;
  uint32_t msgid = 0;
  bool signed_frame = false;      ///< a signature was present (parsed, not verified)
  std::vector<uint8_t> payload;   ///< zero-extended to the message's max_len (v2 truncates trailing zeros)
};

/// One v2 frame: trailing zero bytes of the payload dropped (at least one byte kept). Throws
/// std::invalid_argument for an unknown id or a payload longer than the message's max_len.
std::vector<uint8_t> encodeFrame(uint32_t msgid, const uint8_t* payload, size_t len, uint8_t seq, uint8_t sysid,
                                 uint8_t compid);

/// Streaming parser: feed() any chunks of a byte stream; complete, checksum-valid frames of known
/// messages go to the callback, in order. Everything else is counted and skipped, resynchronising on
/// the next STX. Never reads past what it was given; keeps at most one frame's bytes between calls.
class Parser {
 public:
  struct Stats {
    uint64_t frames = 0;         ///< delivered
    uint64_t garbage_bytes = 0;  ///< bytes skipped while looking for a frame start
    uint64_t bad_crc = 0;        ///< frames of known messages whose checksum failed
    uint64_t unknown_id = 0;     ///< frame starts with a message id not in the table (its checksum needs the
                                 ///< id's CRC_EXTRA, so only the STX is skipped; the rest counts as garbage)
    uint64_t bad_length = 0;     ///< known messages with a payload longer than their max_len
  };
  using Sink = std::function<void(const Frame&)>;

  void feed(const uint8_t* data, size_t n, const Sink& sink);
  const Stats& stats() const { return stats_; }

 private:
  std::vector<uint8_t> buf_;  // bytes not yet consumed: starts at an STX, or empty
  Stats stats_;
};

}  // namespace lz::mavlink
