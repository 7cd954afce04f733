#include "rig_rt/rt_program.h"

#include <arpa/inet.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "rig_rt/config.h"
#include "rig_rt/loop_stats.h"
#include "rig_rt/rig_runtime.h"
#include "rig_rt/self_test.h"
#include "rig_rt/udp_socket.h"
#ifdef RIG_RT_HAVE_SIM
#include "rig_rt/simulated_rig.h"
#endif
#ifdef RIG_RT_HAVE_NIFPGA
#include "rig_rt/ni_fpga_hal.h"
#endif

namespace rig_rt {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

std::int64_t nowNs(clockid_t clk) {
  timespec ts;
  clock_gettime(clk, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

timespec toTimespec(std::int64_t ns) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return ts;
}

int parseInt(const std::string& flag, const char* v, int lo, int hi) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v, &end, 10);
  if (end == v || *end != '\0' || errno == ERANGE || x < lo || x > hi)
    throw std::invalid_argument(flag + " '" + v + "': allowed an integer in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

// Network keys of the program.
struct NetConfig {
  std::string rig_host = "127.0.0.1";     // address rig_rt binds (0.0.0.0: every interface)
  int rig_port = 9871;                    // 0: an OS-chosen port (written to --port-file)
  std::string driver_host = "127.0.0.1";  // the PC: the only accepted source address
  int driver_port = 9870;                 // 0: the port of the first valid command from driver_host
  double report_period = 10.0;            // statistics on stderr every [s], 0 = only at exit
};

NetConfig netConfigFrom(Config& m) {
  NetConfig n;
  n.rig_host = m.text("rig_host", n.rig_host);
  n.rig_port = static_cast<int>(m.integer("rig_port", n.rig_port, 0, 65535));
  n.driver_host = m.text("driver_host", n.driver_host);
  n.driver_port = static_cast<int>(m.integer("driver_port", n.driver_port, 0, 65535));
  n.report_period = m.number("report_period", n.report_period, 0.0, 86400.0);
  return n;
}

sockaddr_in address(const std::string& host, int port, const std::string& what, bool loopback) {
  sockaddr_in a;
  try {
    a = makeAddress(host, port, what);
  } catch (const UdpError& e) {
    throw ConfigError(what + "_host", std::string("config key ") + e.what());
  }
  if (loopback && !isLoopback(a))
    throw ConfigError(what + "_host", "config key '" + what + "_host' = '" + host +
                                          "': the simulated rig only uses loopback addresses "
                                          "(127.0.0.0/8)");
  return a;
}

bool writePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp);
    f << port << "\n";
    if (!f) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

void applyRealtime(const ProgramOptions& o) {
  if (o.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      std::fprintf(stderr, "rig_rt: WARNING: cannot pin to CPU %d: %s; running unpinned\n", o.cpu,
                   std::strerror(errno));
  }
  if (o.rt_priority <= 0) {
    std::fprintf(stderr,
                 "rig_rt: normal scheduling (--rt-priority 0): period jitter is not bounded\n");
    return;
  }
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  if (!locked)
    std::fprintf(stderr,
                 "rig_rt: WARNING: mlockall failed (%s): pages may be swapped out; raise "
                 "RLIMIT_MEMLOCK (ulimit -l) or run with CAP_IPC_LOCK\n",
                 std::strerror(errno));
  sched_param sp{};
  sp.sched_priority = o.rt_priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
    std::fprintf(stderr,
                 "rig_rt: WARNING: SCHED_FIFO priority %d refused (%s): running with normal "
                 "scheduling, jitter is not bounded; run as root, with CAP_SYS_NICE or an "
                 "rtprio limit (ulimit -r)\n",
                 o.rt_priority, std::strerror(errno));
  else
    std::fprintf(stderr, "rig_rt: SCHED_FIFO priority %d, memory %s\n", o.rt_priority,
                 locked ? "locked" : "not locked");
}

struct Counters {
  std::uint64_t ticks = 0, overruns = 0, foreign = 0, sent = 0, send_failures = 0;
};

void report(const char* what, const LatencyHistogram& jitter, const LatencyHistogram& rtt,
            const Counters& k, const RigRuntime& rt) {
  const RigController& c = rt.controller();
  const RigController::Stats& s = c.stats();
  const LinkStats& l = c.link().stats();
  auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::fprintf(
      stderr,
      "rig_rt: %s: loop jitter %s; overruns %llu of %llu ticks; round trip %s; protocol v%d, "
      "key id %s; commands accepted %llu, not newest %llu, stale session %llu, PC sessions "
      "%llu, unauthenticated (v1) %llu, wrong key %llu, bad MAC %llu, bad CRC %llu, wrong size "
      "%llu, wrong magic %llu, wrong version %llu, foreign %llu; range clamps %llu, rate clamps "
      "%llu, watchdog trips %llu, e-stop latches %llu; measurements sent %llu\n",
      what, jitter.summary().c_str(), u(k.overruns), u(k.ticks), rtt.summary().c_str(),
      c.link().version(), c.link().keyId().c_str(), u(l.accepted), u(l.not_newest),
      u(l.stale_session), u(l.sessions), u(l.unauthenticated), u(l.wrong_key), u(l.bad_mac),
      u(l.bad_crc), u(l.wrong_size), u(l.wrong_magic), u(l.wrong_version), u(k.foreign),
      u(s.range_clamps), u(s.rate_clamps), u(s.watchdog_trips), u(s.estop_latches), u(k.sent));
  if (!c.link().authenticated())
    std::fprintf(stderr,
                 "rig_rt: WARNING: protocol v1 (allow_unauthenticated): anyone on the network "
                 "can steer the rig\n");
  const std::string auth = c.link().authError();
  if (!auth.empty() && l.accepted == 0) std::fprintf(stderr, "rig_rt: ERROR: %s\n", auth.c_str());
}

}  // namespace

