// RigController: watchdog, arming, e-stop latch, clamps, reserved fields, PC restart, filter,
// status and echo. Times are multiples of 1/1024 s so that the boundaries are exact.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "rig_rt/crc32.h"
#include "rig_rt/rig_controller.h"

using namespace rig_rt;

namespace {
constexpr double kDt = 1.0 / 1024;  // [s]

RigControllerConfig config() {
  RigControllerConfig c;
  c.period = kDt;
  c.measurement_every = 1;
  c.command_timeout = 100 * kDt;  // 0.09765625 s
  c.filter_tau = 0.0;
  c.servo_max_rate = 1e7;               // out of the way unless a test sets it
  c.link.allow_unauthenticated = true;  // v1 packets built here; v2: test_secure_link, below
  return c;
}

std::array<std::uint8_t, kCommandSize> command(std::uint32_t seq, double pulse_us,
                                               std::uint16_t flags) {
  CommandPacket p;
  p.sequence = seq;
  p.heartbeat = 5000 + seq;
  p.servo_pulse = static_cast<std::uint16_t>(std::lround(pulse_us * 10));
  p.flags = flags;
  std::array<std::uint8_t, kCommandSize> b;
  encode(p, b.data());
  return b;
}

struct Rig {
  RigController c{config()};
  HalReadings in;
  std::uint8_t meas[kMeasurementSize];
  std::uint32_t seq = 0;
  double t = 0.0;

  RigController::Input send(double pulse_us, std::uint16_t flags) {
    const auto b = command(++seq, pulse_us, flags);
    return c.onDatagram(t, b.data(), b.size());
  }
  // Advances one period and returns the servo pulse [us].
  double tick() {
    t += kDt;
    return 0.1 * c.tick(t, in, true, meas).servo_pulse;
  }
  MeasurementPacket lastMeasurement() const {
    MeasurementPacket p;
    EXPECT_EQ(decode(meas, sizeof meas, p), DecodeStatus::kOk);
    return p;
  }
};
}  // namespace

TEST(RigController, NeutralBeforeAnyCommand) {
  Rig r;
  EXPECT_EQ(r.tick(), 1500.0);
  EXPECT_TRUE(r.c.status() & kStatusCmdWatchdog);
  EXPECT_FALSE(r.c.status() & kStatusArmed);
}

TEST(RigController, WatchdogTripsExactlyAtTheTimeout) {
  Rig r;
  r.send(1600, kFlagArm);  // received at t = 0
  const double timeout = config().command_timeout;
  int applied = 0;
  while (r.t + kDt < timeout) {  // every tick strictly before the timeout applies the command
    EXPECT_EQ(r.tick(), 1600.0) << "t = " << r.t;
    ++applied;
  }
  EXPECT_EQ(applied, 99);
  EXPECT_EQ(r.tick(), 1500.0);  // t == timeout exactly: neutral
  EXPECT_EQ(r.t, timeout);
  EXPECT_TRUE(r.c.watchdogTripped());
  EXPECT_EQ(r.c.stats().watchdog_trips, 1u);
  EXPECT_TRUE(r.c.armed());  // the watchdog gives neutral, the arm flag stays the PC's
  r.send(1600, kFlagArm);    // a fresh armed command resumes
  EXPECT_EQ(r.tick(), 1600.0);
}

TEST(RigController, ArmsOnlyOnAFreshArmedCommand) {
  Rig r;
  r.send(1700, 0);  // disarmed command: neutral
  EXPECT_EQ(r.tick(), 1500.0);
  EXPECT_FALSE(r.c.status() & kStatusArmed);
  const auto armed = command(++r.seq, 1700, kFlagArm);
  EXPECT_EQ(r.c.onDatagram(r.t, armed.data(), armed.size()), RigController::Input::kAccepted);
  EXPECT_EQ(r.tick(), 1700.0);
  EXPECT_TRUE(r.c.status() & kStatusArmed);
  while (!r.c.watchdogTripped()) r.tick();
  // The same armed command again (a duplicate) or an older one does not re-arm.
  EXPECT_EQ(r.c.onDatagram(r.t, armed.data(), armed.size()), RigController::Input::kNotNewest);
  const auto older = command(r.seq - 1, 1700, kFlagArm);
  EXPECT_EQ(r.c.onDatagram(r.t, older.data(), older.size()), RigController::Input::kNotNewest);
  EXPECT_EQ(r.tick(), 1500.0);
  // A disarming command after arming: neutral at once.
  r.send(1700, kFlagArm);
  EXPECT_EQ(r.tick(), 1700.0);
  r.send(1700, 0);
  EXPECT_EQ(r.tick(), 1500.0);
  EXPECT_FALSE(r.c.armed());
}

