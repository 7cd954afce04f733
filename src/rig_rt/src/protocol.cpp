#include "rig_rt/protocol.h"

#include <sodium.h>

#include <cstring>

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
    case DecodeStatus::kUnauthenticated:
      return "unauthenticated (protocol v1)";
    case DecodeStatus::kWrongKey:
      return "wrong key id";
    case DecodeStatus::kBadMac:
      return "bad MAC";
  }
  return "unknown";
}

// The payload (bytes 12.. of v1, 44.. of v2). Measurement: controller_time_us u64,
// encoder_counts i32, psi1_raw u16, psi2_raw u16, belt_speed_um_s i32, servo_pulse u16,
// reserved u16 (0), last_command_sequence u32, last_command_heartbeat u64 (36 bytes).
// Command: heartbeat u64, servo_pulse u16, reserved u16 (0) (12 bytes).
namespace {
constexpr std::size_t kMeasBody = 36, kCmdBody = 12;

void putBody(const MeasurementPacket& p, std::uint8_t* o) {
  put64(o + 0, p.controller_time_us);
  put32(o + 8, static_cast<std::uint32_t>(p.encoder_counts));
  put16(o + 12, p.psi1_raw);
  put16(o + 14, p.psi2_raw);
  put32(o + 16, static_cast<std::uint32_t>(p.belt_speed_um_s));
  put16(o + 20, p.servo_pulse);
  put16(o + 22, 0);
  put32(o + 24, p.last_command_sequence);
  put64(o + 28, p.last_command_heartbeat);
}

void getBody(const std::uint8_t* d, MeasurementPacket& out) {
  out.controller_time_us = get64(d + 0);
  out.encoder_counts = static_cast<std::int32_t>(get32(d + 8));
  out.psi1_raw = get16(d + 12);
  out.psi2_raw = get16(d + 14);
  out.belt_speed_um_s = static_cast<std::int32_t>(get32(d + 16));
  out.servo_pulse = get16(d + 20);
  out.last_command_sequence = get32(d + 24);
  out.last_command_heartbeat = get64(d + 28);
}

void putBody(const CommandPacket& p, std::uint8_t* o) {
  put64(o + 0, p.heartbeat);
  put16(o + 8, p.servo_pulse);
  put16(o + 10, 0);
}

void getBody(const std::uint8_t* d, CommandPacket& out) {
  out.heartbeat = get64(d + 0);
  out.servo_pulse = get16(d + 8);
}

std::uint16_t& bits(MeasurementPacket& p) { return p.status; }
std::uint16_t& bits(CommandPacket& p) { return p.flags; }
std::uint16_t bits(const MeasurementPacket& p) { return p.status; }
std::uint16_t bits(const CommandPacket& p) { return p.flags; }

template <class P>
struct Kind;
template <>
struct Kind<MeasurementPacket> {
  static constexpr std::uint32_t magic = kMeasurementMagic;
  static constexpr std::size_t v1 = kMeasurementSize, v2 = kMeasurementSizeV2;
};
template <>
struct Kind<CommandPacket> {
  static constexpr std::uint32_t magic = kCommandMagic;
  static constexpr std::size_t v1 = kCommandSize, v2 = kCommandSizeV2;
};

// Version 1: 0 magic u32, 4 version u16, 6 status/flags u16, 8 sequence u32, 12 payload,
// then crc32 u32 over every byte before it (52 and 28 bytes).
template <class P>
void encodeV1(const P& p, std::uint8_t* o) {
  constexpr std::size_t n = Kind<P>::v1;
  put32(o + 0, Kind<P>::magic);
  put16(o + 4, kProtocolVersion);
  put16(o + 6, bits(p));
  put32(o + 8, p.sequence);
  putBody(p, o + 12);
  put32(o + n - 4, crc32(o, n - 4));
}

// Size, magic, version, CRC of a v1 packet.
template <class P>
DecodeStatus checkV1(const std::uint8_t* d, std::size_t n) {
  if (d == nullptr || n != Kind<P>::v1) return DecodeStatus::kWrongSize;
  if (get32(d) != Kind<P>::magic) return DecodeStatus::kWrongMagic;
  if (get16(d + 4) != kProtocolVersion) return DecodeStatus::kWrongVersion;
  if (get32(d + n - 4) != crc32(d, n - 4)) return DecodeStatus::kBadCrc;
  return DecodeStatus::kOk;
}

template <class P>
DecodeStatus decodeV1(const std::uint8_t* d, std::size_t n, P& out) {
  const DecodeStatus s = checkV1<P>(d, n);
  if (s != DecodeStatus::kOk) return s;
  bits(out) = get16(d + 6);
  out.sequence = get32(d + 8);
  getBody(d + 12, out);
  return s;
}

// Version 2: 0 magic u32, 4 version u16 (2), 6 status/flags u16, 8 key id [4], 12 session u64,
// 20 counter u64, 28 challenge u64, 36 echo u64, 44 payload, then the 16-byte MAC.
template <class P>
void encodeV2Impl(const P& p, const AuthFields& a, const LinkKey& key, std::uint8_t* o) {
  constexpr std::size_t n = Kind<P>::v2;
  put32(o + 0, Kind<P>::magic);
  put16(o + 4, kProtocolVersion2);
  put16(o + 6, bits(p));
  std::memcpy(o + 8, a.key_id.data(), kKeyIdBytes);
  put64(o + 12, a.session);
  put64(o + 20, a.counter);
  put64(o + 28, a.challenge);
  put64(o + 36, a.echo);
  putBody(p, o + kAuthHeaderSize);
  macTag(key, o, n - kMacBytes, o + n - kMacBytes);
}

template <class P>
DecodeStatus decodeV2Impl(const std::uint8_t* d, std::size_t n, const LinkKey& key, P& out,
                          AuthFields& a) {
  if (d != nullptr && n == Kind<P>::v1 && checkV1<P>(d, n) == DecodeStatus::kOk)
    return DecodeStatus::kUnauthenticated;
  if (d == nullptr || n != Kind<P>::v2) return DecodeStatus::kWrongSize;
  if (get32(d) != Kind<P>::magic) return DecodeStatus::kWrongMagic;
  if (get16(d + 4) != kProtocolVersion2) return DecodeStatus::kWrongVersion;
  if (std::memcmp(d + 8, key.id.data(), kKeyIdBytes) != 0) return DecodeStatus::kWrongKey;
  std::uint8_t tag[kMacBytes];
  macTag(key, d, n - kMacBytes, tag);
  if (sodium_memcmp(tag, d + n - kMacBytes, kMacBytes) != 0) return DecodeStatus::kBadMac;
  bits(out) = get16(d + 6);
  std::memcpy(a.key_id.data(), d + 8, kKeyIdBytes);
  a.session = get64(d + 12);
  a.counter = get64(d + 20);
  a.challenge = get64(d + 28);
  a.echo = get64(d + 36);
  out.sequence = static_cast<std::uint32_t>(a.counter);
  getBody(d + kAuthHeaderSize, out);
  return DecodeStatus::kOk;
}
static_assert(kAuthHeaderSize + kMeasBody + kMacBytes == kMeasurementSizeV2, "layout");
static_assert(kAuthHeaderSize + kCmdBody + kMacBytes == kCommandSizeV2, "layout");
static_assert(12 + kMeasBody + 4 == kMeasurementSize && 12 + kCmdBody + 4 == kCommandSize, "v1");
}  // namespace

