// NiFpgaHal over the fake FPGA (test/fake_nifpga), its clock stepped by the test: no wall clock.
// The register conversions against values worked out by hand, the stalled FpgaTick, each fault
// bit, the e-stop, a wrong bitfile, the neutral pulse and ServoEnable = false on every exit
// path, the VI's own heartbeat fallback; the states published through NiFpgaHal against those
// of the simulated rig (--hal sim) for the same physics; and a closed loop through NiFpgaHal.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "fake_fpga_fixture.h"
#include "rig_rt/rig_runtime.h"
#include "rig_rt/simulated_rig.h"

using namespace rig_rt;
using namespace rig_rt::test;
namespace td = trailer_model;
using rig_rt::fake_nifpga::FakeFpga;
using rig_rt::fake_nifpga::lastDevice;

namespace {
using Write = std::pair<std::uint32_t, std::uint64_t>;  // (register, value) written
constexpr double kPi = 3.14159265358979323846;
constexpr double kK = 16384.0 / (2.0 * kPi);  // rotary sensor [counts/rad]

td::State state(double Y, double psi1, double psi2) {
  td::State x = td::State::Zero();
  x[td::kY] = Y;
  x[td::kPsi1] = psi1;
  x[td::kPsi2] = psi2;
  return x;
}
}  // namespace

// Counts of the registers as NiFpgaHal reads them, against the FPGA counters' quantisation
// (floor) worked out by hand, and back to SI with the mounting (what the PC's calibration does).
TEST(NiFpgaHal, ConvertsTheRegistersAsWorkedOutByHand) {
  FakeBitfile b(
      "y_offset: 1000\ny_sign: -1\npsi1_offset: 100\npsi2_offset: 8000\npsi2_sign: -1\n"
      "V: -0.3\n");
  NiFpgaHal hal(halConfig(b));
  auto dev = lastDevice();
  ASSERT_TRUE(dev);
  dev->reset(state(0.0123456, 0.1, -0.2));
  dev->step();  // one loop: the tick changes; the indicators of the model one step later
  dev->reset(state(0.0123456, 0.1, -0.2));
  HalReadings r;
  ASSERT_TRUE(hal.read(0.0, r));
  // Encoder: 1000 - 0.0123456 m * 100000 counts/m = 1000 - 1234.56 = -234.56 -> floor -235.
  EXPECT_EQ(r.encoder_counts, -235);
  // psi1: 100 + 0.1 rad * 16384 / 2 pi (= 260.76) = 360.76 -> 360.
  EXPECT_EQ(r.psi1_raw, 360);
  // psi2: 8000 - (-0.2) * 2607.59 = 8521.52 -> 8521.
  EXPECT_EQ(r.psi2_raw, 8521);
  // Belt: V = -0.3 m/s (reversing) -> +300000 um/s.
  EXPECT_EQ(r.belt_speed_um_s, 300000);
  EXPECT_FALSE(r.estop_pressed || r.servo_fault || r.encoder_fault || r.angle_fault);
  // Back to SI: within one count of the truth, 1e-5 m and 2 pi / 16384 = 3.835e-4 rad.
  const double Y = -1.0 * (r.encoder_counts - 1000.0) / 100000.0;  // 0.01235 m
  const double psi1 = (r.psi1_raw - 100.0) / kK;                   // 0.099710 rad
  const double psi2 = -1.0 * (r.psi2_raw - 8000.0) / kK;           // -0.199802 rad
  EXPECT_NEAR(Y, 0.01235, 1e-12);
  EXPECT_NEAR(Y, 0.0123456, 1e-5);
  EXPECT_NEAR(psi1, 260.0 / kK, 1e-12);
  EXPECT_NEAR(psi1, 0.1, 2 * kPi / 16384);
  EXPECT_NEAR(psi2, -521.0 / kK, 1e-12);
  EXPECT_NEAR(psi2, -0.2, 2 * kPi / 16384);

  // A negative angle wraps: psi1 = -0.1 rad, offset 100: 100 - 260.76 = -160.76 -> floor -161
  // -> 16384 - 161 = 16223. Negative encoder counts keep their sign through the I32 register.
  dev->reset(state(0.5, -0.1, 0.0));
  dev->step();
  dev->reset(state(0.5, -0.1, 0.0));
  ASSERT_TRUE(hal.read(0.0, r));
  EXPECT_EQ(r.psi1_raw, 16223);
  EXPECT_EQ(r.encoder_counts, 1000 - 50000);
  EXPECT_EQ(r.psi2_raw, 8000);

  // The servo: the pulse in 0.1 us goes to ServoPulse unchanged; 1600 us is 100 us right of
  // neutral, 100 / 800 us/rad = 0.125 rad of steering; RtHeartbeat +1 per write.
  const std::uint32_t hb = dev->heartbeat();
  hal.writeServoPulse(0.0, 16000);
  EXPECT_EQ(dev->servoPulseControl(), 16000);
  EXPECT_EQ(dev->heartbeat(), hb + 1);
  EXPECT_TRUE(dev->servoEnable());
  dev->step();
  EXPECT_EQ(dev->outputPulse(), 16000);
  EXPECT_NEAR(dev->rig().servoTarget(), 0.125, 1e-12);
}

