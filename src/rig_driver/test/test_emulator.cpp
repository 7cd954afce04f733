// Emulator physics, servo, watchdog, sensors and fault injection.
#include <gtest/gtest.h>

#include <cmath>

#include "rig_driver/calibration.h"
#include "rig_driver/rig_emulator.h"

using namespace rig_driver;
namespace td = trailer_dynamics;

namespace {
EmulatorConfig quiet() {
  EmulatorConfig c;
  c.encoder_noise = 0.0;
  c.angle_noise = 0.0;
  c.filter_tau = 0.0;
  return c;
}

std::array<std::uint8_t, kCommandSize> command(std::uint32_t seq, double pulse_us, bool arm) {
  CommandPacket p;
  p.sequence = seq;
  p.heartbeat = 1000 + seq;
  p.servo_pulse = static_cast<std::uint16_t>(std::lround(pulse_us * 10));
  p.flags = arm ? kFlagArm : 0;
  std::array<std::uint8_t, kCommandSize> b;
  encode(p, b.data());
  return b;
}

void sendCommand(RigEmulator& e, std::uint32_t seq, double pulse_us, bool arm) {
  const auto b = command(seq, pulse_us, arm);
  e.onDatagram(e.time(), b.data(), b.size());
}
}  // namespace

TEST(Emulator, UncontrolledReversingIsUnstableForwardIsNot) {
  EmulatorConfig c = quiet();
  c.initial[td::kPsi2] = 0.01;
  RigEmulator rev(c);
  for (int i = 0; i < 10000; ++i) rev.step();
  EXPECT_GT(std::abs(rev.state()[td::kPsi2]), 0.2);
  c.V = 0.3;
  RigEmulator fwd(c);
  for (int i = 0; i < 10000; ++i) fwd.step();
  EXPECT_LT(std::abs(fwd.state()[td::kPsi2]), 0.005);
  EXPECT_NEAR(fwd.time(), 10.0, 1e-9);
}

TEST(Emulator, StraightAtRestStaysStraight) {
  RigEmulator e(quiet());  // equilibrium: zero state, neutral servo
  for (int i = 0; i < 2000; ++i) e.step();
  EXPECT_EQ(e.state().segment(1, 6).norm(), 0.0);
}

TEST(Emulator, ServoFirstOrderLag) {
  EmulatorConfig c = quiet();
  c.servo_rate = 1000.0;
  c.servo_deadband = 0.0;
  c.servo_tau = 0.03;
  c.V = 0.3;
  RigEmulator e(c);
  sendCommand(e, 1, 1500 + 800 * 0.2, true);
  for (int i = 0; i < 30; ++i) e.step();  // one time constant
  // Explicit Euler of the lag: 0.2 (1 - (1 - dt/tau)^30), within 1 % of 0.2 (1 - 1/e).
  EXPECT_NEAR(e.servoPosition(), 0.2 * (1.0 - std::pow(1.0 - 1.0 / 30.0, 30)), 1e-9);
  EXPECT_NEAR(e.servoPosition(), 0.2 * (1.0 - std::exp(-1.0)), 0.002);
  EXPECT_TRUE(e.armed());
}

TEST(Emulator, ServoRateLimitAndDeadBand) {
  EmulatorConfig c = quiet();
  c.servo_tau = 0.0;
  c.servo_rate = 6.0;
  c.V = 0.3;
  RigEmulator e(c);
  sendCommand(e, 1, 1500 + 800 * 0.3, true);
  for (int i = 0; i < 10; ++i) e.step();
  EXPECT_NEAR(e.servoPosition(), 0.06, 1e-12);  // 6 rad/s for 10 ms
  RigEmulator d(c);
  sendCommand(d, 1, 1500 + 800 * 0.0015, true);  // inside the 2 mrad dead band
  for (int i = 0; i < 50; ++i) d.step();
  EXPECT_EQ(d.servoPosition(), 0.0);
}

