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
#include <iostream>
#include <memory>
#include <stdexcept>

#include "rig_rt/config.h"
#include "rig_rt/loop_stats.h"
#include "rig_rt/rig_runtime.h"
#include "rig_rt/self_test.h"
#include "rig_rt/udp_socket.h"
#include "sim_core/cli.h"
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

const char* programUsage() {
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

namespace {

using sim_core::cli::Args;
using sim_core::cli::UsageError;

ProgramOptions optionsFrom(const Args& a) {
  ProgramOptions o;
  o.hal = a.get("hal");
  if (o.hal != "sim" && o.hal != "nifpga")
    throw UsageError("flag --hal = '" + o.hal + "': allowed sim, nifpga");
  o.configs = a.all("config");
  o.sets = a.all("set");
  o.rt_priority = a.integer("rt-priority", 0, 99, 0);
  o.cpu = a.integer("cpu", 0, CPU_SETSIZE - 1, -1);
  o.port_file = a.getOr("port-file", "");
  if (a.has("port-file") && o.port_file.empty()) throw UsageError("flag --port-file: empty path");
  o.duration = a.numberOr("duration", 0.0, {0.0, 1e6, true, false}, "s");
  o.selftest = a.flag("selftest");
  return o;
}

// The configuration, the HAL and the network keys of a run.
struct Setup {
  RigControllerConfig cc;
  NetConfig net;
  std::unique_ptr<Hal> hal;
};

// Loads the config files and --set overrides and makes the HAL; 0, or the exit status.
int loadSetup(const ProgramOptions& o, Setup& s) {
  Config cfg;
  try {
    for (const std::string& f : o.configs) cfg.loadFile(f);
    for (const std::string& v : o.sets) cfg.set(v);
    s.cc = controllerConfigFrom(cfg);
    s.net = netConfigFrom(cfg);
    if (o.hal == "sim") {
#ifdef RIG_RT_HAVE_SIM
      s.hal = std::make_unique<SimulatedRig>(simulatedRigConfigFrom(cfg));
#else
      std::fprintf(stderr, "rig_rt: --hal sim is not in this build (HALs built: %s)\n",
                   availableHals().c_str());
      return 2;
#endif
    } else {
#ifdef RIG_RT_HAVE_NIFPGA
      NiFpgaConfig fc = niFpgaConfigFrom(cfg);
      fc.servo_enable = !o.selftest;  // the self-test keeps the servo limp
      s.hal = std::make_unique<NiFpgaHal>(fc);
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
  return 0;
}

// The bound socket (the simulated rig: loopback only); 0, or the exit status.
int openSocket(const Setup& s, bool sim, std::unique_ptr<UdpSocket>& sock, sockaddr_in& driver) {
  try {
    const sockaddr_in local = address(s.net.rig_host, s.net.rig_port, "rig", sim);
    driver = address(s.net.driver_host, s.net.driver_port, "driver", sim);
    sock = std::make_unique<UdpSocket>(local, driver);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "rig_rt: bad config: %s\n", e.what());
    return 2;
  } catch (const UdpError& e) {
    std::fprintf(stderr, "rig_rt: %s\n", e.what());
    return 1;
  }
  return 0;
}

// The start-up lines on stderr and the port file; false when the port file cannot be written.
bool announce(const ProgramOptions& o, const Setup& s, UdpSocket& sock) {
  if (!sock.enableTimestamps())
    std::fprintf(stderr, "rig_rt: WARNING: no kernel receive time stamps (SO_TIMESTAMPNS)\n");
  const int bound_port = ntohs(sock.localAddress().sin_port);
  const bool learn_port = s.net.driver_port == 0;
  std::fprintf(stderr,
               "rig_rt: bound %s (port %d), PC %s%s, hal %s, period %g s, protocol v%d, key id "
               "%s\n",
               toString(sock.localAddress()).c_str(), bound_port, s.net.driver_host.c_str(),
               learn_port ? ":<port of its first authentic command>"
                          : (":" + std::to_string(s.net.driver_port)).c_str(),
               s.hal->name(), s.cc.period, s.cc.link.key ? 2 : 1,
               s.cc.link.key ? toHex(s.cc.link.key->id).c_str() : "none");
  if (!s.cc.link.key)
    std::fprintf(stderr,
                 "rig_rt: WARNING: allow_unauthenticated: protocol v1, no authentication: anyone "
                 "who can send UDP to this port can steer the rig\n");
  if (!o.port_file.empty() && !writePortFile(o.port_file, bound_port)) {
    std::fprintf(stderr, "rig_rt: cannot write the port file '%s': %s\n", o.port_file.c_str(),
                 std::strerror(errno));
    return false;
  }
  return true;
}

void installSignals() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

// The periodic loop: its peer tracking, statistics and counters.
class Loop {
 public:
  Loop(const Setup& s, UdpSocket& sock, const sockaddr_in& driver)
      : s_(s), sock_(sock), driver_(driver), rt_(s.cc, *s.hal) {
    learn_port_ = s.net.driver_port == 0;
    peer_known_ = !learn_port_;
  }

  void run(double duration);

 private:
  void receive(double t);
  // The source of datagram d (status st) when the PC is learnt from it; whether it is the PC.
  bool followPeer(const UdpSocket::Datagram& d, DecodeStatus st, double t, bool from_pc);
  void send(double t);

  const Setup& s_;
  UdpSocket& sock_;
  const sockaddr_in driver_;
  RigRuntime rt_;
  bool learn_port_ = false, peer_known_ = true;
  bool provisional_ = false;  // sending to a PC under another key (learn_port, none authentic yet)
  LatencyHistogram jitter_total_, jitter_window_, rtt_total_, rtt_window_;
  Counters k_;
  std::int64_t last_meas_ns_ = -1;  // CLOCK_REALTIME of the last measurement sent
  bool answered_ = true;            // a command has arrived since then
  double last_peer_cmd_t_ = -1e9;   // [s] last accepted command (or port change)
  std::uint64_t accepted_seen_ = 0;
  std::uint8_t buf_[kMaxDatagram], out_[kMaxDatagram];
};

bool Loop::followPeer(const UdpSocket::Datagram& d, DecodeStatus st, double t, bool from_pc) {
  const bool valid = st == DecodeStatus::kOk;
  const bool pc_host = d.from.sin_addr.s_addr == driver_.sin_addr.s_addr;
  if (!from_pc && learn_port_ && !peer_known_ && !provisional_ && pc_host &&
      (st == DecodeStatus::kWrongKey || st == DecodeStatus::kUnauthenticated)) {
    // A PC under another key (or speaking v1) while no authentic one is known: our
    // measurements go there too, so that it can report the mismatch with both key ids
    // rather than a silent link. They carry nothing secret, and any authentic command
    // takes the peer over at once.
    sockaddr_in p = driver_;
    p.sin_port = d.from.sin_port;
    sock_.setPeer(p);
    provisional_ = true;
    std::fprintf(stderr, "rig_rt: ERROR: %s from %s\n",
                 st == DecodeStatus::kWrongKey
                     ? ("authentication failed (key id " + rt_.controller().link().keyId() +
                        " vs " + toHex(KeyId{buf_[8], buf_[9], buf_[10], buf_[11]}) + ")")
                           .c_str()
                     : "authentication failed (the PC sends unauthenticated protocol v1)",
                 toString(p).c_str());
  }
  if (!from_pc && learn_port_ && pc_host && valid &&
      (!peer_known_ || provisional_ || t - last_peer_cmd_t_ >= s_.cc.command_timeout)) {
    // A PC (re)starting on a new port: followed only while no command of the known one has
    // been accepted for command_timeout. An authentic packet (MAC) is needed, not a fresh
    // one: the new PC proves its session only in answer to our measurements.
    sockaddr_in p = driver_;
    p.sin_port = d.from.sin_port;
    sock_.setPeer(p);
    peer_known_ = from_pc = true;
    provisional_ = false;
    last_peer_cmd_t_ = t;  // the new port keeps the peer for command_timeout
    std::fprintf(stderr, "rig_rt: PC at %s\n", toString(p).c_str());
  }
  return from_pc;
}

void Loop::receive(double t) {
  for (int i = 0; i < 64; ++i) {  // bounded: a flood cannot hold the loop
    const UdpSocket::Datagram d = sock_.receive(buf_, sizeof buf_, 0);
    if (d.size == 0) break;
    const DecodeStatus st = rt_.controller().link().check(buf_, d.size);
    const bool valid = st == DecodeStatus::kOk;
    if (!followPeer(d, st, t, d.from_peer)) {
      ++k_.foreign;
      continue;
    }
    if (valid && provisional_) {  // the provisional PC turned out to hold the key
      peer_known_ = true;
      provisional_ = false;
    }
    if (valid && !answered_ && d.rx_ns > last_meas_ns_ && last_meas_ns_ >= 0) {
      const double us = 1e-3 * static_cast<double>(d.rx_ns - last_meas_ns_);
      rtt_total_.add(us);
      rtt_window_.add(us);
      answered_ = true;
    }
    rt_.onDatagram(t, buf_, d.size);
  }
}

void Loop::send(double t) {
  for (std::size_t n; (n = rt_.popOutgoing(t, out_)) != 0;) {
    if (!peer_known_ && !provisional_) continue;
    if (sock_.send(out_, n)) {
      ++k_.sent;
      last_meas_ns_ = nowNs(CLOCK_REALTIME);
      answered_ = false;
    } else {
      ++k_.send_failures;
    }
  }
}

void Loop::run(double duration) {
  const std::int64_t period_ns = std::llround(s_.cc.period * 1e9);
  std::int64_t next = nowNs(CLOCK_MONOTONIC);
  const std::int64_t start = next;
  std::int64_t next_report = start + std::llround(s_.net.report_period * 1e9);
  const std::int64_t end = duration > 0.0 ? start + std::llround(duration * 1e9) : 0;
  while (!g_stop) {
    next += period_ns;
    const timespec dl = toTimespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &dl, nullptr) == EINTR && !g_stop) {
    }
    if (g_stop) break;
    const std::int64_t now = nowNs(CLOCK_MONOTONIC);
    const std::int64_t late = now - next;
    jitter_total_.add(1e-3 * static_cast<double>(late));
    jitter_window_.add(1e-3 * static_cast<double>(late));
    ++k_.ticks;
    if (late >= period_ns) {  // missed deadlines: count them and stay on the grid
      const std::int64_t missed = late / period_ns;
      k_.overruns += static_cast<std::uint64_t>(missed);
      next += missed * period_ns;
    }
    const double t = 1e-9 * static_cast<double>(now);
    receive(t);
    rt_.tick(t);
    if (rt_.controller().link().stats().accepted != accepted_seen_) {
      accepted_seen_ = rt_.controller().link().stats().accepted;
      last_peer_cmd_t_ = t;  // [s] the newest accepted command
    }
    send(t);
    if (s_.net.report_period > 0.0 && now >= next_report) {
      next_report += std::llround(s_.net.report_period * 1e9);
      report("last period", jitter_window_, rtt_window_, k_, rt_);
      jitter_window_.clear();
      rtt_window_.clear();
    }
    if (end != 0 && now >= end) break;
  }
  s_.hal->writeServoPulse(1e-9 * static_cast<double>(nowNs(CLOCK_MONOTONIC)),
                          rt_.controller().neutralPulse());
  report(g_stop ? "at exit (signal)" : "at exit", jitter_total_, rtt_total_, k_, rt_);
}

}  // namespace