TEST(NiFpgaHal, OpensAtNeutralWithTheServoEnabled) {
  FakeBitfile b;
  NiFpgaHal hal(halConfig(b));
  auto dev = lastDevice();
  // 1500 us -> 15000 [0.1 us], before ServoEnable.
  const auto w = dev->writes();
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], Write(NiFpga_RigIo_ControlU16_ServoPulse, 15000));
  EXPECT_EQ(w[1], Write(NiFpga_RigIo_ControlBool_ServoEnable, 1));
}

// FpgaTick unchanged: reads 1 .. stale_reads - 1 after the last change succeed, read
// stale_reads fails; a moving tick recovers at once.
TEST(NiFpgaHal, DetectsAStalledTickAfterStaleReads) {
  for (int stale : {1, 5}) {
    FakeBitfile b;
    NiFpgaHal hal(halConfig(b, stale));
    auto dev = lastDevice();
    HalReadings r;
    for (int i = 0; i < 10; ++i) {
      dev->step();
      ASSERT_TRUE(hal.read(0.0, r)) << i;
    }
    dev->setStalled(true);
    dev->step(3);  // the VI's loop stopped: the tick stays
    for (int i = 1; i < stale; ++i) EXPECT_TRUE(hal.read(0.0, r)) << stale << " " << i;
    EXPECT_FALSE(hal.read(0.0, r)) << stale;
    EXPECT_TRUE(hal.stale());
    EXPECT_FALSE(hal.read(0.0, r));
    dev->setStalled(false);
    dev->step();
    EXPECT_TRUE(hal.read(0.0, r));
    EXPECT_FALSE(hal.stale());
  }
}

TEST(NiFpgaHal, TwoReadsInOneFpgaLoopAreNotStale) {
  FakeBitfile b;
  NiFpgaHal hal(halConfig(b, 2));
  auto dev = lastDevice();
  HalReadings r;
  dev->step();
  EXPECT_TRUE(hal.read(0.0, r));
  EXPECT_TRUE(hal.read(0.0, r));  // the same tick once more: 1 < 2
  EXPECT_FALSE(hal.read(0.0, r));
}

TEST(NiFpgaHal, AFailedRegisterReadIsAFailedRead) {
  FakeBitfile b;
  NiFpgaHal hal(halConfig(b));
  auto dev = lastDevice();
  HalReadings r;
  dev->step();
  ASSERT_TRUE(hal.read(0.0, r));
  dev->setReadError(true);
  dev->step();
  EXPECT_FALSE(hal.read(0.0, r));
  EXPECT_EQ(hal.lastStatus(), NiFpga_Status_CommunicationTimeout);
  EXPECT_NE(niFpgaStatusText(hal.lastStatus()).find("CommunicationTimeout"), std::string::npos);
  dev->setReadError(false);
  dev->step();
  EXPECT_TRUE(hal.read(0.0, r));
}

