// Figures of the rig link with the real rig-side program: starts rig_rt (--hal sim, OS-chosen
// port) as a child process and plays the driver exactly as the node's I/O loop does
// (RigDriverCore on a UdpSocket: wait for a datagram, answer every fresh measurement at once),
// for a few seconds, idle and then under stress-ng on every core (inside the machine-wide heavy
// lock). rig_rt measures the round trip itself: from its sending a measurement to the kernel
// receive time stamp (SO_TIMESTAMPNS) of the command that answers it, so its own tick does not
// count; and its period jitter. Prints `name  figure` lines for scripts/run_benchmarks.py.
//   rig_rt_link_bench RIG_RT_BIN CONFIG STRESS_NG [seconds]
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "rig_driver/rig_driver_core.h"
#include "rig_driver/udp_socket.h"

using namespace rig_driver;
using Clock = std::chrono::steady_clock;

namespace {
pid_t spawn(const std::vector<std::string>& args, const std::string& err) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(err.empty() ? "/dev/null" : err.c_str(), "w", stderr)) _exit(126);
    if (!freopen("/dev/null", "w", stdout)) _exit(126);
    std::vector<char*> v;
    for (const std::string& a : args) v.push_back(const_cast<char*>(a.c_str()));
    v.push_back(nullptr);
    execvp(v[0], v.data());
    _exit(127);
  }
  return pid;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// One run: rig_rt and the driver loop for `seconds`; returns rig_rt's final report line.
std::string run(const std::string& bin, const std::string& config, double seconds) {
  const std::string tag = std::to_string(getpid());
  const std::string port_file = "/tmp/rig_rt_bench_" + tag + ".port";
  const std::string err = "/tmp/rig_rt_bench_" + tag + ".err";
  const std::string key = "/tmp/rig_rt_bench_" + tag + ".key";
  std::remove(port_file.c_str());
  std::remove(key.c_str());
  DriverConfig dc;
  dc.link.key = rig_rt::generateKeyFile(key);  // protocol v2, as deployed
  const pid_t rig =
      spawn({bin, "--hal", "sim", "--config", config, "--rt-priority", "80", "--port-file",
             port_file, "--set", "report_period=0", "--set", "key_file=" + key},
            err);
  int port = 0;
  for (int i = 0; i < 1000 && port == 0; ++i) {
    std::ifstream f(port_file);
    if (!(f >> port)) port = 0;
    if (port == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (port == 0) {
    kill(rig, SIGKILL);
    waitpid(rig, nullptr, 0);
    return "no port file: " + slurp(err);
  }
  UdpSocket sock(makeAddress("127.0.0.1", 0, "local"), makeAddress("127.0.0.1", port, "rig"));
  RigDriverCore core{dc};
  std::uint8_t buf[kMaxDatagram], cmd[kMaxPacketSize];
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  double last_send = 0.0;
  bool armed = false;
  while (Clock::now() < end) {
    const UdpSocket::Datagram d = sock.receive(buf, sizeof buf, 1);
    const double t = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
    bool send = false;
    RigSample s;
    if (d.size > 0 && d.from_peer &&
        core.onDatagram(t, buf, d.size, &s) == RigDriverCore::Input::kMeasurement) {
      if (!armed) armed = core.arm(t);
      core.onSteering(t, -(8.0 * s.psi1 + 10.0 * s.psi2 - 10.0 * s.Y));
      send = true;
    }
    if (send || t - last_send >= 0.01) {
      core.makeCommand(t, cmd);
      sock.send(cmd, core.commandSize());
      last_send = t;
    }
  }
  kill(rig, SIGINT);
  waitpid(rig, nullptr, 0);
  const std::string e = slurp(err);
  std::remove(err.c_str());
  std::remove(key.c_str());
  const std::size_t at = e.find("at exit");
  return at == std::string::npos ? "no report: " + e : e.substr(at);
}

// "loop jitter p50 48 us, p99 382 us, max 2766 us (n 8936); overruns 32 of 8936 ticks;
//  round trip p50 110 us, ..."
double field(const std::string& r, const std::string& after, const std::string& key) {
  const std::size_t a = r.find(after);
  if (a == std::string::npos) return -1.0;
  const std::size_t k = r.find(key, a);
  return k == std::string::npos ? -1.0 : std::atof(r.c_str() + k + key.size());
}

void print(const std::string& phase, const std::string& r) {
  const double j50 = field(r, "loop jitter", "p50 "), j99 = field(r, "loop jitter", "p99 "),
               jmax = field(r, "loop jitter", "max ");
  const double ov = field(r, "overruns", "overruns "), ticks = field(r, "overruns", " of ");
  std::printf("RigRtJitter/%s  p99 %.0f us (p50 %.0f us, max %.0f us; overruns %.0f of %.0f)\n",
              phase.c_str(), j99, j50, jmax, ov, ticks);
  const double r50 = field(r, "round trip", "p50 "), r99 = field(r, "round trip", "p99 "),
               rn = field(r, "round trip", "(n ");
  std::printf("RigRtRoundTrip/%s  median %.3f ms, p99 %.3f ms (n %.0f)\n", phase.c_str(),
              1e-3 * r50, 1e-3 * r99, rn);
  std::fflush(stdout);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 4 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::fprintf(argc < 4 ? stderr : stdout,
                 "usage: rig_rt_link_bench RIG_RT_BIN CONFIG STRESS_NG [seconds]\n");
    return argc < 4 ? 2 : 0;
  }
  const double seconds = argc > 4 ? std::atof(argv[4]) : 10.0;
  std::fprintf(stderr, "rig_rt_link_bench: idle, %g s\n", seconds);
  print("idle", run(argv[1], argv[2], seconds));
  const int lock = open("/tmp/trailer_suite_heavy.lock", O_CREAT | O_RDWR | O_CLOEXEC, 0666);
  if (lock >= 0) flock(lock, LOCK_EX);
  std::fprintf(stderr, "rig_rt_link_bench: under stress-ng on every core, %g s\n", seconds);
  const pid_t hog = spawn({argv[3], "--cpu", "0", "--timeout",
                           std::to_string(static_cast<int>(seconds) + 5) + "s", "--quiet"},
                          "");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  print("loaded", run(argv[1], argv[2], seconds));
  kill(hog, SIGTERM);
  waitpid(hog, nullptr, 0);
  if (lock >= 0) close(lock);
  return 0;
}
