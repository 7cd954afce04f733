// Codec: CRC-32 check value, layout, round trips, and every rejection.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "rig_rt/crc32.h"
#include "rig_rt/protocol.h"

using namespace rig_rt;

namespace {
MeasurementPacket sampleMeasurement() {
  MeasurementPacket p;
  p.status = kStatusArmed | kStatusServoFault;
  p.sequence = 0xFEDCBA98u;
  p.controller_time_us = 0x0123456789ABCDEFull;
  p.encoder_counts = -123456;
  p.psi1_raw = 16383;
  p.psi2_raw = 7;
  p.belt_speed_um_s = -300000;
  p.servo_pulse = 15000;
  p.last_command_sequence = 42;
  p.last_command_heartbeat = 0xFFFFFFFFFFFFFFF0ull;
  return p;
}
CommandPacket sampleCommand() {
  CommandPacket c;
  c.flags = kFlagArm;
  c.sequence = 0xFFFFFFFFu;
  c.heartbeat = 1234567890123ull;
  c.servo_pulse = 18000;
  return c;
}
}  // namespace

TEST(Crc32, StandardCheckValue) {
  const char* s = "123456789";  // CRC-32/ISO-HDLC check value from the CRC catalogue
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926u);
  EXPECT_EQ(crc32(nullptr, 0), 0u);
}

TEST(Protocol, MagicReadsAsAsciiOnTheWire) {
  std::uint8_t b[kMeasurementSize];
  encode(sampleMeasurement(), b);
  EXPECT_EQ(0, std::memcmp(b, "TRGM", 4));
  std::uint8_t c[kCommandSize];
  encode(sampleCommand(), c);
  EXPECT_EQ(0, std::memcmp(c, "TRGC", 4));
}

TEST(Protocol, MeasurementLayoutIsLittleEndianAtDocumentedOffsets) {
  std::uint8_t b[kMeasurementSize];
  encode(sampleMeasurement(), b);
  EXPECT_EQ(b[4], 1);  // version 1, low byte first
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[6], kStatusArmed | kStatusServoFault);
  // sequence 0xFEDCBA98 at 8: 98 BA DC FE
  EXPECT_EQ(b[8], 0x98);
  EXPECT_EQ(b[11], 0xFE);
  EXPECT_EQ(b[12], 0xEF);  // time, lowest byte first
  EXPECT_EQ(b[19], 0x01);
  // -123456 = 0xFFFE1DC0
  EXPECT_EQ(b[20], 0xC0);
  EXPECT_EQ(b[21], 0x1D);
  EXPECT_EQ(b[23], 0xFF);
  EXPECT_EQ(b[24], 0xFF);  // 16383 = 0x3FFF
  EXPECT_EQ(b[25], 0x3F);
  EXPECT_EQ(b[26], 7);
  EXPECT_EQ(b[34], 0);  // reserved
  EXPECT_EQ(b[35], 0);
  EXPECT_EQ(b[36], 42);
  // CRC over bytes 0..47, stored little-endian at 48.
  const std::uint32_t crc = crc32(b, 48);
  EXPECT_EQ(b[48], crc & 0xFF);
  EXPECT_EQ(b[51], crc >> 24);
}

TEST(Protocol, MeasurementRoundTrip) {
  std::uint8_t b[kMeasurementSize];
  const MeasurementPacket p = sampleMeasurement();
  encode(p, b);
  MeasurementPacket q;
  ASSERT_EQ(decode(b, sizeof b, q), DecodeStatus::kOk);
  EXPECT_EQ(q.status, p.status);
  EXPECT_EQ(q.sequence, p.sequence);
  EXPECT_EQ(q.controller_time_us, p.controller_time_us);
  EXPECT_EQ(q.encoder_counts, p.encoder_counts);
  EXPECT_EQ(q.psi1_raw, p.psi1_raw);
  EXPECT_EQ(q.psi2_raw, p.psi2_raw);
  EXPECT_EQ(q.belt_speed_um_s, p.belt_speed_um_s);
  EXPECT_EQ(q.servo_pulse, p.servo_pulse);
  EXPECT_EQ(q.last_command_sequence, p.last_command_sequence);
  EXPECT_EQ(q.last_command_heartbeat, p.last_command_heartbeat);
}