// Each fault bit alone reaches its reading and, through the controller, its status bit (and
// the neutral pulse: e-stop and servo fault).
TEST(NiFpgaHal, EachFaultBit) {
  struct Case {
    const char* name;
    void (FakeFpga::*set)(bool);
    bool HalReadings::*bit;
    std::uint16_t status;
  };
  const Case cases[] = {
      {"estop", &FakeFpga::setEstop, &HalReadings::estop_pressed, kStatusEstop},
      {"servo", &FakeFpga::setServoFault, &HalReadings::servo_fault, kStatusServoFault},
      {"encoder", &FakeFpga::setEncoderFault, &HalReadings::encoder_fault, kStatusEncoderFault},
      {"angle", &FakeFpga::setAngleFault, &HalReadings::angle_fault, kStatusAngleFault},
  };
  for (const Case& c : cases) {
    FakeBitfile b;
    NiFpgaHal hal(halConfig(b));
    auto dev = lastDevice();
    RigRuntime rt(controllerConfig(), hal);
    dev->step();
    HalReadings r;
    ASSERT_TRUE(hal.read(0.0, r));
    EXPECT_FALSE(r.*c.bit) << c.name;
    ((*dev).*c.set)(true);
    dev->step();
    ASSERT_TRUE(hal.read(0.0, r));
    EXPECT_TRUE(r.*c.bit) << c.name;
    int set = r.estop_pressed + r.servo_fault + r.encoder_fault + r.angle_fault;
    EXPECT_EQ(set, 1) << c.name;
    rt.tick(0.001);
    EXPECT_TRUE(rt.controller().status() & c.status) << c.name;
    ((*dev).*c.set)(false);
    dev->step();
    ASSERT_TRUE(hal.read(0.0, r));
    EXPECT_FALSE(r.*c.bit) << c.name;
  }
}

// Armed and following the PC at 1600 us; the e-stop input: neutral at the next period, latched
// after its release until the PC disarms.
TEST(NiFpgaHal, EstopGivesNeutralAndLatches) {
  FakeBitfile b;
  NiFpgaHal hal(halConfig(b));
  auto dev = lastDevice();
  RigControllerConfig cc = controllerConfig();
  cc.servo_max_rate = 1e6;
  RigRuntime rt(cc, hal);
  std::uint32_t seq = 0;
  double t = 0.0;
  auto period = [&](double pulse_us, std::uint16_t flags) {
    t += 0.001;
    const auto cmd = command(++seq, pulse_us, flags);
    rt.onDatagram(t, cmd.data(), cmd.size());
    rt.tick(t);
    dev->step();
  };
  for (int i = 0; i < 20; ++i) period(1600, kFlagArm);
  EXPECT_TRUE(rt.controller().applying());
  EXPECT_EQ(dev->servoPulseControl(), 16000);
  EXPECT_EQ(dev->outputPulse(), 16000);
  dev->setEstop(true);
  dev->step();
  period(1600, kFlagArm);
  EXPECT_TRUE(rt.controller().estopLatched());
  EXPECT_EQ(dev->servoPulseControl(), 15000);
  EXPECT_EQ(dev->outputPulse(), 15000);
  dev->setEstop(false);
  for (int i = 0; i < 20; ++i) period(1600, kFlagArm);
  EXPECT_EQ(dev->servoPulseControl(), 15000);  // latched: the PC must disarm first
  period(1500, 0);
  EXPECT_FALSE(rt.controller().estopLatched());
  for (int i = 0; i < 20; ++i) period(1600, kFlagArm);
  EXPECT_EQ(dev->servoPulseControl(), 16000);
}