std::string availableHals() {
  std::string h;
#ifdef RIG_RT_HAVE_SIM
  h += "sim";
#endif
#ifdef RIG_RT_HAVE_NIFPGA
  h += h.empty() ? "nifpga" : " nifpga";
#endif
  return h.empty() ? "(none)" : h;
}

const char* usage() {
  return "usage: rig_rt --hal sim|nifpga --config FILE [--config FILE ...] [--set KEY=VALUE ...]\n"
         "              [--rt-priority P] [--cpu N] [--port-file PATH] [--duration S]\n"
         "       rig_rt --selftest --hal sim|nifpga --config FILE ... [--duration S]\n"
         "\n"
         "The rig's real-time controller: a 1 kHz loop (config key period) that reads the rig's\n"
         "sensors through a HAL, talks protocol v2 (HMAC-SHA-256 with the key of config key\n"
         "key_file, made by rig_keygen) over UDP with rig_driver, and drives the steering servo\n"
         "(arming, latching e-stop, command watchdog, pulse clamps). Protocol v1 (no key) only\n"
         "with allow_unauthenticated: true.\n"
         "\n"
         "  --hal sim|nifpga   hardware layer: sim = the simulated rig (car-trailer model,\n"
         "                     loopback only), nifpga = the cRIO's FPGA (only in builds with\n"
         "                     NiFpga.h)\n"
         "  --config FILE      flat 'key: value' file; several are merged, later ones win\n"
         "  --set KEY=VALUE    override one key (after the files)\n"
         "  --rt-priority P    SCHED_FIFO priority 1..99 and mlockall (warns when refused);\n"
         "                     0 = normal scheduling (the default)\n"
         "  --cpu N            pin the process to CPU N\n"
         "  --port-file PATH   write the bound UDP port to PATH (with rig_port: 0)\n"
         "  --duration S       stop after S seconds (tests, benchmarks)\n"
         "  --selftest         bring-up check, no network: read the inputs for 3 s (or\n"
         "                     --duration S) with the servo limp (ServoEnable false) and\n"
         "                     print whether each is alive and plausible (FPGA tick increasing,\n"
         "                     angles in range, encoder moving with the belt, no fault bits,\n"
         "                     e-stop released); exit 0 when all pass, 1 otherwise\n"
         "  -h, --help         this help\n"
         "\n"
         "Statistics (loop jitter p50/p99/max, overruns, round trip, clamps) go to stderr every\n"
         "report_period seconds and at SIGINT/SIGTERM. Exit status: 0 after a signal or\n"
         "--duration, 1 on a runtime failure (or a failed --selftest), 2 on bad options or\n"
         "configuration.\n"
         "Keys and safety rules: doc/rig_rt.md of the rig_rt package.\n";
}