int runProgram(const ProgramOptions& o) {
  Setup s;
  if (const int rc = loadSetup(o, s)) return rc;
  if (o.selftest)
    return runSelfTestProgram(*s.hal, s.cc.period, s.cc.angle_counts_per_rev,
                              static_cast<std::uint16_t>(std::lround(s.cc.servo_center * 10.0)),
                              o.duration);
  std::unique_ptr<UdpSocket> sock;
  sockaddr_in driver{};
  if (const int rc = openSocket(s, o.hal == "sim", sock, driver)) return rc;
  if (!announce(o, s, *sock)) return 1;
  installSignals();
  applyRealtime(o);
  auto loop = std::make_unique<Loop>(s, *sock, driver);
  loop->run(o.duration);
  if (!o.port_file.empty()) std::remove(o.port_file.c_str());
  return 0;
}

int programMain(int argc, char** argv) {
  sim_core::cli::Command c;
  c.name = "";  // one command: the program
  c.usage = programUsage();
  c.values = {"hal", "config", "set", "rt-priority", "cpu", "port-file", "duration"};
  c.switches = {"selftest"};
  c.required = {"hal", "config"};
  c.repeatable = {"config", "set"};
  c.ros_remaps = true;  // roslaunch's __name:= and __log:= arguments
  c.run = [](const Args& a, std::ostream&, std::ostream&) { return runProgram(optionsFrom(a)); };
  return sim_core::cli::runCommand("rig_rt", c, argc, argv, std::cout, std::cerr);
}

}  // namespace rig_rt