TEST(NiFpgaHal, AWrongBitfileIsAClearError) {
  const int init = fake_nifpga::initializeCount();
  const int open = fake_nifpga::openSessions();
  {
    FakeBitfile b("");
    std::ofstream(b.path()) << "signature: 0123456789ABCDEF0123456789ABCDEF\n";
    try {
      NiFpgaHal hal(halConfig(b));
      FAIL() << "opened a bitfile of another signature";
    } catch (const std::runtime_error& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find("NiFpga Open('" + b.path() + "', resource 'RIO0') failed"),
                std::string::npos)
          << w;
      EXPECT_NE(w.find("NiFpga_Status_SignatureMismatch (-63106)"), std::string::npos) << w;
      EXPECT_NE(w.find("-DNIFPGA_BITFILE_HEADER"), std::string::npos) << w;
    }
  }
  {
    NiFpgaConfig c;
    c.bitfile = "/nonexistent/rig_io.lvbitx";
    try {
      NiFpgaHal hal(c);
      FAIL() << "opened a missing bitfile";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("BitfileReadError"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("fpga_bitfile"), std::string::npos) << e.what();
    }
  }
  {
    FakeBitfile b;
    NiFpgaConfig c = halConfig(b);
    c.resource = "RIO7";
    EXPECT_THROW(NiFpgaHal hal(c), std::runtime_error);
  }
  // NiFpga_Finalize after every failed open, no session left.
  EXPECT_EQ(fake_nifpga::initializeCount(), init);
  EXPECT_EQ(fake_nifpga::openSessions(), open);
}

// The end of every session: ServoPulse neutral, then ServoEnable false, then the close.
void expectSafeClose(const FakeFpga& dev) {
  EXPECT_TRUE(dev.closed());
  EXPECT_EQ(dev.pulseAtClose(), 15000);
  EXPECT_FALSE(dev.enableAtClose());
  const auto w = dev.writes();
  ASSERT_GE(w.size(), 2u);
  EXPECT_EQ(w[w.size() - 2], Write(NiFpga_RigIo_ControlU16_ServoPulse, 15000));
  EXPECT_EQ(w[w.size() - 1], Write(NiFpga_RigIo_ControlBool_ServoEnable, 0));
}

TEST(NiFpgaHal, NeutralAndLimpOnEveryExitPath) {
  const int init = fake_nifpga::initializeCount();
  {  // the normal end
    FakeBitfile b;
    std::shared_ptr<FakeFpga> dev;
    {
      NiFpgaHal hal(halConfig(b));
      dev = lastDevice();
      hal.writeServoPulse(0.0, 17000);
      dev->step();
      EXPECT_EQ(dev->outputPulse(), 17000);
    }
    expectSafeClose(*dev);
  }
  {  // an exception thrown while the servo is deflected
    FakeBitfile b;
    std::shared_ptr<FakeFpga> dev;
    try {
      NiFpgaHal hal(halConfig(b));
      dev = lastDevice();
      hal.writeServoPulse(0.0, 12000);
      throw std::runtime_error("a failure in the loop");
    } catch (const std::runtime_error&) {
    }
    ASSERT_TRUE(dev);
    expectSafeClose(*dev);
  }
  {  // the constructor fails after the open (ServoEnable cannot be set): no destructor runs
    FakeBitfile b("inject/enable_error: 1");
    try {
      NiFpgaHal hal(halConfig(b));
      FAIL() << "ServoEnable failed without an error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("write ServoEnable failed: NiFpga_Status_HardwareFault"),
                std::string::npos)
          << e.what();
    }
    expectSafeClose(*lastDevice());
  }
  {  // through the program's runtime: a RigRuntime destroyed with the HAL
    FakeBitfile b;
    std::shared_ptr<FakeFpga> dev;
    {
      auto hal = std::make_unique<NiFpgaHal>(halConfig(b));
      dev = lastDevice();
      RigRuntime rt(controllerConfig(), *hal);
      for (int i = 1; i <= 10; ++i) {
        const auto cmd = command(static_cast<std::uint32_t>(i), 1700, kFlagArm);
        rt.onDatagram(i * 0.001, cmd.data(), cmd.size());
        rt.tick(i * 0.001);
        dev->step();
      }
      EXPECT_GT(dev->servoPulseControl(), 15000);
    }
    expectSafeClose(*dev);
  }
  EXPECT_EQ(fake_nifpga::initializeCount(), init);
}

// The self-test's mode: ServoEnable false from the start, no pulses at all.
TEST(NiFpgaHal, ServoLimpWhenNotEnabled) {
  FakeBitfile b;
  NiFpgaConfig c = halConfig(b);
  c.servo_enable = false;
  NiFpgaHal hal(c);
  auto dev = lastDevice();
  hal.writeServoPulse(0.0, 15000);
  dev->step(5);
  EXPECT_FALSE(dev->servoEnable());
  EXPECT_EQ(dev->outputPulse(), 0);
}