ProgramOptions parseOptions(int argc, char** argv) {
  ProgramOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> const char* {
      if (i + 1 >= argc) throw std::invalid_argument(std::string(flag) + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      o.help = true;
    } else if (a == "--hal") {
      o.hal = value("--hal");
      if (o.hal != "sim" && o.hal != "nifpga")
        throw std::invalid_argument("--hal '" + o.hal + "': allowed sim, nifpga");
    } else if (a == "--config") {
      o.configs.push_back(value("--config"));
    } else if (a == "--set") {
      o.sets.push_back(value("--set"));
    } else if (a == "--rt-priority") {
      o.rt_priority = parseInt("--rt-priority", value("--rt-priority"), 0, 99);
    } else if (a == "--cpu") {
      o.cpu = parseInt("--cpu", value("--cpu"), 0, CPU_SETSIZE - 1);
    } else if (a == "--port-file") {
      o.port_file = value("--port-file");
      if (o.port_file.empty()) throw std::invalid_argument("--port-file: empty path");
    } else if (a == "--duration") {
      const char* v = value("--duration");
      char* end = nullptr;
      o.duration = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(o.duration > 0.0 && o.duration <= 1e6))
        throw std::invalid_argument(std::string("--duration '") + v + "': allowed (0, 1e6] s");
    } else if (a == "--selftest") {
      o.selftest = true;
    } else if (a.find(":=") != std::string::npos) {
      // roslaunch's __name:= and __log:= arguments.
    } else {
      throw std::invalid_argument("unknown argument '" + a + "'");
    }
  }
  if (!o.help) {
    if (o.hal.empty()) throw std::invalid_argument("--hal is required (sim or nifpga)");
    if (o.configs.empty()) throw std::invalid_argument("--config is required");
  }
  return o;
}

