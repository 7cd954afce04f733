// The bring-up self-test (rig_rt --selftest): its checks on readings made by hand, and over the
// fake FPGA (stepped by the test, no wall clock) with each fault injected.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "fake_fpga_fixture.h"
#include "rig_rt/self_test.h"

using namespace rig_rt;
using namespace rig_rt::test;
using rig_rt::fake_nifpga::lastDevice;

namespace {
const SelfTest::Check* find(const std::vector<SelfTest::Check>& v, const std::string& name) {
  for (const SelfTest::Check& c : v)
    if (c.name == name) return &c;
  return nullptr;
}

// n reads of a healthy rig: the tick +10 per read, the belt at 0.3 m/s, the encoder moving.
SelfTest healthy(int n, const std::function<void(int, HalReadings&, SelfTestProbe&, bool&)>& edit) {
  SelfTest st(SelfTestConfig{});
  for (int i = 0; i < n; ++i) {
    HalReadings r;
    r.encoder_counts = -500 + i;
    r.psi1_raw = static_cast<std::uint16_t>((16380 + i) % 16384);  // across the wrap
    r.psi2_raw = 8000;
    r.belt_speed_um_s = 300000;
    SelfTestProbe p;
    p.has_tick = true;
    p.tick = 4294967290u + 10u * static_cast<std::uint32_t>(i);  // across the U32 wrap
    bool ok = true;
    edit(i, r, p, ok);
    st.add(ok, r, p);
  }
  return st;
}
}  // namespace

TEST(SelfTest, AHealthyRigPasses) {
  const SelfTest st = healthy(100, [](int, HalReadings&, SelfTestProbe&, bool&) {});
  for (const SelfTest::Check& c : st.checks()) EXPECT_TRUE(c.ok) << c.name << ": " << c.detail;
  EXPECT_TRUE(st.passed());
  const std::string rep = st.report("nifpga", true);
  EXPECT_NE(rep.find("rig_rt selftest: hal nifpga, 100 reads in 0.10 s, servo limp"),
            std::string::npos)
      << rep;
  EXPECT_NE(rep.find("PASS  encoder: counts -500 .. -401: moving with the belt"), std::string::npos)
      << rep;
  EXPECT_NE(rep.find("PASS  psi1 (car yaw): raw 0 .. 16383 of 0 .. 16383, largest step 1 counts"),
            std::string::npos)
      << rep;
  EXPECT_NE(rep.find("PASS  belt speed: mean 0.300 m/s"), std::string::npos) << rep;
  EXPECT_NE(rep.find("rig_rt selftest: passed"), std::string::npos) << rep;
}

TEST(SelfTest, EachProblemFailsItsCheck) {
  struct Case {
    const char* check;
    std::function<void(int, HalReadings&, SelfTestProbe&, bool&)> edit;
    const char* detail;
  };
  const Case cases[] = {
      {"fpga tick", [](int, HalReadings&, SelfTestProbe& p, bool&) { p.tick = 7; },
       "not increasing"},
      {"reads",
       [](int i, HalReadings&, SelfTestProbe& p, bool& ok) {
         if (i == 50) {
           ok = false;
           p.status = -61046;
           p.status_text = "NiFpga_Status_CommunicationTimeout (-61046): no answer";
         }
       },
       "1 failed; first error: NiFpga_Status_CommunicationTimeout"},
      {"psi2 (hitch angle)",
       [](int i, HalReadings& r, SelfTestProbe&, bool&) {
         if (i == 3) r.psi2_raw = 16384;
       },
       "1 of 100 reads >= angle_counts_per_rev"},
      {"psi1 (car yaw)",
       [](int i, HalReadings& r, SelfTestProbe&, bool&) {
         if (i == 3) r.psi1_raw = 5000;  // 16384 / 16 = 1024 is the largest plausible step
       },
       "jumps > 1024 counts"},
      {"encoder", [](int, HalReadings& r, SelfTestProbe&, bool&) { r.encoder_counts = 12; },
       "not moving while the belt runs (0.300 m/s)"},
      {"belt speed",
       [](int, HalReadings& r, SelfTestProbe&, bool&) { r.belt_speed_um_s = 6000000; },
       "implausible"},
      {"e-stop", [](int i, HalReadings& r, SelfTestProbe&, bool&) { r.estop_pressed = i > 90; },
       "9 of 100 reads: pressed"},
      {"servo fault", [](int, HalReadings& r, SelfTestProbe&, bool&) { r.servo_fault = true; },
       "100 of 100 reads"},
      {"encoder fault", [](int, HalReadings& r, SelfTestProbe&, bool&) { r.encoder_fault = true; },
       "the encoder reports"},
      {"angle fault", [](int, HalReadings& r, SelfTestProbe&, bool&) { r.angle_fault = true; },
       "a rotary sensor"},
  };
  for (const Case& c : cases) {
    const SelfTest st = healthy(100, c.edit);
    const auto v = st.checks();
    for (const SelfTest::Check& k : v) {
      if (k.name == c.check) {
        EXPECT_FALSE(k.ok) << c.check;
        EXPECT_NE(k.detail.find(c.detail), std::string::npos) << c.check << ": " << k.detail;
      } else {
        EXPECT_TRUE(k.ok) << c.check << " made " << k.name << " fail: " << k.detail;
      }
    }
    EXPECT_FALSE(st.passed());
    EXPECT_NE(st.report("nifpga", true).find(std::string("FAILED: ") + c.check), std::string::npos);
  }
}