// The VI's own fallback (20 ms = 20 loops at 1 kHz without a change of RtHeartbeat): a hung RT
// program leaves the servo at neutral, whatever pulse it wrote last.
TEST(NiFpgaHal, TheFpgaFallsBackToNeutralWhenTheHeartbeatStops) {
  FakeBitfile b;
  NiFpgaHal hal(halConfig(b));
  auto dev = lastDevice();
  for (int i = 0; i < 50; ++i) {
    hal.writeServoPulse(0.0, 18000);
    dev->step();
    ASSERT_EQ(dev->outputPulse(), 18000) << i;
  }
  // The last change was seen in the last loop; 19 more loops still drive, the 20th falls back.
  for (int i = 1; i < 20; ++i) {
    dev->step();
    EXPECT_EQ(dev->outputPulse(), 18000) << i;
  }
  dev->step();
  EXPECT_TRUE(dev->heartbeatFallback());
  EXPECT_EQ(dev->outputPulse(), 15000);
  hal.writeServoPulse(0.0, 18000);  // the RT side back
  dev->step();
  EXPECT_FALSE(dev->heartbeatFallback());
  EXPECT_EQ(dev->outputPulse(), 18000);
}

namespace {
// What the rig publishes: the measurement packets of a RigRuntime.
std::vector<MeasurementPacket> drain(RigRuntime& rt, double t) {
  std::vector<MeasurementPacket> v;
  std::uint8_t out[kMaxDatagram];
  for (std::size_t n; (n = rt.popOutgoing(t, out)) != 0;) {
    MeasurementPacket p;
    if (decode(out, n, p) == DecodeStatus::kOk) v.push_back(p);
  }
  return v;
}

// The difference a - b of two rotary readings on the circle, in (-cpr/2, cpr/2].
long circular(long a, long b) {
  long d = ((a - b) % 16384 + 16384) % 16384;
  return d > 8192 ? d - 16384 : d;
}
}  // namespace

// The same physics behind --hal sim and behind NiFpgaHal over the fake, the same commands (an
// armed sine on the steering, open loop so that the physics stay the same): every published
// measurement agrees but for the sensors' quantisation. The simulated rig rounds, the FPGA's
// counters floor; round(x) - floor(x) is 0 or 1, the controller's filter is a weighted mean
// (weights summing to 1), so the filtered difference stays in [0, 1] and after the packet's
// rounding (monotone, round(v + 1) = round(v) + 1) it is 0 or 1 count: 1e-5 m and
// 2 pi / 16384 = 3.8e-4 rad. Everything else is equal.
TEST(NiFpgaHal, PublishesTheStatesOfTheSimulatedRigButForQuantisation) {
  const std::string keys = "V: -0.3\ninitial/psi2: 0.02\ninitial/Y: 0.003\n";
  FakeBitfile b(keys);
  NiFpgaHal hal(halConfig(b));
  auto dev = lastDevice();
  Config simcfg;
  simcfg.loadText(keys + "encoder_noise: 0\nangle_noise: 0\n", "test");
  SimulatedRig sim(simulatedRigConfigFrom(simcfg));
  RigRuntime rt_fpga(controllerConfig(), hal), rt_sim(controllerConfig(), sim);
  long packets = 0, enc_diff = 0, angle_diff = 0;
  double max_psi2 = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    const double t = k * 0.001;  // both clocks: k periods
    if (k % 4 == 1) {
      const double pulse = 1500.0 + 40.0 * std::sin(2.0 * kPi * 0.7 * t);
      const auto cmd = command(static_cast<std::uint32_t>(k), pulse, kFlagArm);
      rt_fpga.onDatagram(t, cmd.data(), cmd.size());
      rt_sim.onDatagram(t, cmd.data(), cmd.size());
    }
    rt_fpga.tick(t);
    rt_sim.tick(t);
    dev->step();  // the FPGA's loop between two RT periods
    const auto a = drain(rt_fpga, t), s = drain(rt_sim, t);
    ASSERT_EQ(a.size(), s.size()) << k;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ++packets;
      ASSERT_EQ(a[i].sequence, s[i].sequence);
      EXPECT_EQ(a[i].controller_time_us, s[i].controller_time_us);
      EXPECT_EQ(a[i].status, s[i].status) << k;
      EXPECT_EQ(a[i].servo_pulse, s[i].servo_pulse) << k;
      EXPECT_EQ(a[i].belt_speed_um_s, s[i].belt_speed_um_s);
      EXPECT_EQ(a[i].last_command_sequence, s[i].last_command_sequence);
      const long de = static_cast<long>(s[i].encoder_counts) - a[i].encoder_counts;
      const long d1 = circular(s[i].psi1_raw, a[i].psi1_raw);
      const long d2 = circular(s[i].psi2_raw, a[i].psi2_raw);
      EXPECT_TRUE(de == 0 || de == 1) << k << " " << de;
      EXPECT_TRUE(d1 == 0 || d1 == 1) << k << " " << d1;
      EXPECT_TRUE(d2 == 0 || d2 == 1) << k << " " << d2;
      enc_diff += de != 0;
      angle_diff += (d1 != 0) + (d2 != 0);
    }
    // The physics are the same model stepped the same way: equal states.
    for (int j = 0; j < td::kStateSize; ++j)
      ASSERT_EQ(dev->rig().state()[j], sim.state()[j]) << k << " " << j;
    max_psi2 = std::max(max_psi2, std::abs(sim.state()[td::kPsi2]));
  }
  EXPECT_EQ(packets, 750);
  // The comparison saw moving states and both quantisations.
  EXPECT_GT(max_psi2, 0.02);
  EXPECT_GT(enc_diff, 0);
  EXPECT_GT(angle_diff, 0);
  EXPECT_LT(enc_diff, packets);
}