TEST(RigController, HardwareEstopLatchesUntilReleasedAndAcknowledged) {
  Rig r;
  r.send(1600, kFlagArm);
  EXPECT_EQ(r.tick(), 1600.0);
  r.in.estop_pressed = true;
  r.send(1600, kFlagArm);
  EXPECT_EQ(r.tick(), 1500.0);  // in the same period
  EXPECT_TRUE(r.c.status() & kStatusEstop);
  EXPECT_TRUE(r.c.estopLatched());
  r.in.estop_pressed = false;  // released: still latched while the PC keeps arming
  for (int i = 0; i < 20; ++i) {
    r.send(1600, kFlagArm);
    EXPECT_EQ(r.tick(), 1500.0);
    EXPECT_TRUE(r.c.status() & kStatusEstop);
  }
  r.send(1600, 0);  // the PC disarms: the latch clears, still neutral
  EXPECT_EQ(r.tick(), 1500.0);
  EXPECT_FALSE(r.c.estopLatched());
  EXPECT_FALSE(r.c.status() & kStatusEstop);
  r.send(1600, kFlagArm);  // and only a new armed command arms
  EXPECT_EQ(r.tick(), 1600.0);
  EXPECT_EQ(r.c.stats().estop_latches, 1u);
}

TEST(RigController, DisarmedCommandWhilePressedDoesNotClearTheLatch) {
  Rig r;
  r.in.estop_pressed = true;
  r.tick();
  r.send(1600, 0);
  r.tick();
  EXPECT_TRUE(r.c.estopLatched());
  r.in.estop_pressed = false;
  r.tick();
  EXPECT_TRUE(r.c.estopLatched());  // the acknowledgement must come after the release
  r.send(1600, 0);
  r.tick();
  EXPECT_FALSE(r.c.estopLatched());
}

TEST(RigController, PcEstopLatchesToo) {
  Rig r;
  r.send(1600, kFlagArm);
  EXPECT_EQ(r.tick(), 1600.0);
  r.send(1600, kFlagArm | kFlagEstop);
  EXPECT_EQ(r.tick(), 1500.0);
  EXPECT_TRUE(r.c.estopLatched());
  r.send(1600, kFlagArm);
  EXPECT_EQ(r.tick(), 1500.0);
  r.send(1500, 0);
  r.tick();
  r.send(1600, kFlagArm);
  EXPECT_EQ(r.tick(), 1600.0);
}

TEST(RigController, ServoFaultAndUnreadableHardwareGiveNeutral) {
  Rig r;
  r.send(1600, kFlagArm);
  r.in.servo_fault = true;
  EXPECT_EQ(r.tick(), 1500.0);
  EXPECT_TRUE(r.c.status() & kStatusServoFault);
  r.in.servo_fault = false;
  EXPECT_EQ(r.tick(), 1600.0);
  r.t += kDt;
  EXPECT_EQ(r.c.tick(r.t, r.in, false, r.meas).servo_pulse, 15000);
  EXPECT_TRUE(r.c.status() & kStatusEncoderFault);
  EXPECT_TRUE(r.c.status() & kStatusAngleFault);
}

TEST(RigController, OutOfRangePulsesAreClampedAndCounted) {
  Rig r;
  r.send(190, kFlagArm);  // 19 us: far outside any servo's range
  EXPECT_EQ(r.tick(), 1000.0);
  r.send(6553.5, kFlagArm);  // the largest pulse the wire can carry
  EXPECT_EQ(r.tick(), 2000.0);
  r.send(999.9, kFlagArm);
  EXPECT_EQ(r.tick(), 1000.0);
  r.send(2000.0, kFlagArm);  // the edge itself is in range
  EXPECT_EQ(r.tick(), 2000.0);
  EXPECT_EQ(r.c.stats().range_clamps, 3u);
  EXPECT_EQ(r.lastMeasurement().servo_pulse, 20000);  // what is applied is what is reported
}

