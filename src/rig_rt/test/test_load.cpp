// Load: rig_rt --hal sim (SCHED_FIFO when allowed) under a CPU hog on every core (stress-ng,
// bounded in time), inside the machine-wide lock of the heavy tests. The test is the PC: it
// sends armed commands with wild pulses (outside the servo's range, full swings every period)
// for 8 s, then stops. Every measurement must show a pulse in [servo_min, servo_max], moving at
// most servo_max_rate (or via neutral), neutral whenever the rig is not armed, and neutral from
// command_timeout after the rig had the last command (its echo). The jitter and overrun figures
// of rig_rt's own report are printed.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "rig_rt/protocol.h"
#include "rig_rt/secure_link.h"
#include "rig_rt/udp_socket.h"

using namespace rig_rt;
using Clock = std::chrono::steady_clock;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

pid_t spawn(const std::vector<std::string>& args, const std::string& err) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (!err.empty()) freopen(err.c_str(), "w", stderr);
    freopen("/dev/null", "w", stdout);
    std::vector<char*> v;
    for (const std::string& a : args) v.push_back(const_cast<char*>(a.c_str()));
    v.push_back(nullptr);
    execv(v[0], v.data());
    _exit(127);
  }
  return pid;
}
// Every measurement: the pulse in [servo_min, servo_max] (sim.conf: 1000 .. 2000 us), moving at
// most rate [us/s] (or via neutral), neutral when not armed, and neutral with the watchdog bit
// from timeout [s] after the echo of the last command (last_seq). e: rig_rt's stderr.
void checkMeasurements(const std::vector<MeasurementPacket>& got, std::uint32_t last_seq,
                       double timeout, double rate, const std::string& e) {
  int armed = 0;
  double t_echo = -1.0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const MeasurementPacket& m = got[i];
    const double t = 1e-6 * static_cast<double>(m.controller_time_us);
    EXPECT_GE(m.servo_pulse, 10000) << i;
    EXPECT_LE(m.servo_pulse, 20000) << i;
    if (!(m.status & kStatusArmed)) {
      EXPECT_EQ(m.servo_pulse, 15000) << i;
    }
    if (m.status & kStatusArmed) ++armed;
    if (i > 0 && got[i - 1].controller_time_us < m.controller_time_us) {
      const double dt = t - 1e-6 * static_cast<double>(got[i - 1].controller_time_us);
      const double step = 0.1 * std::abs(double(m.servo_pulse) - double(got[i - 1].servo_pulse));
      const double from_neutral = 0.1 * std::abs(double(m.servo_pulse) - 15000.0);
      // Allowed: the rate over dt, dt's rounding to the 1 us stamps, the 0.1 us pulse unit.
      const double bound = rate * (dt + 1e-6) + 0.1 + 1e-9;
      EXPECT_TRUE(step <= bound || from_neutral <= bound)
          << i << ": " << step << " us in " << dt << " s";
    }
    if (t_echo < 0.0 && m.last_command_sequence == last_seq) t_echo = t;
    if (t_echo >= 0.0 && t >= t_echo + timeout) {
      EXPECT_EQ(m.servo_pulse, 15000) << "not neutral " << (t - t_echo) << " s after the echo";
      EXPECT_TRUE(m.status & kStatusCmdWatchdog);
    }
  }
  EXPECT_GT(armed, 100) << e;  // the loop really followed the PC under load
  ASSERT_GE(t_echo, 0.0) << "the last command was never echoed";
  EXPECT_GE(1e-6 * got.back().controller_time_us, t_echo + timeout + 0.2) << "ran long enough";
}
}  // namespace

TEST(Load, ServoStaysSafeUnderCpuHog) {
  // Heavy tests take turns across test runs on this machine.
  const int lock = open("/tmp/trailer_suite_heavy.lock", O_CREAT | O_RDWR | O_CLOEXEC, 0666);
  ASSERT_GE(lock, 0);
  ASSERT_EQ(flock(lock, LOCK_EX), 0);

  const std::string tag = std::to_string(getpid());
  const std::string port_file = "/tmp/rig_rt_load_" + tag + ".port";
  const std::string err = "/tmp/rig_rt_load_" + tag + ".err";
  const std::string key = "/tmp/rig_rt_load_" + tag + ".key";
  std::remove(key.c_str());
  LinkConfig lc;
  lc.key = generateKeyFile(key);
  const pid_t hog = spawn({STRESS_NG, "--cpu", "0", "--timeout", "14s", "--quiet"}, "");
  ASSERT_GT(hog, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const pid_t rig =
      spawn({RIG_RT_BIN, "--hal", "sim", "--config", RIG_RT_CONFIG_DIR "/sim.conf", "--rt-priority",
             "80", "--port-file", port_file, "--duration", "30", "--set", "key_file=" + key},
            err);
  ASSERT_GT(rig, 0);
  int port = 0;
  for (int i = 0; i < 1000 && port == 0; ++i) {
    std::ifstream f(port_file);
    if (!(f >> port)) port = 0;
    if (port == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(port, 0) << slurp(err);

  UdpSocket pc(makeAddress("127.0.0.1", 0, "local"), makeAddress("127.0.0.1", port, "rig"));
  const double timeout = 0.1,
               rate = 8000.0;  // sim.conf: command_timeout [s], servo_max_rate [us/s]
  std::vector<MeasurementPacket> got;
  LinkEndpoint link(lc, LinkEndpoint::Receives::kMeasurements);
  std::uint8_t buf[kMaxDatagram], cmd[kMaxPacketSize];
  std::uint32_t seq = 0;
  const auto t0 = Clock::now();
  auto drain = [&](int wait_ms) {
    const UdpSocket::Datagram d = pc.receive(buf, sizeof buf, wait_ms);
    MeasurementPacket m;
    if (d.size > 0 && d.from_peer &&
        link.receive(buf, d.size, m) == LinkEndpoint::Verdict::kAccepted)
      got.push_back(m);
  };
  while (Clock::now() - t0 < std::chrono::seconds(8)) {
    CommandPacket c;
    c.heartbeat = seq + 1;
    c.flags = kFlagArm;
    c.servo_pulse = (seq % 2) ? 5000 : 25000;  // 500 us and 2500 us: both out of range
    pc.send(cmd, link.seal(c, cmd));
    seq = c.sequence;
    drain(4);
  }
  const std::uint32_t last_seq = seq;
  while (Clock::now() - t0 < std::chrono::seconds(9)) drain(5);
  kill(rig, SIGTERM);
  int status = 0;
  waitpid(rig, &status, 0);
  kill(hog, SIGTERM);
  waitpid(hog, nullptr, 0);
  flock(lock, LOCK_UN);
  close(lock);
  const std::string e = slurp(err);
  std::remove(err.c_str());
  std::remove(key.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << e;
  ASSERT_GT(got.size(), 500u) << e;

  ASSERT_NO_FATAL_FAILURE(checkMeasurements(got, last_seq, timeout, rate, e));
  const std::size_t at = e.find("at exit (signal): ");
  ASSERT_NE(at, std::string::npos) << e;
  std::cout << "loaded (stress-ng --cpu 0, rig_rt --rt-priority 80): " << e.substr(at) << std::endl;
  if (e.find("SCHED_FIFO priority 80 refused") != std::string::npos)
    std::cout << "note: SCHED_FIFO was refused here; these are normal-scheduling figures"
              << std::endl;
}