namespace {
// The PC's side in one process: eq. (15), delta = -(P_psi1 psi1 + P_psi2 psi2 + P_Y Y) with
// rig_driver/config/rig_gains.yaml's gains for V = -0.3 m/s (checked stable there by
// test_rig_gains), on the measurements converted to SI with the mounting (offsets 0, signs +1),
// sent back as the servo pulse center + 800 us/rad * delta. Returns |psi2| at the end [rad],
// or a large value when jackknifed.
double closedLoop(bool control, double seconds) {
  FakeBitfile b("V: -0.3\ninitial/psi2: 0.08\ninitial/Y: 0.02\n");
  NiFpgaHal hal(halConfig(b));
  auto dev = lastDevice();
  RigRuntime rt(controllerConfig(), hal);
  std::uint32_t seq = 0;
  const int n = static_cast<int>(std::lround(seconds / 0.001));
  for (int k = 1; k <= n; ++k) {
    const double t = k * 0.001;
    rt.tick(t);
    dev->step();
    for (const MeasurementPacket& m : drain(rt, t)) {
      const double Y = m.encoder_counts / 100000.0;
      auto angle = [](std::uint16_t raw) {
        const double a = raw / kK;
        return a > kPi ? a - 2 * kPi : a;
      };
      const double delta =
          control ? -(8.0 * angle(m.psi1_raw) + 10.0 * angle(m.psi2_raw) - 10.0 * Y) : 0.0;
      const auto cmd = command(++seq, 1500.0 + 800.0 * delta, kFlagArm);
      rt.onDatagram(t, cmd.data(), cmd.size());
    }
    if (dev->rig().jackknifed()) return 1e9;
  }
  EXPECT_LT(std::abs(dev->rig().state()[td::kY]), control ? 0.01 : 1e9);
  return std::abs(dev->rig().state()[td::kPsi2]);
}
}  // namespace

TEST(NiFpgaHal, ClosedLoopThroughTheHalKeepsTheRigStable) {
  // From psi2 = 0.08 rad and Y = 2 cm: settled within 10 s of model time.
  EXPECT_LT(closedLoop(true, 10.0), 0.005);
  // Without the feedback (neutral steering) reversing is unstable: the same start jackknifes or
  // grows, so the check above can fail.
  EXPECT_GT(closedLoop(false, 10.0), 0.08);
}