void macTag(const LinkKey& key, const std::uint8_t* data, std::size_t n, std::uint8_t* tag) {
  std::uint8_t full[crypto_auth_hmacsha256_BYTES];
  crypto_auth_hmacsha256_state st;
  std::memcpy(&st, key.hmac.data(), sizeof st);  // = crypto_auth_hmacsha256_init(key)
  crypto_auth_hmacsha256_update(&st, data, n);
  crypto_auth_hmacsha256_final(&st, full);
  std::memcpy(tag, full, kMacBytes);
}

void encode(const MeasurementPacket& p, std::uint8_t* o) { encodeV1(p, o); }
void encode(const CommandPacket& p, std::uint8_t* o) { encodeV1(p, o); }
DecodeStatus decode(const std::uint8_t* d, std::size_t n, MeasurementPacket& out) {
  return decodeV1(d, n, out);
}
DecodeStatus decode(const std::uint8_t* d, std::size_t n, CommandPacket& out) {
  return decodeV1(d, n, out);
}
void encodeV2(const MeasurementPacket& p, const AuthFields& a, const LinkKey& key,
              std::uint8_t* o) {
  encodeV2Impl(p, a, key, o);
}
void encodeV2(const CommandPacket& p, const AuthFields& a, const LinkKey& key, std::uint8_t* o) {
  encodeV2Impl(p, a, key, o);
}
DecodeStatus decodeV2(const std::uint8_t* d, std::size_t n, const LinkKey& key,
                      MeasurementPacket& out, AuthFields& a) {
  return decodeV2Impl(d, n, key, out, a);
}
DecodeStatus decodeV2(const std::uint8_t* d, std::size_t n, const LinkKey& key, CommandPacket& out,
                      AuthFields& a) {
  return decodeV2Impl(d, n, key, out, a);
}

}  // namespace rig_rt
