// Wire protocol between the rig's real-time controller (rig_rt on the NI cRIO, or with its
// simulated rig) and the ROS computer. Specification: rig_rt/doc/protocol.md (keep the
// two in step).
//
// UDP datagrams, one packet per datagram, little-endian, fixed layout, no padding.
// - Version 1 (unauthenticated, only with allow_unauthenticated): CRC-32 (crc32.h) over every
//   byte before the CRC field; decode checks size, magic, version and CRC.
// - Version 2 (the default): key id, the sender's session id, a 64-bit counter, the sender's
//   challenge and the echo of the peer's, then the v1 payload, then HMAC-SHA-256 (libsodium)
//   truncated to 16 bytes over every byte before it, compared in constant time. decodeV2 checks
//   size, magic, version, key id and MAC. Replay and session rules: secure_link.h.
// Encoding and decoding never allocate.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rig_rt/link_key.h"

namespace rig_rt {

constexpr std::uint16_t kProtocolVersion = 1;
constexpr std::uint32_t kMeasurementMagic = 0x4D475254u;  // bytes "TRGM" on the wire
constexpr std::uint32_t kCommandMagic = 0x43475254u;      // bytes "TRGC" on the wire
constexpr std::size_t kMeasurementSize = 52;              // [bytes]
constexpr std::size_t kCommandSize = 28;                  // [bytes]
constexpr std::size_t kMaxDatagram = 1500;                // receive buffer size [bytes]
constexpr std::uint16_t kProtocolVersion2 = 2;
constexpr std::size_t kMacBytes = 16;           // truncated HMAC-SHA-256 [bytes]
constexpr std::size_t kAuthHeaderSize = 44;     // v2 bytes before the payload [bytes]
constexpr std::size_t kMeasurementSizeV2 = 96;  // [bytes]
constexpr std::size_t kCommandSizeV2 = 72;      // [bytes]
constexpr std::size_t kMaxPacketSize = 96;      // largest packet of either version [bytes]

// Status bits of a measurement packet.
enum MeasurementStatus : std::uint16_t {
  kStatusEstop = 1u << 0,         // hardware e-stop pressed or e-stop requested by the PC
  kStatusServoFault = 1u << 1,    // servo driver reports a fault
  kStatusArmed = 1u << 2,         // controller applies the PC's setpoint
  kStatusCmdWatchdog = 1u << 3,   // controller's own command watchdog tripped (neutral)
  kStatusEncoderFault = 1u << 4,  // linear encoder fault
  kStatusAngleFault = 1u << 5,    // a rotary angle sensor reports a fault
};

// Flag bits of a command packet.
enum CommandFlags : std::uint16_t {
  kFlagArm = 1u << 0,    // apply servo_pulse; without it the controller holds neutral
  kFlagEstop = 1u << 1,  // e-stop requested by the PC: controller disarms and holds neutral
};

// Controller -> PC, every sample of the controller.
struct MeasurementPacket {
  std::uint16_t status = 0;              // MeasurementStatus bits
  std::uint32_t sequence = 0;            // +1 per packet sent, wraps
  std::uint64_t controller_time_us = 0;  // controller clock at the sample [us]
  std::int32_t encoder_counts = 0;       // linear encoder (lateral position Y) [counts]
  std::uint16_t psi1_raw = 0;            // rotary sensor, car yaw [counts, 0..counts_per_rev-1]
  std::uint16_t psi2_raw = 0;            // rotary sensor, hitch angle [counts]
  std::int32_t belt_speed_um_s = 0;  // treadmill belt speed, + moves toward the car's front [um/s]
  std::uint16_t servo_pulse = 0;     // servo pulse currently applied [0.1 us]
  std::uint32_t last_command_sequence = 0;   // sequence of the newest command accepted
  std::uint64_t last_command_heartbeat = 0;  // heartbeat of that command, echoed unchanged
};

// PC -> controller.
struct CommandPacket {
  std::uint16_t flags = 0;        // CommandFlags bits
  std::uint32_t sequence = 0;     // +1 per packet sent, wraps
  std::uint64_t heartbeat = 0;    // PC monotonic send time [us]; echoed for the latency
  std::uint16_t servo_pulse = 0;  // servo setpoint [0.1 us]
};

// kUnauthenticated: a well-formed v1 packet at a v2 endpoint. kWrongKey: a v2 packet with
// another key id. kBadMac: the right key id, the MAC does not verify.
enum class DecodeStatus {
  kOk = 0,
  kWrongSize,
  kWrongMagic,
  kWrongVersion,
  kBadCrc,
  kUnauthenticated,
  kWrongKey,
  kBadMac
};
const char* toString(DecodeStatus s);

// The v2 fields before the payload (after magic, version and status/flags).
struct AuthFields {
  KeyId key_id{};
  std::uint64_t session = 0;    // the sender's random session id (new at every start)
  std::uint64_t counter = 0;    // +1 per packet the sender sends in this session, from 1
  std::uint64_t challenge = 0;  // the sender's current challenge to the peer (random)
  std::uint64_t echo = 0;       // the newest challenge the sender received from the peer, 0: none
};

// Write exactly kMeasurementSize / kCommandSize bytes to out (which must hold that many).
void encode(const MeasurementPacket& p, std::uint8_t* out);
void encode(const CommandPacket& p, std::uint8_t* out);

// Decode n bytes. On anything but kOk, out is left unchanged.
DecodeStatus decode(const std::uint8_t* data, std::size_t n, MeasurementPacket& out);
DecodeStatus decode(const std::uint8_t* data, std::size_t n, CommandPacket& out);

// Version 2: writes kMeasurementSizeV2 / kCommandSizeV2 bytes, the MAC under key last. The
// packet's sequence field is not sent (decodeV2 sets it to the low 32 bits of the counter).
void encodeV2(const MeasurementPacket& p, const AuthFields& a, const LinkKey& key,
              std::uint8_t* out);
void encodeV2(const CommandPacket& p, const AuthFields& a, const LinkKey& key, std::uint8_t* out);
// Checks size (a v1 packet gives kUnauthenticated), magic, version, key id, then the MAC in
// constant time. On anything but kOk, out and a are left unchanged.
DecodeStatus decodeV2(const std::uint8_t* data, std::size_t n, const LinkKey& key,
                      MeasurementPacket& out, AuthFields& a);
DecodeStatus decodeV2(const std::uint8_t* data, std::size_t n, const LinkKey& key,
                      CommandPacket& out, AuthFields& a);
// The 16-byte tag of bytes [0, n): HMAC-SHA-256 under key, first 16 bytes.
void macTag(const LinkKey& key, const std::uint8_t* data, std::size_t n, std::uint8_t* tag);

// Little-endian helpers (exposed for tests and the fuzzer).
namespace wire {
inline void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void put64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint16_t get16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
inline std::uint64_t get64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
}  // namespace wire

}  // namespace rig_rt