TEST(Emulator, CommandWatchdogReturnsToNeutral) {
  EmulatorConfig c = quiet();
  c.servo_tau = 0.0;
  c.servo_rate = 1000.0;
  c.V = 0.3;
  RigEmulator e(c);
  sendCommand(e, 1, 1500 + 800 * 0.1, true);
  for (int i = 0; i < 100; ++i) e.step();  // t = 0.1: still within the timeout
  EXPECT_NEAR(e.servoPosition(), 0.1, 1e-9);
  EXPECT_FALSE(e.watchdogTripped());
  e.step();
  e.step();
  EXPECT_TRUE(e.watchdogTripped());
  EXPECT_TRUE(e.status() & kStatusCmdWatchdog);
  EXPECT_NEAR(e.servoPosition(), 0.0, 1e-9);
}

TEST(Emulator, DisarmedOrEstopHoldsNeutral) {
  EmulatorConfig c = quiet();
  c.servo_tau = 0.0;
  c.servo_rate = 1000.0;
  c.V = 0.3;
  RigEmulator e(c);
  sendCommand(e, 1, 1700, false);
  for (int i = 0; i < 5; ++i) e.step();
  EXPECT_EQ(e.servoPosition(), 0.0);
  sendCommand(e, 2, 1700, true);
  e.setHardwareEstop(true);
  for (int i = 0; i < 5; ++i) e.step();
  EXPECT_EQ(e.servoPosition(), 0.0);
  EXPECT_TRUE(e.status() & kStatusEstop);
  // A corrupted command is ignored.
  auto b = command(3, 1700, true);
  b[20] ^= 1;
  e.setHardwareEstop(false);
  e.onDatagram(e.time(), b.data(), b.size());
  e.step();
  EXPECT_EQ(e.commandsRejected(), 1u);
}

TEST(Emulator, SensorsMatchTheTruthThroughTheDriverCalibration) {
  EmulatorConfig c = quiet();
  c.initial[td::kY] = 0.0123;
  c.initial[td::kPsi1] = -0.05;
  c.initial[td::kPsi2] = 0.2;
  c.y_offset = 5000;
  c.psi1_offset = 16380;  // wraps
  c.psi2_offset = 8000;
  c.psi2_sign = -1;
  c.V = 0.3;
  c.measurement_every = 1;
  RigEmulator e(c);
  RigCalibration cal;
  cal.y_offset = 5000;
  cal.psi1_offset = 16380;
  cal.psi2_offset = 8000;
  cal.psi2_sign = -1;
  e.step();
  std::uint8_t b[FaultInjector::kMaxBytes];
  ASSERT_EQ(e.popOutgoing(e.time(), b), kMeasurementSize);
  MeasurementPacket p;
  ASSERT_EQ(decode(b, kMeasurementSize, p), DecodeStatus::kOk);
  const double k = 2 * M_PI / 16384;
  EXPECT_NEAR(yFromCounts(p.encoder_counts, cal), e.state()[td::kY], 0.5e-5 + 1e-12);
  EXPECT_NEAR(psi1FromRaw(p.psi1_raw, cal), e.state()[td::kPsi1], 0.5 * k + 1e-12);
  EXPECT_NEAR(psi2FromRaw(p.psi2_raw, cal), e.state()[td::kPsi2], 0.5 * k + 1e-12);
  EXPECT_NEAR(speedFromBelt(p.belt_speed_um_s, cal), 0.3, 1e-12);
  EXPECT_EQ(p.controller_time_us, 1000u);
  EXPECT_EQ(p.sequence, 1u);
}

TEST(Emulator, FilterLagsAStepByItsTimeConstant) {
  // Forward at rest, then the state jumps: the filtered reading follows 1 - exp(-t/tau).
  EmulatorConfig c = quiet();
  c.V = 0.3;
  c.filter_tau = 0.02;
  c.measurement_every = 1;
  c.y_offset = 0;
  RigEmulator e(c);
  e.step();
  std::uint8_t b[FaultInjector::kMaxBytes];
  while (e.popOutgoing(1e9, b)) {
  }
  td::State x = td::State::Zero();
  x[td::kY] = 0.01;  // 1000 counts
  e.reset(x);
  MeasurementPacket p;
  for (int i = 0; i < 20; ++i) e.step();
  std::size_t n = 0, last = 0;
  while ((n = e.popOutgoing(1e9, b)) != 0) last = n;
  ASSERT_EQ(last, kMeasurementSize);
  ASSERT_EQ(decode(b, last, p), DecodeStatus::kOk);
  // Model moves Y a little over 20 ms; compare against the filter of the true Y within 2 counts.
  const double expect = 1000.0 * (1.0 - std::exp(-0.02 / 0.02));
  EXPECT_NEAR(p.encoder_counts, expect, 3.0);
}

