#pragma once
// The MAVLink messages the autopilot link reads and sends, as plain structs, with their payload
// encoding (little-endian, fields in common.xml's wire order: largest type first) and decoding.
// Field names and units follow common.xml. Each struct's kId is its message id; encode() returns the
// untruncated payload (encodeFrame() truncates), decode() reads a Frame whose payload the Parser
// zero-extended to the message's max_len. decode() returns false when the frame holds another
// message. No state, thread-safe.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lz/mavlink/frame.hpp"

namespace lz::mavlink {

// Enumerations used here (common.xml / minimal.xml).
constexpr uint8_t kMavTypeOnboardController = 18;  ///< MAV_TYPE_ONBOARD_CONTROLLER
constexpr uint8_t kMavAutopilotInvalid = 8;        ///< MAV_AUTOPILOT_INVALID: not an autopilot
constexpr uint8_t kMavStateActive = 4;             ///< MAV_STATE_ACTIVE
constexpr uint8_t kMavStateCritical = 5;           ///< MAV_STATE_CRITICAL
constexpr uint16_t kMavCmdDoPauseContinue = 193;   ///< MAV_CMD_DO_PAUSE_CONTINUE (param1 0 = hold)
constexpr uint8_t kMavResultAccepted = 0;          ///< MAV_RESULT_ACCEPTED
constexpr uint8_t kMavResultTemporarilyRejected = 1;  ///< MAV_RESULT_TEMPORARILY_REJECTED
constexpr uint8_t kMavResultInProgress = 5;        ///< MAV_RESULT_IN_PROGRESS
constexpr uint8_t kSeverityWarning = 4, kSeverityNotice = 5, kSeverityInfo = 6;  ///< MAV_SEVERITY

struct Heartbeat {
  static constexpr uint32_t kId = 0;
  uint32_t custom_mode = 0;
  uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0, mavlink_version = 3;
};

struct SystemTime {
  static constexpr uint32_t kId = 2;
  uint64_t time_unix_usec = 0;
  uint32_t time_boot_ms = 0;
};

/// Scaled IMU: acceleration in mG, rates in mrad/s.
struct ScaledImu {
  static constexpr uint32_t kId = 26;
  uint32_t time_boot_ms = 0;
  int16_t xacc = 0, yacc = 0, zacc = 0, xgyro = 0, ygyro = 0, zgyro = 0, xmag = 0, ymag = 0, zmag = 0;
  int16_t temperature = 0;  ///< cdegC (extension)
};

/// Attitude (w, x, y, z) of the body (FRD) in the local NED frame.
struct AttitudeQuaternion {
  static constexpr uint32_t kId = 31;
  uint32_t time_boot_ms = 0;
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 4> repr_offset_q{};  ///< extension
};

struct CommandLong {
  static constexpr uint32_t kId = 76;
  std::array<float, 7> param{};
  uint16_t command = 0;
  uint8_t target_system = 0, target_component = 0, confirmation = 0;
};

struct CommandAck {
  static constexpr uint32_t kId = 77;
  uint16_t command = 0;
  uint8_t result = 0;
  uint8_t progress = 0;              ///< extension
  int32_t result_param2 = 0;         ///< extension
  uint8_t target_system = 0, target_component = 0;  ///< extension
};

/// High-resolution IMU: m/s^2, rad/s, body frame (FRD on PX4 and ArduPilot).
struct HighresImu {
  static constexpr uint32_t kId = 105;
  uint64_t time_usec = 0;
  float xacc = 0, yacc = 0, zacc = 0, xgyro = 0, ygyro = 0, zgyro = 0, xmag = 0, ymag = 0, zmag = 0;
  float abs_pressure = 0, diff_pressure = 0, pressure_alt = 0, temperature = 0;
  uint16_t fields_updated = 0;
  uint8_t id = 0;  ///< extension
};

/// TIMESYNC: a request has tc1 = 0 and ts1 = the sender's time (ns); the reply echoes ts1 and sets tc1.
struct Timesync {
  static constexpr uint32_t kId = 111;
  int64_t tc1 = 0, ts1 = 0;
  uint8_t target_system = 0, target_component = 0;  ///< extension
};

struct DistanceSensor {
  static constexpr uint32_t kId = 132;
  uint32_t time_boot_ms = 0;
  uint16_t min_distance = 0, max_distance = 0, current_distance = 0;  ///< cm
  uint8_t type = 0, id = 0, orientation = 0, covariance = 0;  ///< orientation 25 = MAV_SENSOR_ROTATION_PITCH_270 (down)
  float horizontal_fov = 0, vertical_fov = 0;  ///< extension
  std::array<float, 4> quaternion{};           ///< extension
  uint8_t signal_quality = 0;                  ///< extension
};

struct Altitude {
  static constexpr uint32_t kId = 141;
  uint64_t time_usec = 0;
  float altitude_monotonic = 0, altitude_amsl = 0, altitude_local = 0, altitude_relative = 0, altitude_terrain = 0;
  float bottom_clearance = 0;  ///< m above the ground below (NaN or negative = unknown)
};

struct NamedValueInt {
  static constexpr uint32_t kId = 252;
  uint32_t time_boot_ms = 0;
  int32_t value = 0;
  std::string name;  ///< at most 10 characters
};

struct StatusText {
  static constexpr uint32_t kId = 253;
  uint8_t severity = kSeverityInfo;
  std::string text;  ///< at most 50 characters (longer is cut)
  uint16_t id = 0;
  uint8_t chunk_seq = 0;
};

std::vector<uint8_t> encode(const Heartbeat& m);
std::vector<uint8_t> encode(const SystemTime& m);
std::vector<uint8_t> encode(const ScaledImu& m);
std::vector<uint8_t> encode(const AttitudeQuaternion& m);
std::vector<uint8_t> encode(const CommandLong& m);
std::vector<uint8_t> encode(const CommandAck& m);
std::vector<uint8_t> encode(const HighresImu& m);
std::vector<uint8_t> encode(const Timesync& m);
std::vector<uint8_t> encode(const DistanceSensor& m);
std::vector<uint8_t> encode(const Altitude& m);
std::vector<uint8_t> encode(const NamedValueInt& m);
std::vector<uint8_t> encode(const StatusText& m);

bool decode(const Frame& f, Heartbeat& m);
bool decode(const Frame& f, SystemTime& m);
bool decode(const Frame& f, ScaledImu& m);
bool decode(const Frame& f, AttitudeQuaternion& m);
bool decode(const Frame& f, CommandLong& m);
bool decode(const Frame& f, CommandAck& m);
bool decode(const Frame& f, HighresImu& m);
bool decode(const Frame& f, Timesync& m);
bool decode(const Frame& f, DistanceSensor& m);
bool decode(const Frame& f, Altitude& m);
bool decode(const Frame& f, NamedValueInt& m);
bool decode(const Frame& f, StatusText& m);

/// One v2 frame of a message (encode + encodeFrame).
template <class M>
std::vector<uint8_t> frameOf(const M& m, uint8_t seq, uint8_t sysid, uint8_t compid) {
  const std::vector<uint8_t> p = encode(m);
  return encodeFrame(M::kId, p.data(), p.size(), seq, sysid, compid);
}

}  // namespace lz::mavlink
