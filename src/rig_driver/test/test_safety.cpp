// Arming, e-stop, watchdogs and command limiting, through the driver core (what goes on the wire).
#include <gtest/gtest.h>

#include <cmath>

#include "rig_driver/command_limiter.h"
#include "rig_driver/rig_driver_core.h"

using namespace rig_driver;

namespace {
// A measurement datagram from the rig at controller time t_ctrl.
std::array<std::uint8_t, kMeasurementSize> measurement(std::uint32_t seq,
                                                       std::uint16_t status = 0) {
  MeasurementPacket p;
  p.sequence = seq;
  p.status = status;
  p.controller_time_us = seq * 4000ull;
  p.servo_pulse = 15000;
  std::array<std::uint8_t, kMeasurementSize> b;
  encode(p, b.data());
  return b;
}

struct Sent {
  bool arm;
  bool estop;
  double pulse_us;
};

Sent send(RigDriverCore& d, double t) {
  std::uint8_t b[kCommandSize];
  d.makeCommand(t, b);
  CommandPacket c;
  EXPECT_EQ(decode(b, sizeof b, c), DecodeStatus::kOk);
  return {(c.flags & kFlagArm) != 0, (c.flags & kFlagEstop) != 0, 0.1 * c.servo_pulse};
}

void feed(RigDriverCore& d, double t, std::uint32_t seq, std::uint16_t status = 0) {
  const auto m = measurement(seq, status);
  ASSERT_EQ(d.onDatagram(t, m.data(), m.size(), nullptr), RigDriverCore::Input::kMeasurement);
}

DriverConfig config() {
  DriverConfig c;
  c.link.allow_unauthenticated = true;  // v1 packets are built here (v2: rig_rt's tests)
  c.limits.max_steering = 0.4;
  c.limits.max_rate = 1000.0;  // effectively no rate limit unless a test sets one
  return c;
}
}  // namespace

TEST(Safety, NothingButNeutralBeforeArming) {
  RigDriverCore d(config());
  feed(d, 0.0, 1);
  EXPECT_TRUE(d.onSteering(0.0, 0.2));
  const Sent s = send(d, 0.001);
  EXPECT_FALSE(s.arm);
  EXPECT_DOUBLE_EQ(s.pulse_us, 1500.0);
}

TEST(Safety, ArmRefusedWithoutLink) {
  RigDriverCore d(config());
  std::string why;
  EXPECT_FALSE(d.arm(0.0, &why));
  EXPECT_NE(why.find("link"), std::string::npos);
}

TEST(Safety, ArmedCommandReachesTheWireThroughTheServoCalibration) {
  RigDriverCore d(config());
  feed(d, 0.0, 1);
  ASSERT_TRUE(d.arm(0.0));
  d.onSteering(0.001, 0.1);
  const Sent s = send(d, 0.002);
  EXPECT_TRUE(s.arm);
  EXPECT_NEAR(s.pulse_us, 1500.0 + 800.0 * 0.1, 0.05);
  // Clamped to max_steering.
  d.onSteering(0.003, 3.0);
  EXPECT_NEAR(send(d, 0.004).pulse_us, 1500.0 + 800.0 * 0.4, 0.05);
}

TEST(Safety, StaleCommandGivesNeutralWithinCommandTimeout) {
  DriverConfig c = config();
  c.safety.command_timeout = 0.1;
  c.safety.link_timeout = 10.0;
  RigDriverCore d(c);
  feed(d, 0.0, 1);
  ASSERT_TRUE(d.arm(0.0));
  d.onSteering(0.0, 0.2);
  EXPECT_NEAR(send(d, 0.099).pulse_us, 1660.0, 0.05);
  const Sent s = send(d, 0.1001);
  EXPECT_TRUE(s.arm);  // still armed, just neutral
  EXPECT_DOUBLE_EQ(s.pulse_us, 1500.0);
  EXPECT_EQ(d.safety().staleEvents(), 1u);
  // A fresh command applies again.
  d.onSteering(0.2, -0.1);
  EXPECT_NEAR(send(d, 0.2).pulse_us, 1420.0, 0.05);
}

TEST(Safety, NonFiniteCommandRejectedAndPreviousOneAges) {
  RigDriverCore d(config());
  feed(d, 0.0, 1);
  ASSERT_TRUE(d.arm(0.0));
  d.onSteering(0.0, 0.1);
  EXPECT_FALSE(d.onSteering(0.05, NAN));
  EXPECT_FALSE(d.onSteering(0.05, INFINITY));
  EXPECT_FALSE(d.onSteering(0.05, -INFINITY));
  EXPECT_EQ(d.safety().rejectedCommands(), 3u);
  EXPECT_NEAR(send(d, 0.06).pulse_us, 1580.0, 0.05);
  // The NaN did not refresh the watchdog: at 0.1 s after the last good one, neutral.
  EXPECT_DOUBLE_EQ(send(d, 0.11).pulse_us, 1500.0);
}

