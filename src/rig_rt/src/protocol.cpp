#include "rig_rt/protocol.h"

#include "rig_rt/crc32.h"

namespace rig_rt {

using namespace wire;

const char* toString(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kWrongSize:
      return "wrong size";
    case DecodeStatus::kWrongMagic:
      return "wrong magic";
    case DecodeStatus::kWrongVersion:
      return "wrong version";
    case DecodeStatus::kBadCrc:
      return "bad CRC";
  }
  return "unknown";
}

// Measurement layout (offsets in bytes): 0 magic u32, 4 version u16, 6 status u16, 8 sequence
// u32, 12 controller_time_us u64, 20 encoder_counts i32, 24 psi1_raw u16, 26 psi2_raw u16,
// 28 belt_speed_um_s i32, 32 servo_pulse u16, 34 reserved u16 (0), 36 last_command_sequence u32,
// 40 last_command_heartbeat u64, 48 crc32 u32.
void encode(const MeasurementPacket& p, std::uint8_t* o) {
  put32(o + 0, kMeasurementMagic);
  put16(o + 4, kProtocolVersion);
  put16(o + 6, p.status);
  put32(o + 8, p.sequence);
  put64(o + 12, p.controller_time_us);
  put32(o + 20, static_cast<std::uint32_t>(p.encoder_counts));
  put16(o + 24, p.psi1_raw);
  put16(o + 26, p.psi2_raw);
  put32(o + 28, static_cast<std::uint32_t>(p.belt_speed_um_s));
  put16(o + 32, p.servo_pulse);
  put16(o + 34, 0);
  put32(o + 36, p.last_command_sequence);
  put64(o + 40, p.last_command_heartbeat);
  put32(o + 48, crc32(o, 48));
}

// Command layout: 0 magic u32, 4 version u16, 6 flags u16, 8 sequence u32, 12 heartbeat u64,
// 20 servo_pulse u16, 22 reserved u16 (0), 24 crc32 u32.
void encode(const CommandPacket& p, std::uint8_t* o) {
  put32(o + 0, kCommandMagic);
  put16(o + 4, kProtocolVersion);
  put16(o + 6, p.flags);
  put32(o + 8, p.sequence);
  put64(o + 12, p.heartbeat);
  put16(o + 20, p.servo_pulse);
  put16(o + 22, 0);
  put32(o + 24, crc32(o, 24));
}

namespace {
DecodeStatus checkFrame(const std::uint8_t* d, std::size_t n, std::size_t size,
                        std::uint32_t magic) {
  if (d == nullptr || n != size) return DecodeStatus::kWrongSize;
  if (get32(d) != magic) return DecodeStatus::kWrongMagic;
  if (get16(d + 4) != kProtocolVersion) return DecodeStatus::kWrongVersion;
  if (get32(d + size - 4) != crc32(d, size - 4)) return DecodeStatus::kBadCrc;
  return DecodeStatus::kOk;
}
}  // namespace

DecodeStatus decode(const std::uint8_t* d, std::size_t n, MeasurementPacket& out) {
  const DecodeStatus s = checkFrame(d, n, kMeasurementSize, kMeasurementMagic);
  if (s != DecodeStatus::kOk) return s;
  out.status = get16(d + 6);
  out.sequence = get32(d + 8);
  out.controller_time_us = get64(d + 12);
  out.encoder_counts = static_cast<std::int32_t>(get32(d + 20));
  out.psi1_raw = get16(d + 24);
  out.psi2_raw = get16(d + 26);
  out.belt_speed_um_s = static_cast<std::int32_t>(get32(d + 28));
  out.servo_pulse = get16(d + 32);
  out.last_command_sequence = get32(d + 36);
  out.last_command_heartbeat = get64(d + 40);
  return s;
}

DecodeStatus decode(const std::uint8_t* d, std::size_t n, CommandPacket& out) {
  const DecodeStatus s = checkFrame(d, n, kCommandSize, kCommandMagic);
  if (s != DecodeStatus::kOk) return s;
  out.flags = get16(d + 6);
  out.sequence = get32(d + 8);
  out.heartbeat = get64(d + 12);
  out.servo_pulse = get16(d + 20);
  return s;
}

}  // namespace rig_rt