TEST(SelfTest, ABeltAtRestDoesNotCheckTheEncoder) {
  const SelfTest st = healthy(100, [](int, HalReadings& r, SelfTestProbe&, bool&) {
    r.belt_speed_um_s = 0;
    r.encoder_counts = 3;
  });
  const auto v = st.checks();
  ASSERT_TRUE(find(v, "encoder"));
  EXPECT_TRUE(find(v, "encoder")->ok);
  EXPECT_NE(find(v, "encoder")->detail.find("belt stopped, movement not checked"),
            std::string::npos);
}

namespace {
// rig_rt --selftest's run over the fake FPGA, stepped: one FPGA loop per read, 1 s.
struct SelfTestRun {
  bool passed;
  std::string report;
};
SelfTestRun overTheFake(const std::string& inject) {
  FakeBitfile b("V: -0.3\ninitial/psi1: 0.02\ninitial/psi2: 0.03\n" + inject);
  NiFpgaConfig c = halConfig(b);
  c.servo_enable = false;
  NiFpgaHal hal(c);
  auto dev = lastDevice();
  SelfTestConfig sc;
  sc.duration = 1.0;
  char* buf = nullptr;
  std::size_t len = 0;
  std::FILE* out = open_memstream(&buf, &len);
  const bool ok = runSelfTest(
      hal, sc,
      [&](long k) {
        dev->step();
        return 0.001 * static_cast<double>(k);
      },
      probeHal, out);
  std::fclose(out);
  SelfTestRun r{ok, std::string(buf, len)};
  std::free(buf);
  EXPECT_FALSE(dev->servoEnable()) << "the self-test enabled the servo";
  EXPECT_EQ(dev->outputPulse(), 0);
  return r;
}
}  // namespace

TEST(SelfTest, OverTheFakeFpgaAHealthyRigPasses) {
  const SelfTestRun r = overTheFake("");
  EXPECT_TRUE(r.passed) << r.report;
  EXPECT_NE(r.report.find("servo limp (ServoEnable false)"), std::string::npos) << r.report;
  // Read k follows loop k + 1: ticks 1 .. 1000.
  EXPECT_NE(r.report.find("PASS  fpga tick: FpgaTick 1 -> 1000 (+999)"), std::string::npos)
      << r.report;
  EXPECT_NE(r.report.find("moving with the belt"), std::string::npos) << r.report;
}

TEST(SelfTest, OverTheFakeFpgaEachInjectedFaultFails) {
  struct Case {
    const char* inject;
    const char* line;
  };
  const Case cases[] = {
      {"inject/estop: 1", "FAIL  e-stop: 1000 of 1000 reads: pressed"},
      {"inject/servo_fault: 1", "FAIL  servo fault"},
      {"inject/encoder_fault: 1", "FAIL  encoder fault"},
      {"inject/angle_fault: 1", "FAIL  angle fault"},
      // The loop that reaches 200 stops the tick: 1 .. 199, then 801 reads of 199 (the first 4
      // pass, fpga_stale_reads = 5).
      {"inject/stall_after: 200", "FAIL  fpga tick: FpgaTick 1 -> 199 (+198): stopped"},
      {"inject/stall_after: 200",
       "FAIL  reads: 203 of 1000 reads ok; 797 failed (797 with a "
       "stalled FPGA tick)"},
      {"inject/stall_after: 0", "FAIL  fpga tick: FpgaTick 0 -> 0 (+0): not increasing"},
      {"inject/read_error: 1",
       "FAIL  reads: 0 of 1000 reads ok; 1000 failed; first error: "
       "NiFpga_Status_CommunicationTimeout"},
      {"inject/encoder_stuck: 1", "FAIL  encoder"},
      {"inject/psi1_raw: 20000", "FAIL  psi1 (car yaw): raw 20000 .. 20000"},
      {"inject/psi2_raw: 16384", "FAIL  psi2 (hitch angle)"},
  };
  for (const Case& c : cases) {
    const SelfTestRun r = overTheFake(c.inject);
    EXPECT_FALSE(r.passed) << c.inject << "\n" << r.report;
    EXPECT_NE(r.report.find(c.line), std::string::npos) << c.inject << "\n" << r.report;
    EXPECT_NE(r.report.find("rig_rt selftest: FAILED"), std::string::npos) << r.report;
  }
}
