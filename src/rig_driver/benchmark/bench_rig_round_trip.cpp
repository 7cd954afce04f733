// Round trip on loopback: the emulated rig (rig_rt's RigRuntime on the simulated rig) produces a
// measurement and sends it over UDP; a driver thread (blocking on its socket, as the node's I/O
// loop) decodes it, takes a steering command, runs the watchdogs and limiter and sends the command
// back; the emulator side receives and feeds it to the emulator core. Reported: median and p99 of
// the wall time from the measurement's send to the command's arrival (counters median_us, p99_us),
// one sample per iteration.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "rig_driver/rig_driver_core.h"
#include "rig_driver/udp_socket.h"
#include "rig_rt/rig_runtime.h"
#include "rig_rt/simulated_rig.h"

using namespace rig_driver;
using Clock = std::chrono::steady_clock;

static void BM_LoopbackRoundTrip(benchmark::State& state) {
  const sockaddr_in any = makeAddress("127.0.0.1", 0, "local");
  UdpSocket emu_sock(any, any), drv_sock(any, any);
  emu_sock.setPeer(drv_sock.localAddress());
  drv_sock.setPeer(emu_sock.localAddress());

  // Protocol v2 on both ends (one random key), as deployed.
  rig_rt::LinkConfig link;
  link.key = rig_rt::randomKey();
  std::atomic<bool> stop{false};
  std::thread driver([&] {
    DriverConfig dc;
    dc.link = link;
    RigDriverCore core{dc};
    std::uint8_t buf[kMaxDatagram], cmd[kMaxPacketSize];
    bool armed = false;
    while (!stop) {
      const UdpSocket::Datagram d = drv_sock.receive(buf, sizeof buf, 50);
      if (d.size == 0 || !d.from_peer) continue;
      const double t = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
      RigSample s;
      if (core.onDatagram(t, buf, d.size, &s) == RigDriverCore::Input::kMeasurement) {
        if (!armed) armed = core.arm(t);
        core.onSteering(t, -(8.0 * s.psi1 + 10.0 * s.psi2 - 10.0 * s.Y));
      }
      core.makeCommand(t, cmd);  // also before the sessions are open (the handshake)
      drv_sock.send(cmd, core.commandSize());
    }
  });

  rig_rt::SimulatedRigConfig ec;
  rig_rt::SimulatedRig hal(ec);
  rig_rt::RigControllerConfig rc;
  rc.measurement_every = 1;
  rc.link = link;
  rig_rt::RigRuntime emu(rc, hal);
  double t_emu = 0.0;
  std::vector<double> samples;
  samples.reserve(1 << 20);
  std::uint8_t out[FaultInjector::kMaxBytes], in[kMaxDatagram];
  for (auto _ : state) {
    t_emu += rc.period;
    emu.tick(t_emu);
    const std::size_t n = emu.popOutgoing(t_emu, out);
    const auto t0 = Clock::now();
    emu_sock.send(out, n);
    UdpSocket::Datagram d;
    do {
      d = emu_sock.receive(in, sizeof in, 100);
    } while (d.size == 0 && Clock::now() - t0 < std::chrono::milliseconds(500));
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    if (d.size == 0) {
      state.SkipWithError("no command within 500 ms");
      break;
    }
    emu.onDatagram(t_emu, in, d.size);
    state.SetIterationTime(dt);
    samples.push_back(dt);
  }
  stop = true;
  driver.join();
  if (!samples.empty()) {
    std::sort(samples.begin(), samples.end());
    const auto q = [&](double f) {
      return samples[std::min(samples.size() - 1, static_cast<std::size_t>(f * samples.size()))];
    };
    state.counters["median_us"] = 1e6 * q(0.5);
    state.counters["p99_us"] = 1e6 * q(0.99);
    state.counters["max_us"] = 1e6 * samples.back();
    state.counters["accepted_cmds"] = static_cast<double>(emu.controller().link().stats().accepted);
  }
}
BENCHMARK(BM_LoopbackRoundTrip)->UseManualTime()->Iterations(20000)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
