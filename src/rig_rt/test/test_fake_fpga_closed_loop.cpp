// rig_rt --hal nifpga over the fake FPGA in a closed loop, as a process on the wall clock: the
// program rig_rt_fake_fpga (rig_rt's own sources, NiFpgaHal, the fake whose clock runs free),
// SCHED_FIFO 80 as on the cRIO, protocol v1 on loopback; this test is the PC: eq. (15) with
// rig_driver/config/rig_gains.yaml's gains (V = -0.3 m/s) on the published measurements,
// converted to SI with the mounting (offsets 0, signs +1). From psi2 = 0.08 rad, Y = 2 cm the
// rig must settle: the published hitch angle and position stay small in the last second.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <string>
#include <thread>

#include "fake_fpga_fixture.h"
#include "rig_rt/udp_socket.h"

using namespace rig_rt;
using namespace rig_rt::test;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kK = 16384.0 / (2.0 * kPi);  // [counts/rad]

double angle(std::uint16_t raw) {
  const double a = raw / kK;
  return a > kPi ? a - 2 * kPi : a;
}
}  // namespace

TEST(FakeFpgaClosedLoop, RigRtOverTheFakeFpgaKeepsTheRigStable) {
  FakeBitfile b("clock: free\nV: -0.3\ninitial/psi2: 0.08\ninitial/Y: 0.02\n");
  UdpSocket pc(makeAddress("127.0.0.1", 0, "pc"), makeAddress("127.0.0.1", 9, "rig"));
  const int pc_port = ntohs(pc.localAddress().sin_port);
  const std::string conf = b.path() + ".conf", port_file = b.path() + ".port",
                    log = b.path() + ".log";
  std::ofstream(conf) << "allow_unauthenticated: true\nfpga_bitfile: " << b.path()
                      << "\nrig_host: 127.0.0.1\nrig_port: 0\ndriver_host: 127.0.0.1\n"
                      << "driver_port: " << pc_port << "\nreport_period: 0\n";
  const std::string base = std::string(RIG_RT_CONFIG_DIR) + "/rig.conf";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen(log.c_str(), "w", stderr);
    execl(RIG_RT_FAKE_BIN, RIG_RT_FAKE_BIN, "--hal", "nifpga", "--config", base.c_str(), "--config",
          conf.c_str(), "--port-file", port_file.c_str(), "--duration", "7", "--rt-priority", "80",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int rig_port = 0;
  for (int i = 0; i < 500 && rig_port == 0; ++i) {
    std::ifstream f(port_file);
    if (!(f >> rig_port)) rig_port = 0;
    if (rig_port == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_NE(rig_port, 0) << "no port file";
  pc.setPeer(makeAddress("127.0.0.1", rig_port, "rig"));

  std::uint32_t seq = 0;
  long measurements = 0;
  double first_psi2 = 0.0, late_max_psi2 = 0.0, late_max_Y = 0.0;
  bool armed_seen = false;
  const auto start = std::chrono::steady_clock::now();
  std::uint8_t buf[kMaxDatagram];
  for (;;) {
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (t > 6.0) break;
    const UdpSocket::Datagram d = pc.receive(buf, sizeof buf, 20);
    MeasurementPacket m;
    if (d.size == 0 || !d.from_peer || decode(buf, d.size, m) != DecodeStatus::kOk) continue;
    const double Y = m.encoder_counts / 100000.0, psi1 = angle(m.psi1_raw),
                 psi2 = angle(m.psi2_raw);
    if (measurements++ == 0) first_psi2 = psi2;
    armed_seen = armed_seen || (m.status & kStatusArmed);
    if (t > 5.0) {
      late_max_psi2 = std::max(late_max_psi2, std::abs(psi2));
      late_max_Y = std::max(late_max_Y, std::abs(Y));
    }
    const double delta = -(8.0 * psi1 + 10.0 * psi2 - 10.0 * Y);
    const auto cmd = command(++seq, 1500.0 + 800.0 * delta, kFlagArm);
    pc.send(cmd.data(), cmd.size());
  }
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream lf(log);
  const std::string err((std::istreambuf_iterator<char>(lf)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << err;
  EXPECT_NE(err.find("hal nifpga"), std::string::npos) << err;
  // 250 Hz for about 6 s, less what the start takes.
  EXPECT_GT(measurements, 1000) << err;
  EXPECT_TRUE(armed_seen);
  EXPECT_GT(first_psi2, 0.05) << "the start was not perturbed";
  EXPECT_LT(late_max_psi2, 0.01) << err;
  EXPECT_LT(late_max_Y, 0.01) << err;
  std::remove(conf.c_str());
  std::remove(log.c_str());
  std::remove(port_file.c_str());
}