TEST(RigController, RateViolatingPulsesAreRateLimited) {
  RigControllerConfig c = config();
  c.servo_max_rate = 1024.0;  // [us/s]: 1 us per period
  RigController k(c);
  HalReadings in;
  std::uint8_t meas[kMeasurementSize];
  double t = 0.0;
  std::uint32_t seq = 0;
  double prev = 1500.0;
  for (int i = 0; i < 50; ++i) {
    const auto b = command(++seq, (i % 2) ? 2000.0 : 1000.0, kFlagArm);  // full swings
    k.onDatagram(t, b.data(), b.size());
    t += kDt;
    const double out = 0.1 * k.tick(t, in, true, meas).servo_pulse;
    EXPECT_LE(std::abs(out - prev), 1.0 + 1e-9) << i;
    prev = out;
  }
  EXPECT_EQ(k.stats().rate_clamps, 50u);
  // A steady command is reached at the rate: 100 us in 100 periods.
  for (int i = 0; i < 200; ++i) {
    const auto b = command(++seq, 1600.0, kFlagArm);
    k.onDatagram(t, b.data(), b.size());
    t += kDt;
    prev = 0.1 * k.tick(t, in, true, meas).servo_pulse;
  }
  EXPECT_EQ(prev, 1600.0);
}

TEST(RigController, ReservedFieldsAndUnknownFlagsAreIgnored) {
  Rig a, b;
  a.send(1600, kFlagArm);
  // The same command with the reserved bytes 22-23 set and unknown flag bits, CRC made valid.
  auto raw = command(++b.seq, 1600, kFlagArm | 0xFFF0u);
  raw[22] = 0xAB;
  raw[23] = 0xCD;
  wire::put32(raw.data() + 24, crc32(raw.data(), 24));
  EXPECT_EQ(b.c.onDatagram(b.t, raw.data(), raw.size()), RigController::Input::kAccepted);
  EXPECT_EQ(a.tick(), b.tick());
  EXPECT_EQ(b.c.status(), a.c.status());
  EXPECT_EQ(b.lastMeasurement().last_command_heartbeat, a.lastMeasurement().last_command_heartbeat);
}

TEST(RigController, UndecodableDatagramsChangeNothing) {
  Rig r;
  r.send(1600, kFlagArm);
  r.tick();
  auto bad = command(++r.seq, 1900, kFlagArm);
  bad[5] ^= 1;  // version
  EXPECT_EQ(r.c.onDatagram(r.t, bad.data(), bad.size()), RigController::Input::kRejected);
  bad = command(r.seq, 1900, kFlagArm);
  bad[20] ^= 1;  // CRC no longer matches
  EXPECT_EQ(r.c.onDatagram(r.t, bad.data(), bad.size()), RigController::Input::kRejected);
  EXPECT_EQ(r.c.onDatagram(r.t, bad.data(), 5), RigController::Input::kRejected);
  EXPECT_EQ(r.tick(), 1600.0);
  EXPECT_EQ(r.c.link().stats().bad_crc, 1u);
  EXPECT_EQ(r.c.link().stats().wrong_version, 1u);
  EXPECT_EQ(r.c.link().stats().wrong_size, 1u);
}

TEST(RigController, PcRestartResyncsAfterThreePackets) {
  Rig r;
  r.seq = 100000;
  r.send(1600, kFlagArm);
  EXPECT_EQ(r.tick(), 1600.0);
  // The PC restarts its counter at 1: the first two are taken as very late packets, the third
  // as a restart.
  r.seq = 0;
  EXPECT_EQ(r.send(1700, kFlagArm), RigController::Input::kNotNewest);
  EXPECT_EQ(r.send(1700, kFlagArm), RigController::Input::kNotNewest);
  EXPECT_EQ(r.tick(), 1600.0);
  EXPECT_EQ(r.send(1700, kFlagArm), RigController::Input::kAccepted);
  EXPECT_EQ(r.tick(), 1700.0);
  EXPECT_EQ(r.lastMeasurement().last_command_sequence, 3u);
  EXPECT_EQ(r.lastMeasurement().last_command_heartbeat, 5003u);
  EXPECT_EQ(r.c.commandSequence().resyncs(), 1u);
}