int runProgram(const ProgramOptions& o) {
  Config cfg;
  std::unique_ptr<Hal> hal;
  RigControllerConfig cc;
  NetConfig net;
  try {
    for (const std::string& f : o.configs) cfg.loadFile(f);
    for (const std::string& s : o.sets) cfg.set(s);
    cc = controllerConfigFrom(cfg);
    net = netConfigFrom(cfg);
    if (o.hal == "sim") {
#ifdef RIG_RT_HAVE_SIM
      hal = std::make_unique<SimulatedRig>(simulatedRigConfigFrom(cfg));
#else
      std::fprintf(stderr, "rig_rt: --hal sim is not in this build (HALs built: %s)\n",
                   availableHals().c_str());
      return 2;
#endif
    } else {
#ifdef RIG_RT_HAVE_NIFPGA
      NiFpgaConfig fc = niFpgaConfigFrom(cfg);
      fc.servo_enable = !o.selftest;  // the self-test keeps the servo limp
      hal = std::make_unique<NiFpgaHal>(fc);
#else
      std::fprintf(stderr,
                   "rig_rt: --hal nifpga is not in this build (HALs built: %s); build with "
                   "-DNIFPGA_DIR=... -DNIFPGA_BITFILE_HEADER=... (doc/rig_rt.md)\n",
                   availableHals().c_str());
      return 2;
#endif
    }
    cfg.checkAllUsed();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "rig_rt: bad config: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rig_rt: cannot start the %s HAL: %s\n", o.hal.c_str(), e.what());
    return 1;
  }
  if (o.selftest)
    return runSelfTestProgram(*hal, cc.period, cc.angle_counts_per_rev,
                              static_cast<std::uint16_t>(std::lround(cc.servo_center * 10.0)),
                              o.duration);

  const bool sim = o.hal == "sim";
  std::unique_ptr<UdpSocket> sock;
  sockaddr_in driver{};
  try {
    const sockaddr_in local = address(net.rig_host, net.rig_port, "rig", sim);
    driver = address(net.driver_host, net.driver_port, "driver", sim);
    sock = std::make_unique<UdpSocket>(local, driver);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "rig_rt: bad config: %s\n", e.what());
    return 2;
  } catch (const UdpError& e) {
    std::fprintf(stderr, "rig_rt: %s\n", e.what());
    return 1;
  }
  const bool learn_port = net.driver_port == 0;
  bool peer_known = !learn_port;
  bool provisional = false;  // sending to a PC under another key (learn_port, none authentic yet)
  if (!sock->enableTimestamps())
    std::fprintf(stderr, "rig_rt: WARNING: no kernel receive time stamps (SO_TIMESTAMPNS)\n");
  const int bound_port = ntohs(sock->localAddress().sin_port);
  std::fprintf(stderr,
               "rig_rt: bound %s (port %d), PC %s%s, hal %s, period %g s, protocol v%d, key id "
               "%s\n",
               toString(sock->localAddress()).c_str(), bound_port, net.driver_host.c_str(),
               learn_port ? ":<port of its first authentic command>"
                          : (":" + std::to_string(net.driver_port)).c_str(),
               hal->name(), cc.period, cc.link.key ? 2 : 1,
               cc.link.key ? toHex(cc.link.key->id).c_str() : "none");
  if (!cc.link.key)
    std::fprintf(stderr,
                 "rig_rt: WARNING: allow_unauthenticated: protocol v1, no authentication: anyone "
                 "who can send UDP to this port can steer the rig\n");
  if (!o.port_file.empty() && !writePortFile(o.port_file, bound_port)) {
    std::fprintf(stderr, "rig_rt: cannot write the port file '%s': %s\n", o.port_file.c_str(),
                 std::strerror(errno));
    return 1;
  }

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  applyRealtime(o);

  RigRuntime rt(cc, *hal);
  LatencyHistogram jitter_total, jitter_window, rtt_total, rtt_window;
  Counters k;
  const std::int64_t period_ns = std::llround(cc.period * 1e9);
  std::int64_t next = nowNs(CLOCK_MONOTONIC);
  const std::int64_t start = next;
  std::int64_t next_report = start + std::llround(net.report_period * 1e9);
  const std::int64_t end = o.duration > 0.0 ? start + std::llround(o.duration * 1e9) : 0;
  std::int64_t last_meas_ns = -1;  // CLOCK_REALTIME of the last measurement sent
  bool answered = true;            // a command has arrived since then
  double last_peer_cmd_t = -1e9;   // [s] last accepted command (or port change)
  std::uint64_t accepted_seen = 0;
  std::uint8_t buf[kMaxDatagram], out[kMaxDatagram];

  while (!g_stop) {
    next += period_ns;
    const timespec dl = toTimespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &dl, nullptr) == EINTR && !g_stop) {
    }
    if (g_stop) break;
    const std::int64_t now = nowNs(CLOCK_MONOTONIC);
    const std::int64_t late = now - next;
    jitter_total.add(1e-3 * static_cast<double>(late));
    jitter_window.add(1e-3 * static_cast<double>(late));
    ++k.ticks;
    if (late >= period_ns) {  // missed deadlines: count them and stay on the grid
      const std::int64_t missed = late / period_ns;
      k.overruns += static_cast<std::uint64_t>(missed);
      next += missed * period_ns;
    }
    const double t = 1e-9 * static_cast<double>(now);

    for (int i = 0; i < 64; ++i) {  // bounded: a flood cannot hold the loop
      const UdpSocket::Datagram d = sock->receive(buf, sizeof buf, 0);
      if (d.size == 0) break;
      bool from_pc = d.from_peer;
      const DecodeStatus st = rt.controller().link().check(buf, d.size);
      const bool valid = st == DecodeStatus::kOk;
      if (!from_pc && learn_port && !peer_known && !provisional &&
          d.from.sin_addr.s_addr == driver.sin_addr.s_addr &&
          (st == DecodeStatus::kWrongKey || st == DecodeStatus::kUnauthenticated)) {
        // A PC under another key (or speaking v1) while no authentic one is known: our
        // measurements go there too, so that it can report the mismatch with both key ids
        // rather than a silent link. They carry nothing secret, and any authentic command
        // takes the peer over at once.
        sockaddr_in p = driver;
        p.sin_port = d.from.sin_port;
        sock->setPeer(p);
        provisional = true;
        std::fprintf(stderr, "rig_rt: ERROR: %s from %s\n",
                     st == DecodeStatus::kWrongKey
                         ? ("authentication failed (key id " + rt.controller().link().keyId() +
                            " vs " + toHex(KeyId{buf[8], buf[9], buf[10], buf[11]}) + ")")
                               .c_str()
                         : "authentication failed (the PC sends unauthenticated protocol v1)",
                     toString(p).c_str());
      }
      if (!from_pc && learn_port && d.from.sin_addr.s_addr == driver.sin_addr.s_addr && valid &&
          (!peer_known || provisional || t - last_peer_cmd_t >= cc.command_timeout)) {
        // A PC (re)starting on a new port: followed only while no command of the known one has
        // been accepted for command_timeout. An authentic packet (MAC) is needed, not a fresh
        // one: the new PC proves its session only in answer to our measurements.
        sockaddr_in p = driver;
        p.sin_port = d.from.sin_port;
        sock->setPeer(p);
        peer_known = from_pc = true;
        provisional = false;
        last_peer_cmd_t = t;  // the new port keeps the peer for command_timeout
        std::fprintf(stderr, "rig_rt: PC at %s\n", toString(p).c_str());
      }
      if (!from_pc) {
        ++k.foreign;
        continue;
      }
      if (valid && provisional) {  // the provisional PC turned out to hold the key
        peer_known = true;
        provisional = false;
      }
      if (valid && !answered && d.rx_ns > last_meas_ns && last_meas_ns >= 0) {
        const double us = 1e-3 * static_cast<double>(d.rx_ns - last_meas_ns);
        rtt_total.add(us);
        rtt_window.add(us);
        answered = true;
      }
      rt.onDatagram(t, buf, d.size);
    }

    rt.tick(t);
    if (rt.controller().link().stats().accepted != accepted_seen) {
      accepted_seen = rt.controller().link().stats().accepted;
      last_peer_cmd_t = t;  // [s] the newest accepted command
    }
    for (std::size_t n; (n = rt.popOutgoing(t, out)) != 0;) {
      if (!peer_known && !provisional) continue;
      if (sock->send(out, n)) {
        ++k.sent;
        last_meas_ns = nowNs(CLOCK_REALTIME);
        answered = false;
      } else {
        ++k.send_failures;
      }
    }

    if (net.report_period > 0.0 && now >= next_report) {
      next_report += std::llround(net.report_period * 1e9);
      report("last period", jitter_window, rtt_window, k, rt);
      jitter_window.clear();
      rtt_window.clear();
    }
    if (end != 0 && now >= end) break;
  }

  hal->writeServoPulse(1e-9 * static_cast<double>(nowNs(CLOCK_MONOTONIC)),
                       rt.controller().neutralPulse());
  report(g_stop ? "at exit (signal)" : "at exit", jitter_total, rtt_total, k, rt);
  if (!o.port_file.empty()) std::remove(o.port_file.c_str());
  return 0;
}

}  // namespace rig_rt