TEST(FaultInjector, LossRateIsWhatWasAskedFor) {
  FaultConfig f;
  f.loss = 0.05;
  FaultInjector inj(f, 7);
  const int N = 40000;
  std::uint8_t d[8] = {1, 2, 3, 4, 5, 6, 7, 8}, out[FaultInjector::kMaxBytes];
  int got = 0;
  for (int i = 0; i < N; ++i) {
    inj.push(i * 1e-3, d, sizeof d);
    while (inj.pop(i * 1e-3, out)) ++got;
  }
  const double lost = 1.0 - static_cast<double>(got) / N;
  const double sigma = std::sqrt(0.05 * 0.95 / N);
  EXPECT_NEAR(lost, 0.05, 5 * sigma);
}

TEST(FaultInjector, DuplicatesReordersCorruptsAndDelays) {
  FaultConfig f;
  f.duplicate = 0.1;
  f.reorder = 0.1;
  f.corrupt = 0.1;
  f.extra_delay = 0.005;
  FaultInjector inj(f, 3);
  SequenceTracker seq;
  int crc_fail = 0, ok = 0;
  std::uint8_t out[FaultInjector::kMaxBytes];
  for (int i = 1; i <= 5000; ++i) {
    MeasurementPacket p;
    p.sequence = i;
    std::uint8_t b[kMeasurementSize];
    encode(p, b);
    const double t = i * 1e-3;
    inj.push(t, b, sizeof b);
    EXPECT_EQ(inj.pop(t + 0.0049, out), 0u);  // nothing due before the extra delay
    for (std::size_t n; (n = inj.pop(t + 0.0051, out)) != 0;) {
      MeasurementPacket q;
      if (decode(out, n, q) != DecodeStatus::kOk) {
        ++crc_fail;
        continue;
      }
      ++ok;
      seq.update(q.sequence);
    }
  }
  EXPECT_NEAR(inj.corrupted(), 500.0, 100.0);              // binomial(5000, 0.1): sigma 21
  EXPECT_GE(crc_fail, static_cast<int>(inj.corrupted()));  // every corruption caught
  EXPECT_GT(seq.duplicates(), 300u);
  EXPECT_GT(seq.outOfOrder(), 300u);
  EXPECT_GT(inj.reordered(), 400u);
}

TEST(FaultInjector, LinkDropPassesNothing) {
  FaultConfig f;
  f.link_drop = true;
  FaultInjector inj(f, 1);
  std::uint8_t d[4] = {}, out[FaultInjector::kMaxBytes];
  for (int i = 0; i < 100; ++i) inj.push(0.0, d, 4);
  EXPECT_EQ(inj.pop(1.0, out), 0u);
  EXPECT_EQ(inj.dropped(), 100u);
}

TEST(EmulatorConfig, ErrorsNameTheKey) {
  td::ParamMap m;
  m.numbers["fault/loss"] = 1.5;
  try {
    emulatorConfigFromMap(m);
    FAIL();
  } catch (const td::ParamError& e) {
    EXPECT_EQ(e.key(), "fault/loss");
  }
  m = {};
  m.numbers["V"] = 0.0;
  EXPECT_THROW(emulatorConfigFromMap(m), td::ParamError);
  m = {};
  m.numbers["m1"] = -1;
  try {
    emulatorConfigFromMap(m);
    FAIL();
  } catch (const td::ParamError& e) {
    EXPECT_EQ(e.key(), "m1");
  }
  m = {};
  m.numbers["measurement_every"] = 2.5;
  EXPECT_THROW(emulatorConfigFromMap(m), td::ParamError);
  m = {};
  m.numbers["C_F"] = 60;
  EXPECT_EQ(emulatorConfigFromMap(m).vehicle.C_F, 60);
  EXPECT_EQ(emulatorConfigFromMap(m).vehicle.m1, 0.92);  // Table 2 otherwise
}
