// The simulated rig behind RigController: model physics, servo, sensors as mounted, the
// controller's watchdog and filter seen through the servo, fault injection, config errors, the
// control-socket commands.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>

#include "rig_rt/rig_runtime.h"
#include "rig_rt/sim_control.h"
#include "rig_rt/simulated_rig.h"

using namespace rig_rt;

namespace {
SimulatedRigConfig quiet() {
  SimulatedRigConfig c;
  c.encoder_noise = 0.0;
  c.angle_noise = 0.0;
  return c;
}

RigControllerConfig ctrl(int measurement_every = 4, double filter_tau = 0.0) {
  RigControllerConfig c;
  c.link.allow_unauthenticated = true;  // v1 commands are built here (v2: test_secure_link)
  c.measurement_every = measurement_every;
  c.filter_tau = filter_tau;
  c.servo_max_rate = 1e6;  // the servo model's own limits are under test here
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

// A rig in one process: the simulated hardware behind the controller, 1 kHz.
struct Emu {
  explicit Emu(const SimulatedRigConfig& c, const RigControllerConfig& k = ctrl())
      : hal(c), rt(k, hal) {}
  SimulatedRig hal;
  RigRuntime rt;
  double t = 0.0;
  void send(std::uint32_t seq, double pulse_us, bool arm) {
    const auto b = command(seq, pulse_us, arm);
    rt.onDatagram(t, b.data(), b.size());
  }
  void step(int n = 1) {
    for (int i = 0; i < n; ++i) {
      t += 0.001;
      rt.tick(t);
    }
  }
  bool lastMeasurement(MeasurementPacket& p) {
    std::uint8_t b[FaultInjector::kMaxBytes];
    std::size_t n = 0, last = 0;
    std::uint8_t keep[FaultInjector::kMaxBytes];
    while ((n = rt.popOutgoing(1e9, b)) != 0) {
      last = n;
      std::copy(b, b + n, keep);
    }
    return last == kMeasurementSize && decode(keep, last, p) == DecodeStatus::kOk;
  }
};
}  // namespace

TEST(SimulatedRig, UncontrolledReversingIsUnstableForwardIsNot) {
  SimulatedRigConfig c = quiet();
  c.initial[trailer_model::kPsi2] = 0.01;
  Emu rev(c);
  rev.step(10000);
  EXPECT_GT(std::abs(rev.hal.state()[trailer_model::kPsi2]), 0.2);
  c.V = 0.3;
  Emu fwd(c);
  fwd.step(10000);
  EXPECT_LT(std::abs(fwd.hal.state()[trailer_model::kPsi2]), 0.005);
  EXPECT_NEAR(fwd.hal.time(), 10.0, 1e-9);
}

// The physics keep to the wall clock when the loop overruns: ticks 3 ms apart (two of every
// three missed) step the model as far, and to the same state, as ticks every 1 ms. Reversing,
// the trailer pushed off straight, the servo neutral (no command): the same steps either way.
TEST(SimulatedRig, LateTicksKeepThePhysicsOnTheWallClock) {
  SimulatedRigConfig c = quiet();
  c.initial[trailer_model::kPsi2] = 0.01;
  Emu every(c), late(c);
  every.step(3001);  // t = 1 ms ... 3.001 s
  late.step();       // t = 1 ms (the first tick steps once), then 3 ms apart to 3.001 s
  for (int i = 0; i < 1000; ++i) {
    late.t += 0.003;
    late.rt.tick(late.t);
  }
  EXPECT_NEAR(every.hal.time(), 3.001, 1e-9);
  EXPECT_NEAR(late.hal.time(), 3.001, 1e-9);
  EXPECT_GT(std::abs(every.hal.state()[trailer_model::kPsi2]),
            0.02);  // it moved: the check has teeth
  EXPECT_LT((late.hal.state() - every.hal.state()).norm(), 1e-12);
  EXPECT_NEAR(late.hal.servoPosition(), 0.0, 1e-12);
}

// A long gap is caught up kMaxStepsPerTick (100) steps per tick; at most 10 s are owed (a
// stopped process: the rest is dropped); time running back steps nothing.
TEST(SimulatedRig, AGapIsCaughtUpAHundredStepsATick) {
  SimulatedRigConfig c = quiet();
  c.V = 0.3;
  Emu e(c);
  e.step();  // the first tick: one step
  EXPECT_NEAR(e.hal.time(), 0.001, 1e-12);
  e.t = 0.5;
  e.rt.tick(e.t);
  EXPECT_NEAR(e.hal.time(), 0.101, 1e-9);
  EXPECT_NEAR(e.hal.behind(), 0.399, 1e-9);
  e.step(4);  // 4 ticks 1 ms apart: 0.403 s owed, 400 steps taken
  EXPECT_NEAR(e.hal.time(), 0.501, 1e-9);
  EXPECT_NEAR(e.hal.behind(), 0.003, 1e-9);
  e.step();  // 0.004 s owed: caught up
  EXPECT_NEAR(e.hal.time(), 0.505, 1e-9);
  EXPECT_NEAR(e.hal.behind(), 0.0, 1e-9);
  e.t -= 0.2;  // back in time
  e.rt.tick(e.t);
  EXPECT_NEAR(e.hal.time(), 0.505, 1e-9);
  e.t += 1000.0;
  for (int i = 0; i < 200; ++i) e.rt.tick(e.t);  // 200 ticks at the same instant
  EXPECT_NEAR(e.hal.time(), 10.505, 1e-9);       // 10 s (10 000 steps), no more
  EXPECT_NEAR(e.hal.behind(), 0.0, 1e-9);
  for (int i = 0; i < 100; ++i) {  // ticks 1 s apart: 0.1 s stepped at each, 10 s owed at most
    e.t += 1.0;
    e.rt.tick(e.t);
  }
  EXPECT_NEAR(e.hal.behind(), 10.0 - 0.1, 1e-9);  // capped at 10 s, then 0.1 s stepped
  EXPECT_NEAR(e.hal.time(), 10.505 + 100 * 0.1, 1e-9);
}

TEST(SimulatedRig, StraightAtRestStaysStraight) {
  Emu e(quiet());  // equilibrium: zero state, neutral servo
  e.step(2000);
  EXPECT_EQ(e.hal.state().segment(1, 6).norm(), 0.0);
}

TEST(SimulatedRig, ServoFirstOrderLag) {
  SimulatedRigConfig c = quiet();
  c.servo_rate = 1000.0;
  c.servo_deadband = 0.0;
  c.servo_tau = 0.03;
  c.V = 0.3;
  Emu e(c);
  e.send(1, 1500 + 800 * 0.2, true);
  e.step(30);  // one time constant
  // Explicit Euler of the lag: 0.2 (1 - (1 - dt/tau)^30), within 1 % of 0.2 (1 - 1/e).
  EXPECT_NEAR(e.hal.servoPosition(), 0.2 * (1.0 - std::pow(1.0 - 1.0 / 30.0, 30)), 1e-9);
  EXPECT_NEAR(e.hal.servoPosition(), 0.2 * (1.0 - std::exp(-1.0)), 0.002);
  EXPECT_TRUE(e.rt.controller().armed());
}

TEST(SimulatedRig, ServoRateLimitAndDeadBand) {
  SimulatedRigConfig c = quiet();
  c.servo_tau = 0.0;
  c.servo_rate = 6.0;
  c.V = 0.3;
  Emu e(c);
  e.send(1, 1500 + 800 * 0.3, true);
  e.step(10);
  EXPECT_NEAR(e.hal.servoPosition(), 0.06, 1e-12);  // 6 rad/s for 10 ms
  Emu d(c);
  d.send(1, 1500 + 800 * 0.0015, true);  // inside the 2 mrad dead band
  d.step(50);
  EXPECT_EQ(d.hal.servoPosition(), 0.0);
}

TEST(SimulatedRig, CommandWatchdogReturnsToNeutral) {
  SimulatedRigConfig c = quiet();
  c.servo_tau = 0.0;
  c.servo_rate = 1000.0;
  c.V = 0.3;
  Emu e(c);
  e.send(1, 1500 + 800 * 0.1, true);
  e.step(99);  // t = 0.099: still within the 0.1 s timeout
  EXPECT_NEAR(e.hal.servoPosition(), 0.1, 1e-9);
  EXPECT_FALSE(e.rt.controller().watchdogTripped());
  e.step(2);
  EXPECT_TRUE(e.rt.controller().watchdogTripped());
  EXPECT_TRUE(e.rt.controller().status() & kStatusCmdWatchdog);
  EXPECT_NEAR(e.hal.servoPosition(), 0.0, 1e-9);
}

TEST(SimulatedRig, DisarmedOrEstopHoldsNeutral) {
  SimulatedRigConfig c = quiet();
  c.servo_tau = 0.0;
  c.servo_rate = 1000.0;
  c.V = 0.3;
  Emu e(c);
  e.send(1, 1700, false);
  e.step(5);
  EXPECT_EQ(e.hal.servoPosition(), 0.0);
  e.send(2, 1700, true);
  e.hal.setHardwareEstop(true);
  e.step(5);
  EXPECT_EQ(e.hal.servoPosition(), 0.0);
  EXPECT_TRUE(e.rt.controller().status() & kStatusEstop);
  // A corrupted command is ignored.
  auto b = command(3, 1700, true);
  b[20] ^= 1;
  e.hal.setHardwareEstop(false);
  e.rt.onDatagram(e.t, b.data(), b.size());
  e.step();
  EXPECT_EQ(e.rt.controller().link().stats().bad_crc, 1u);
  EXPECT_EQ(e.hal.servoPosition(), 0.0);
}

TEST(SimulatedRig, SensorsReadTheTruthAsMounted) {
  SimulatedRigConfig c = quiet();
  c.initial[trailer_model::kY] = 0.0123;
  c.initial[trailer_model::kPsi1] = -0.05;
  c.initial[trailer_model::kPsi2] = 0.2;
  c.y_offset = 5000;
  c.psi1_offset = 16380;  // wraps
  c.psi2_offset = 8000;
  c.psi2_sign = -1;
  c.V = 0.3;
  Emu e(c, ctrl(1));
  const trailer_model::State x0 = e.hal.state();
  e.step();  // the first tick reads the sensors before the model moves
  MeasurementPacket p;
  ASSERT_TRUE(e.lastMeasurement(p));
  const double k = 16384 / (2 * M_PI);
  EXPECT_EQ(p.encoder_counts, std::lround(5000 + 0.0123 * 100000));
  EXPECT_EQ(p.psi1_raw, std::lround(16380 - 0.05 * k) % 16384);
  EXPECT_EQ(p.psi2_raw, std::lround(8000 - 0.2 * k));
  EXPECT_EQ(p.belt_speed_um_s, -300000);
  EXPECT_EQ(p.controller_time_us, 1000u);
  EXPECT_EQ(p.sequence, 1u);
  EXPECT_EQ(x0[trailer_model::kY], 0.0123);
}

TEST(SimulatedRig, ControllerFilterLagsAStepByItsTimeConstant) {
  // Forward at rest, then the state jumps: the filtered reading follows 1 - exp(-t/tau).
  SimulatedRigConfig c = quiet();
  c.V = 0.3;
  c.y_offset = 0;
  Emu e(c, ctrl(1, 0.02));
  e.step();
  trailer_model::State x = trailer_model::State::Zero();
  x[trailer_model::kY] = 0.01;  // 1000 counts
  e.hal.reset(x);
  MeasurementPacket p;
  e.step(20);
  ASSERT_TRUE(e.lastMeasurement(p));
  // The model moves Y a little over 20 ms; within 3 counts of the filtered step.
  EXPECT_NEAR(p.encoder_counts, 1000.0 * (1.0 - std::exp(-0.02 / 0.02)), 3.0);
}

TEST(SimulatedRig, LinkFaultsApplyToBothDirections) {
  SimulatedRigConfig c = quiet();
  c.V = 0.3;
  Emu e(c, ctrl(1));
  e.hal.setLinkDrop(true);
  e.send(1, 1600, true);
  e.step(5);
  MeasurementPacket p;
  EXPECT_FALSE(e.lastMeasurement(p));
  EXPECT_EQ(e.rt.controller().link().stats().accepted, 0u);
  e.hal.setLinkDrop(false);
  e.send(2, 1600, true);
  e.step();
  EXPECT_TRUE(e.lastMeasurement(p));
  EXPECT_EQ(p.servo_pulse, 16000);
}

TEST(SimulatedRig, ControlSocketCommands) {
  SimulatedRigConfig c = quiet();
  c.V = 0.3;
  c.control_socket = "/tmp/rig_rt_test_ctl_" + std::to_string(::getpid());
  Emu e(c, ctrl(1));
  SimControlClient client(c.control_socket);
  std::string r;
  auto call = [&](const std::string& m) {
    EXPECT_TRUE(client.send(m));
    for (int i = 0; i < 100; ++i) {
      e.step();
      while (client.receive(r, 0)) {
        if (r.compare(0, 5, "truth") != 0) return r;
      }
    }
    return std::string("timeout");
  };
  EXPECT_EQ(call("hello").substr(0, 8), "ok hello");
  EXPECT_EQ(call("reset 0 0.01 0 0.1 0 0 0 0"), "ok reset");
  EXPECT_NEAR(e.hal.state()[trailer_model::kPsi2], 0.1, 1e-3);
  EXPECT_EQ(call("estop_button 1"), "ok estop_button");
  EXPECT_TRUE(e.rt.controller().status() & kStatusEstop);
  EXPECT_EQ(call("reset 0 nan 0 0 0 0 0 0").substr(0, 5), "error");
  EXPECT_EQ(call("faults 2 0 0 0 0 0 0 0 0 0 0 0 0 0").substr(0, 5), "error");
  EXPECT_EQ(call("faults 0.5 0 0 0 0 0 0 0.25 0 0 0 0 0 1"), "ok faults");
  EXPECT_EQ(e.hal.measurementFaults().config().loss, 0.5);
  EXPECT_TRUE(e.hal.commandFaults().config().link_drop);
  EXPECT_EQ(call("fly").substr(0, 5), "error");
  // Telemetry flows to the client that said hello.
  bool truth = false;
  for (int i = 0; i < 10 && !truth; ++i) {
    e.step();
    while (client.receive(r, 0)) truth = truth || r.compare(0, 6, "truth ") == 0;
  }
  EXPECT_TRUE(truth);
  EXPECT_EQ(splitWords(r).size(), 14u);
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

TEST(SimulatedRigConfig, ErrorsNameTheKey) {
  auto keyOf = [](std::map<std::string, std::string> kv) -> std::string {
    Config m;
    for (auto& p : kv) m.setValue(p.first, p.second);
    try {
      simulatedRigConfigFrom(m);
    } catch (const ConfigError& e) {
      return e.key();
    }
    return "";
  };
  EXPECT_EQ(keyOf({{"fault/loss", "1.5"}}), "fault/loss");
  EXPECT_EQ(keyOf({{"V", "0"}}), "V");
  EXPECT_EQ(keyOf({{"m1", "-1"}}), "m1");
  EXPECT_EQ(keyOf({{"psi2_sign", "2"}}), "psi2_sign");
  EXPECT_EQ(keyOf({{"seed", "2.5"}}), "seed");
  Config m;
  m.setValue("C_F", "60");
  const SimulatedRigConfig c = simulatedRigConfigFrom(m);
  EXPECT_EQ(c.vehicle.C_F, 60);
  EXPECT_EQ(c.vehicle.m1, 0.92);  // Table 2 otherwise
}
