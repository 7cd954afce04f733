// Wire protocol between the rig's real-time controller (NI cRIO, or rig_emulator) and the ROS
// computer, version 1. Specification: doc/protocol.md (keep the two in step).
//
// UDP datagrams, one packet per datagram, little-endian, fixed layout, no padding, CRC-32 (see
// crc32.h) over every byte before the CRC field. Encoding and decoding never allocate; decode
// checks, in this order, size, magic, version and CRC and reports the first failure.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rig_rt {

constexpr std::uint16_t kProtocolVersion = 1;
constexpr std::uint32_t kMeasurementMagic = 0x4D475254u;  // bytes "TRGM" on the wire
constexpr std::uint32_t kCommandMagic = 0x43475254u;      // bytes "TRGC" on the wire
constexpr std::size_t kMeasurementSize = 52;              // [bytes]
constexpr std::size_t kCommandSize = 28;                  // [bytes]
constexpr std::size_t kMaxDatagram = 1500;                // receive buffer size [bytes]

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

enum class DecodeStatus { kOk = 0, kWrongSize, kWrongMagic, kWrongVersion, kBadCrc };
const char* toString(DecodeStatus s);

// Write exactly kMeasurementSize / kCommandSize bytes to out (which must hold that many).
void encode(const MeasurementPacket& p, std::uint8_t* out);
void encode(const CommandPacket& p, std::uint8_t* out);

// Decode n bytes. On anything but kOk, out is left unchanged.
DecodeStatus decode(const std::uint8_t* data, std::size_t n, MeasurementPacket& out);
DecodeStatus decode(const std::uint8_t* data, std::size_t n, CommandPacket& out);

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
