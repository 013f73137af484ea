#include "lz/mavlink/frame.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lz::mavlink {

namespace {

// id, CRC_EXTRA, base length, length with extensions (common.xml; node-mavlink 2.3.0 agrees).
constexpr MessageInfo kMessages[] = {
    {0, 50, 9, 9, "HEARTBEAT"},
    {2, 137, 12, 12, "SYSTEM_TIME"},
    {26, 170, 22, 24, "SCALED_IMU"},
    {31, 246, 32, 48, "ATTITUDE_QUATERNION"},
    {76, 152, 33, 33, "COMMAND_LONG"},
    {77, 143, 3, 10, "COMMAND_ACK"},
    {105, 93, 62, 63, "HIGHRES_IMU"},
    {111, 34, 16, 18, "TIMESYNC"},
    {132, 85, 14, 39, "DISTANCE_SENSOR"},
    {141, 47, 32, 32, "ALTITUDE"},
    {252, 44, 18, 18, "NAMED_VALUE_INT"},
    {253, 83, 51, 54, "STATUSTEXT"},
};

uint16_t frameCrc(const uint8_t* frame, size_t len, uint8_t crc_extra) {
  // Over everything after STX up to the payload's end, then the message's CRC_EXTRA byte.
  uint16_t crc = crc16(frame + 1, kHeaderV2 - 1 + len);
  return crc16(&crc_extra, 1, crc);
}

}  // namespace

uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc) {
  for (size_t i = 0; i < n; ++i) {
    uint8_t tmp = static_cast<uint8_t>(data[i] ^ static_cast<uint8_t>(crc & 0xFF));
    tmp = static_cast<uint8_t>(tmp ^ static_cast<uint8_t>(tmp << 4));
    crc = static_cast<uint16_t>((crc >> 8) ^ (static_cast<uint16_t>(tmp) << 8) ^ (static_cast<uint16_t>(tmp) << 3) ^
                                (tmp >> 4));
  }
  return crc;
}

const MessageInfo* messageInfo(uint32_t id) {
  for (const auto& m : kMessages)
    if (m.id == id) return &m;
  return nullptr;
}

std::vector<uint8_t> encodeFrame(uint32_t msgid, const uint8_t* payload, size_t len, uint8_t seq, uint8_t sysid,
                                 uint8_t compid) {
  const MessageInfo* info = messageInfo(msgid);
  if (!info) throw std::invalid_argument("mavlink: no table entry for message id " + std::to_string(msgid));
  if (len > info->max_len) {
    throw std::invalid_argument(std::string("mavlink: ") + info->name + " payload of " + std::to_string(len) +
                                " bytes, at most " + std::to_string(info->max_len));
  }
  size_t n = len;
  while (n > 1 && payload[n - 1] == 0) --n;  // v2: trailing zeros are not sent
  std::vector<uint8_t> f(kHeaderV2 + n + 2);
  f[0] = kStxV2;
  f[1] = static_cast<uint8_t>(n);
  f[2] = 0;  // incompat flags: unsigned
  f[3] = 0;
  f[4] = seq;
  f[5] = sysid;
  f[6] = compid;
  f[7] = static_cast<uint8_t>(msgid & 0xFF);
  f[8] = static_cast<uint8_t>((msgid >> 8) & 0xFF);
  f[9] = static_cast<uint8_t>((msgid >> 16) & 0xFF);
  std::copy(payload, payload + n, f.begin() + kHeaderV2);
  const uint16_t crc = frameCrc(f.data(), n, info->crc_extra);
  f[kHeaderV2 + n] = static_cast<uint8_t>(crc & 0xFF);
  f[kHeaderV2 + n + 1] = static_cast<uint8_t>(crc >> 8);
  return f;
}

void Parser::feed(const uint8_t* data, size_t n, const Sink& sink) {
  buf_.insert(buf_.end(), data, data + n);
  size_t pos = 0;
  while (pos < buf_.size()) {
    if (buf_[pos] != kStxV2) {
      ++stats_.garbage_bytes;
      ++pos;
      continue;
    }
    if (buf_.size() - pos < kHeaderV2) break;  // wait for the header
    const uint8_t len = buf_[pos + 1];
    const uint8_t incompat = buf_[pos + 2];
    const bool is_signed = (incompat & kIncompatSigned) != 0;
    if ((incompat & ~kIncompatSigned) != 0) {  // an incompatibility flag we do not understand
      ++stats_.garbage_bytes;
      ++pos;
      continue;
    }
    const size_t total = kHeaderV2 + len + 2 + (is_signed ? kSignatureLen : 0);
    if (buf_.size() - pos < total) break;  // wait for the rest of the frame
    const uint8_t* f = buf_.data() + pos;
    const uint32_t msgid = static_cast<uint32_t>(f[7]) | (static_cast<uint32_t>(f[8]) << 8) | (static_cast<uint32_t>(f[9]) << 16);
    const MessageInfo* info = messageInfo(msgid);
    if (!info) {
      // Its checksum cannot be checked without its CRC_EXTRA: skip only the STX, so that a false
      // start inside garbage does not swallow a real frame behind it.
      ++stats_.unknown_id;
      ++pos;
      continue;
    }
    const uint16_t got = static_cast<uint16_t>(f[kHeaderV2 + len] | (f[kHeaderV2 + len + 1] << 8));
    if (frameCrc(f, len, info->crc_extra) != got) {
      ++stats_.bad_crc;
      ++pos;  // resynchronise from the next byte
      continue;
    }
    if (len > info->max_len) {
      ++stats_.bad_length;
      pos += total;
      continue;
    }
    Frame fr;
    fr.seq = f[4];
    fr.sysid = f[5];
    fr.compid = f[6];
    fr.msgid = msgid;
    fr.signed_frame = is_signed;
    fr.payload.assign(info->max_len, 0);
    std::copy(f + kHeaderV2, f + kHeaderV2 + len, fr.payload.begin());
    ++stats_.frames;
    pos += total;
    sink(fr);
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<ptrdiff_t>(pos));
}

}  // namespace lz::mavlink