TEST(Safety, LinkLossDisarmsAndArmingStaysOff) {
  DriverConfig c = config();
  c.safety.link_timeout = 0.2;
  RigDriverCore d(c);
  feed(d, 0.0, 1);
  ASSERT_TRUE(d.arm(0.0));
  d.onSteering(0.15, 0.1);
  EXPECT_TRUE(send(d, 0.19).arm);
  const Sent s = send(d, 0.21);
  EXPECT_FALSE(s.arm);
  EXPECT_DOUBLE_EQ(s.pulse_us, 1500.0);
  EXPECT_FALSE(d.safety().linkUp());
  EXPECT_EQ(d.safety().linkLossEvents(), 1u);
  // Link back: still disarmed until armed again.
  feed(d, 0.3, 2);
  d.onSteering(0.3, 0.1);
  EXPECT_FALSE(send(d, 0.3).arm);
}

TEST(Safety, EstopLatchesUntilReset) {
  RigDriverCore d(config());
  feed(d, 0.0, 1);
  ASSERT_TRUE(d.arm(0.0));
  d.estop("test");
  d.onSteering(0.01, 0.2);
  Sent s = send(d, 0.01);
  EXPECT_FALSE(s.arm);
  EXPECT_TRUE(s.estop);
  EXPECT_DOUBLE_EQ(s.pulse_us, 1500.0);
  std::string why;
  EXPECT_FALSE(d.arm(0.02, &why));
  EXPECT_NE(why.find("e-stop"), std::string::npos);
  d.resetEstop();
  s = send(d, 0.03);
  EXPECT_FALSE(s.arm);  // reset does not re-arm
  EXPECT_FALSE(s.estop);
  EXPECT_TRUE(d.arm(0.03));
}

TEST(Safety, RigEstopOrServoFaultDisarmsAndBlocksArming) {
  RigDriverCore d(config());
  feed(d, 0.0, 1);
  ASSERT_TRUE(d.arm(0.0));
  feed(d, 0.004, 2, kStatusEstop);
  EXPECT_FALSE(d.safety().armed());
  EXPECT_FALSE(d.arm(0.005));
  feed(d, 0.008, 3, kStatusServoFault);
  EXPECT_FALSE(d.arm(0.009));
  feed(d, 0.012, 4, 0);
  EXPECT_TRUE(d.arm(0.013));
}

TEST(Safety, ShutdownPacketIsNeutralAndDisarmed) {
  RigDriverCore d(config());
  feed(d, 0.0, 1);
  ASSERT_TRUE(d.arm(0.0));
  d.onSteering(0.0, 0.3);
  std::uint8_t b[kCommandSize];
  d.makeNeutralDisarm(0.001, b);
  CommandPacket c;
  ASSERT_EQ(decode(b, sizeof b, c), DecodeStatus::kOk);
  EXPECT_EQ(c.flags & kFlagArm, 0);
  EXPECT_EQ(c.servo_pulse, 15000);
  EXPECT_FALSE(d.safety().armed());
}

TEST(Safety, OldAndDuplicateMeasurementsAreNotUsed) {
  RigDriverCore d(config());
  feed(d, 0.0, 5);
  const auto old = measurement(4);
  EXPECT_EQ(d.onDatagram(0.001, old.data(), old.size(), nullptr), RigDriverCore::Input::kNotNewest);
  const auto dup = measurement(5);
  EXPECT_EQ(d.onDatagram(0.001, dup.data(), dup.size(), nullptr), RigDriverCore::Input::kNotNewest);
  std::uint8_t junk[kMeasurementSize] = {1, 2, 3};
  EXPECT_EQ(d.onDatagram(0.001, junk, sizeof junk, nullptr), RigDriverCore::Input::kRejected);
  EXPECT_EQ(d.link().stats().wrong_magic, 1u);
}

TEST(CommandLimiter, RateLimitAndClamp) {
  CommandLimiter l({0.4, 2.0});  // 2 rad/s
  l.reset(0.0);
  EXPECT_NEAR(l.update(0.01, 0.3), 0.02, 1e-12);
  EXPECT_NEAR(l.update(0.06, 0.3), 0.12, 1e-12);
  EXPECT_NEAR(l.update(1.0, 0.3), 0.3, 1e-12);
  EXPECT_NEAR(l.update(2.0, 5.0), 0.4, 1e-12);   // clamp
  EXPECT_NEAR(l.update(2.05, NAN), 0.3, 1e-12);  // non-finite -> towards neutral
  EXPECT_NEAR(l.update(2.0, -0.4), 0.3, 1e-12);  // time going back: no step
}

TEST(CommandLimiter, ArmingRampsFromNeutral) {
  DriverConfig c = config();
  c.limits.max_rate = 2.0;
  RigDriverCore d(c);
  feed(d, 0.0, 1);
  d.onSteering(0.0, 0.3);
  send(d, 0.0);
  feed(d, 0.5, 2);
  ASSERT_TRUE(d.arm(0.5));
  d.onSteering(0.5, 0.3);
  EXPECT_NEAR(send(d, 0.51).pulse_us, 1500.0 + 800.0 * 0.02, 0.05);
}

TEST(LatencyWindow, Quantiles) {
  LatencyWindow w;
  EXPECT_EQ(w.quantile(0.5), -1.0);
  for (int i = 1; i <= 101; ++i) w.add(i);
  EXPECT_EQ(w.quantile(0.5), 51);
  EXPECT_EQ(w.quantile(0.99), 100);
  EXPECT_EQ(w.max(), 101);
}