TEST(RigController, MeasurementCarriesReadingsStatusAndEcho) {
  RigControllerConfig c = config();
  c.measurement_every = 4;
  RigController k(c);
  HalReadings in;
  in.encoder_counts = -1234567;
  in.psi1_raw = 16383;
  in.psi2_raw = 7;
  in.belt_speed_um_s = 300000;
  std::uint8_t meas[kMeasurementSize];
  const auto b = command(41, 1550, kFlagArm);
  k.onDatagram(0.0, b.data(), b.size());
  int sent = 0;
  for (int i = 1; i <= 8; ++i) sent += k.tick(i * kDt, in, true, meas).measurement ? 1 : 0;
  EXPECT_EQ(sent, 2);
  MeasurementPacket p;
  ASSERT_EQ(decode(meas, sizeof meas, p), DecodeStatus::kOk);
  EXPECT_EQ(p.sequence, 2u);
  EXPECT_EQ(p.controller_time_us, static_cast<std::uint64_t>(std::llround(8 * kDt * 1e6)));
  EXPECT_EQ(p.encoder_counts, -1234567);
  EXPECT_EQ(p.psi1_raw, 16383);
  EXPECT_EQ(p.psi2_raw, 7);
  EXPECT_EQ(p.belt_speed_um_s, 300000);
  EXPECT_EQ(p.servo_pulse, 15500);
  EXPECT_EQ(p.status, kStatusArmed);
  EXPECT_EQ(p.last_command_sequence, 41u);
  EXPECT_EQ(p.last_command_heartbeat, 5041u);
}

TEST(RigController, FilterLagsAStepByItsTimeConstantAcrossTheWrap) {
  RigControllerConfig c = config();
  c.filter_tau = 64 * kDt;
  RigController k(c);
  HalReadings in;
  in.psi1_raw = 16380;  // 4 counts below the wrap
  std::uint8_t meas[kMeasurementSize];
  k.tick(kDt, in, true, meas);
  in.psi1_raw = 96;  // +100 counts, across the wrap
  MeasurementPacket p;
  for (int i = 2; i <= 65; ++i) k.tick(i * kDt, in, true, meas);  // one time constant
  ASSERT_EQ(decode(meas, sizeof meas, p), DecodeStatus::kOk);
  // 1 - e^-1 of the step: 63.2 counts above 16380, i.e. 59 after the wrap.
  const double expect = std::fmod(16380.0 + 100.0 * (1.0 - std::exp(-1.0)), 16384.0);
  EXPECT_NEAR(p.psi1_raw, expect, 0.51);
}

TEST(RigController, ConfigErrorsNameTheKey) {
  Config m;
  m.setValue("servo_center", "2500");  // outside [min, max]
  try {
    controllerConfigFrom(m);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "servo_center");
  }
  Config n;
  n.setValue("command_timeout", "nan");
  EXPECT_THROW(controllerConfigFrom(n), ConfigError);
}

// Protocol v2: the controller behind its link endpoint. A PC endpoint with the key reads the
// measurements (so that its echo opens its session) and seals the commands.
namespace {
struct SecureRig {
  RigControllerConfig cfg = [] {
    RigControllerConfig c = config();
    c.link = LinkConfig{};
    c.link.key = randomKey();
    return c;
  }();
  RigController c{cfg};
  LinkEndpoint pc{cfg.link, LinkEndpoint::Receives::kMeasurements};
  HalReadings in;
  std::uint8_t meas[kMaxPacketSize];
  double t = 0.0;
  std::vector<std::vector<std::uint8_t>> sent;