TEST(Protocol, CommandRoundTrip) {
  std::uint8_t b[kCommandSize];
  const CommandPacket c = sampleCommand();
  encode(c, b);
  CommandPacket q;
  ASSERT_EQ(decode(b, sizeof b, q), DecodeStatus::kOk);
  EXPECT_EQ(q.flags, c.flags);
  EXPECT_EQ(q.sequence, c.sequence);
  EXPECT_EQ(q.heartbeat, c.heartbeat);
  EXPECT_EQ(q.servo_pulse, c.servo_pulse);
}

TEST(Protocol, RejectsWrongSize) {
  std::uint8_t b[kMeasurementSize + 1] = {};
  encode(sampleMeasurement(), b);
  MeasurementPacket q;
  q.sequence = 77;
  EXPECT_EQ(decode(b, kMeasurementSize - 1, q), DecodeStatus::kWrongSize);
  EXPECT_EQ(decode(b, kMeasurementSize + 1, q), DecodeStatus::kWrongSize);
  EXPECT_EQ(decode(b, 0, q), DecodeStatus::kWrongSize);
  EXPECT_EQ(decode(nullptr, kMeasurementSize, q), DecodeStatus::kWrongSize);
  EXPECT_EQ(q.sequence, 77u);  // untouched
  // A command is not a measurement and vice versa.
  std::uint8_t c[kCommandSize];
  encode(sampleCommand(), c);
  EXPECT_EQ(decode(c, kCommandSize, q), DecodeStatus::kWrongSize);
  CommandPacket cq;
  EXPECT_EQ(decode(b, kMeasurementSize, cq), DecodeStatus::kWrongSize);
}

TEST(Protocol, RejectsWrongMagicEvenWithValidCrc) {
  std::uint8_t b[kMeasurementSize];
  encode(sampleMeasurement(), b);
  b[0] ^= 0x01;
  wire::put32(b + 48, crc32(b, 48));
  MeasurementPacket q;
  EXPECT_EQ(decode(b, sizeof b, q), DecodeStatus::kWrongMagic);
  // A command's magic in a measurement-sized frame.
  wire::put32(b, kCommandMagic);
  wire::put32(b + 48, crc32(b, 48));
  EXPECT_EQ(decode(b, sizeof b, q), DecodeStatus::kWrongMagic);
}

TEST(Protocol, RejectsWrongVersionEvenWithValidCrc) {
  for (std::uint16_t v : {0, 2, 0x0100, 0xFFFF}) {
    std::uint8_t b[kCommandSize];
    encode(sampleCommand(), b);
    wire::put16(b + 4, v);
    wire::put32(b + 24, crc32(b, 24));
    CommandPacket q;
    EXPECT_EQ(decode(b, sizeof b, q), DecodeStatus::kWrongVersion) << v;
  }
}

TEST(Protocol, EverySingleBitFlipIsRejected) {
  std::uint8_t good[kMeasurementSize];
  encode(sampleMeasurement(), good);
  for (std::size_t i = 0; i < kMeasurementSize; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::uint8_t b[kMeasurementSize];
      std::memcpy(b, good, sizeof b);
      b[i] ^= static_cast<std::uint8_t>(1u << bit);
      MeasurementPacket q;
      const DecodeStatus s = decode(b, sizeof b, q);
      EXPECT_NE(s, DecodeStatus::kOk) << "byte " << i << " bit " << bit;
      if (i >= 6) {
        EXPECT_EQ(s, DecodeStatus::kBadCrc) << "byte " << i;
      }
    }
  }
}

TEST(Protocol, BadCrcOnCommand) {
  std::uint8_t b[kCommandSize];
  encode(sampleCommand(), b);
  b[20] ^= 0x80;  // setpoint changed in transit
  CommandPacket q;
  q.servo_pulse = 1;
  EXPECT_EQ(decode(b, sizeof b, q), DecodeStatus::kBadCrc);
  EXPECT_EQ(q.servo_pulse, 1);
  EXPECT_STREQ(toString(DecodeStatus::kBadCrc), "bad CRC");
}
