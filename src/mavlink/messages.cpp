#include "lz/mavlink/messages.hpp"

#include <algorithm>
#include <cstring>
#include <type_traits>

namespace lz::mavlink {
namespace {

bool hostLittleEndian() {
  const uint16_t one = 1;
  uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

// Little-endian field writer and reader, in wire order. The reader never reads past the payload:
// the Parser zero-extends it to max_len, and a shorter one (a caller's own Frame) reads as zeros.
class Writer {
 public:
  explicit Writer(size_t n) { b_.reserve(n); }
  template <class T>
  Writer& put(T v) {
    static_assert(std::is_arithmetic_v<T>, "scalar fields only");
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    // memcpy gives host order; MAVLink is little-endian.
    if (!hostLittleEndian()) std::reverse(raw, raw + sizeof(T));
    b_.insert(b_.end(), raw, raw + sizeof(T));
    return *this;
  }
  Writer& chars(const std::string& s, size_t n) {
    for (size_t i = 0; i < n; ++i) b_.push_back(i < s.size() ? static_cast<uint8_t>(s[i]) : 0);
    return *this;
  }
  std::vector<uint8_t> take() { return std::move(b_); }

 private:
  std::vector<uint8_t> b_;
};

class Reader {
 public:
  explicit Reader(const std::vector<uint8_t>& p) : p_(p) {}
  template <class T>
  T get() {
    uint8_t raw[sizeof(T)] = {};
    for (size_t i = 0; i < sizeof(T); ++i) raw[i] = pos_ + i < p_.size() ? p_[pos_ + i] : 0;
    if (!hostLittleEndian()) std::reverse(raw, raw + sizeof(T));
    pos_ += sizeof(T);
    T v;
    std::memcpy(&v, raw, sizeof(T));
    return v;
  }
  template <class T>
  void get(T& v) { v = get<T>(); }
  std::string chars(size_t n) {
    std::string s;
    for (size_t i = 0; i < n && pos_ + i < p_.size() && p_[pos_ + i] != 0; ++i) s.push_back(static_cast<char>(p_[pos_ + i]));
    pos_ += n;
    return s;
  }

 private:
  const std::vector<uint8_t>& p_;
  size_t pos_ = 0;
};

template <class M>
bool is(const Frame& f) { return f.msgid == M::kId; }

}  // namespace

std::vector<uint8_t> encode(const Heartbeat& m) {
  Writer w(9);
  w.put(m.custom_mode).put(m.type).put(m.autopilot).put(m.base_mode).put(m.system_status).put(m.mavlink_version);
  return w.take();
}
bool decode(const Frame& f, Heartbeat& m) {
  if (!is<Heartbeat>(f)) return false;
  Reader r(f.payload);
  r.get(m.custom_mode), r.get(m.type), r.get(m.autopilot), r.get(m.base_mode), r.get(m.system_status), r.get(m.mavlink_version);
  return true;
}

std::vector<uint8_t> encode(const SystemTime& m) {
  Writer w(12);
  w.put(m.time_unix_usec).put(m.time_boot_ms);
  return w.take();
}
bool decode(const Frame& f, SystemTime& m) {
  if (!is<SystemTime>(f)) return false;
  Reader r(f.payload);
  r.get(m.time_unix_usec), r.get(m.time_boot_ms);
  return true;
}

std::vector<uint8_t> encode(const ScaledImu& m) {
  Writer w(24);
  w.put(m.time_boot_ms).put(m.xacc).put(m.yacc).put(m.zacc).put(m.xgyro).put(m.ygyro).put(m.zgyro);
  w.put(m.xmag).put(m.ymag).put(m.zmag).put(m.temperature);
  return w.take();
}
bool decode(const Frame& f, ScaledImu& m) {
  if (!is<ScaledImu>(f)) return false;
  Reader r(f.payload);
  r.get(m.time_boot_ms), r.get(m.xacc), r.get(m.yacc), r.get(m.zacc), r.get(m.xgyro), r.get(m.ygyro), r.get(m.zgyro);
  r.get(m.xmag), r.get(m.ymag), r.get(m.zmag), r.get(m.temperature);
  return true;
}

std::vector<uint8_t> encode(const AttitudeQuaternion& m) {
  Writer w(48);
  w.put(m.time_boot_ms).put(m.q1).put(m.q2).put(m.q3).put(m.q4).put(m.rollspeed).put(m.pitchspeed).put(m.yawspeed);
  for (float v : m.repr_offset_q) w.put(v);
  return w.take();
}
bool decode(const Frame& f, AttitudeQuaternion& m) {
  if (!is<AttitudeQuaternion>(f)) return false;
  Reader r(f.payload);
  r.get(m.time_boot_ms), r.get(m.q1), r.get(m.q2), r.get(m.q3), r.get(m.q4), r.get(m.rollspeed), r.get(m.pitchspeed),
      r.get(m.yawspeed);
  for (float& v : m.repr_offset_q) r.get(v);
  return true;
}

std::vector<uint8_t> encode(const CommandLong& m) {
  Writer w(33);
  for (float v : m.param) w.put(v);
  w.put(m.command).put(m.target_system).put(m.target_component).put(m.confirmation);
  return w.take();
}
bool decode(const Frame& f, CommandLong& m) {
  if (!is<CommandLong>(f)) return false;
  Reader r(f.payload);
  for (float& v : m.param) r.get(v);
  r.get(m.command), r.get(m.target_system), r.get(m.target_component), r.get(m.confirmation);
  return true;
}

std::vector<uint8_t> encode(const CommandAck& m) {
  Writer w(10);
  w.put(m.command).put(m.result).put(m.progress).put(m.result_param2).put(m.target_system).put(m.target_component);
  return w.take();
}
bool decode(const Frame& f, CommandAck& m) {
  if (!is<CommandAck>(f)) return false;
  Reader r(f.payload);
  r.get(m.command), r.get(m.result), r.get(m.progress), r.get(m.result_param2), r.get(m.target_system),
      r.get(m.target_component);
  return true;
}

std::vector<uint8_t> encode(const HighresImu& m) {
  Writer w(63);
  w.put(m.time_usec).put(m.xacc).put(m.yacc).put(m.zacc).put(m.xgyro).put(m.ygyro).put(m.zgyro);
  w.put(m.xmag).put(m.ymag).put(m.zmag).put(m.abs_pressure).put(m.diff_pressure).put(m.pressure_alt).put(m.temperature);
  w.put(m.fields_updated).put(m.id);
  return w.take();
}
bool decode(const Frame& f, HighresImu& m) {
  if (!is<HighresImu>(f)) return false;
  Reader r(f.payload);
  r.get(m.time_usec), r.get(m.xacc), r.get(m.yacc), r.get(m.zacc), r.get(m.xgyro), r.get(m.ygyro), r.get(m.zgyro);
  r.get(m.xmag), r.get(m.ymag), r.get(m.zmag), r.get(m.abs_pressure), r.get(m.diff_pressure), r.get(m.pressure_alt),
      r.get(m.temperature);
  r.get(m.fields_updated), r.get(m.id);
  return true;
}

std::vector<uint8_t> encode(const Timesync& m) {
  Writer w(18);
  w.put(m.tc1).put(m.ts1).put(m.target_system).put(m.target_component);
  return w.take();
}
bool decode(const Frame& f, Timesync& m) {
  if (!is<Timesync>(f)) return false;
  Reader r(f.payload);
  r.get(m.tc1), r.get(m.ts1), r.get(m.target_system), r.get(m.target_component);
  return true;
}

std::vector<uint8_t> encode(const DistanceSensor& m) {
  Writer w(39);
  w.put(m.time_boot_ms).put(m.min_distance).put(m.max_distance).put(m.current_distance);
  w.put(m.type).put(m.id).put(m.orientation).put(m.covariance).put(m.horizontal_fov).put(m.vertical_fov);
  for (float v : m.quaternion) w.put(v);
  w.put(m.signal_quality);
  return w.take();
}
bool decode(const Frame& f, DistanceSensor& m) {
  if (!is<DistanceSensor>(f)) return false;
  Reader r(f.payload);
  r.get(m.time_boot_ms), r.get(m.min_distance), r.get(m.max_distance), r.get(m.current_distance);
  r.get(m.type), r.get(m.id), r.get(m.orientation), r.get(m.covariance), r.get(m.horizontal_fov), r.get(m.vertical_fov);
  for (float& v : m.quaternion) r.get(v);
  r.get(m.signal_quality);
  return true;
}

std::vector<uint8_t> encode(const Altitude& m) {
  Writer w(32);
  w.put(m.time_usec).put(m.altitude_monotonic).put(m.altitude_amsl).put(m.altitude_local).put(m.altitude_relative);
  w.put(m.altitude_terrain).put(m.bottom_clearance);
  return w.take();
}
bool decode(const Frame& f, Altitude& m) {
  if (!is<Altitude>(f)) return false;
  Reader r(f.payload);
  r.get(m.time_usec), r.get(m.altitude_monotonic), r.get(m.altitude_amsl), r.get(m.altitude_local), r.get(m.altitude_relative);
  r.get(m.altitude_terrain), r.get(m.bottom_clearance);
  return true;
}

std::vector<uint8_t> encode(const NamedValueInt& m) {
  Writer w(18);
  w.put(m.time_boot_ms).put(m.value).chars(m.name, 10);
  return w.take();
}
bool decode(const Frame& f, NamedValueInt& m) {
  if (!is<NamedValueInt>(f)) return false;
  Reader r(f.payload);
  r.get(m.time_boot_ms), r.get(m.value);
  m.name = r.chars(10);
  return true;
}

std::vector<uint8_t> encode(const StatusText& m) {
  Writer w(54);
  w.put(m.severity).chars(m.text, 50).put(m.id).put(m.chunk_seq);
  return w.take();
}
bool decode(const Frame& f, StatusText& m) {
  if (!is<StatusText>(f)) return false;
  Reader r(f.payload);
  r.get(m.severity);
  m.text = r.chars(50);
  r.get(m.id), r.get(m.chunk_seq);
  return true;
}

}  // namespace lz::mavlink