  RigController::Input send(LinkEndpoint& from, double pulse_us, std::uint16_t flags) {
    CommandPacket p;
    p.heartbeat = 1 + sent.size();
    p.servo_pulse = static_cast<std::uint16_t>(std::lround(pulse_us * 10));
    p.flags = flags;
    std::uint8_t b[kMaxPacketSize];
    const std::size_t n = from.seal(p, b);
    sent.emplace_back(b, b + n);
    return c.onDatagram(t, b, n);
  }
  double tick(LinkEndpoint& reader) {
    t += kDt;
    const RigController::Tick k = c.tick(t, in, true, meas);
    MeasurementPacket m;
    if (k.measurement) reader.receive(meas, k.measurement_size, m);
    return 0.1 * k.servo_pulse;
  }
};
}  // namespace

TEST(RigControllerV2, ArmsOnlyAfterTheSessionIsOpenAndIgnoresReplays) {
  SecureRig r;
  // Before the PC has seen a measurement its echo is not the rig's challenge: not accepted.
  EXPECT_EQ(r.send(r.pc, 1700, kFlagArm), RigController::Input::kNotNewest);
  EXPECT_EQ(r.tick(r.pc), 1500.0);
  EXPECT_EQ(r.send(r.pc, 1700, kFlagArm), RigController::Input::kAccepted);
  EXPECT_EQ(r.tick(r.pc), 1700.0);
  // Replays of every command so far, then a forged copy with one bit flipped: nothing changes.
  const auto old = r.sent;
  for (const auto& b : old)
    EXPECT_NE(r.c.onDatagram(r.t, b.data(), b.size()), RigController::Input::kAccepted);
  auto forged = old.back();
  forged[kAuthHeaderSize + 8] ^= 1;  // the servo pulse
  EXPECT_EQ(r.c.onDatagram(r.t, forged.data(), forged.size()), RigController::Input::kRejected);
  EXPECT_EQ(r.c.link().stats().bad_mac, 1u);
  // The watchdog still trips on the genuine command's age: replays do not refresh it. The
  // command arrived at 1 kDt; ticks 3 .. 100 kDt follow it, 101 kDt (= + command_timeout) trips.
  for (int i = 3; i <= 100; ++i) {
    for (const auto& b : old) r.c.onDatagram(r.t, b.data(), b.size());
    EXPECT_EQ(r.tick(r.pc), 1700.0) << i;
  }
  EXPECT_EQ(r.tick(r.pc), 1500.0);
  EXPECT_TRUE(r.c.watchdogTripped());
}

TEST(RigControllerV2, ARestartedPcOpensANewSessionWithinOneMeasurement) {
  SecureRig r;
  r.tick(r.pc);
  ASSERT_EQ(r.send(r.pc, 1600, kFlagArm), RigController::Input::kAccepted);
  r.tick(r.pc);
  // The PC restarts: a new endpoint (new session id, counter from 1, new challenge).
  LinkEndpoint pc2(r.cfg.link, LinkEndpoint::Receives::kMeasurements);
  EXPECT_EQ(r.send(pc2, 1550, kFlagArm), RigController::Input::kNotNewest);  // not fresh yet
  EXPECT_EQ(r.c.link().stats().stale_session, 1u);
  r.tick(pc2);  // one measurement carries the rig's challenge to it
  EXPECT_EQ(r.send(pc2, 1550, kFlagArm), RigController::Input::kAccepted);
  EXPECT_EQ(r.c.link().stats().sessions, 2u);
  // The old PC's packets are now a stale session, whatever their counters.
  EXPECT_NE(r.send(r.pc, 1900, kFlagArm), RigController::Input::kAccepted);
  EXPECT_EQ(r.tick(pc2), 1550.0);
}

TEST(RigControllerV2, V1CommandsAreDroppedAndCounted) {
  SecureRig r;
  r.tick(r.pc);
  const auto b = command(1, 1700, kFlagArm);  // a valid v1 command (CRC)
  EXPECT_EQ(r.c.onDatagram(r.t, b.data(), b.size()), RigController::Input::kRejected);
  EXPECT_EQ(r.c.link().stats().unauthenticated, 1u);
  EXPECT_EQ(r.tick(r.pc), 1500.0);
  EXPECT_FALSE(r.c.armed());
}
