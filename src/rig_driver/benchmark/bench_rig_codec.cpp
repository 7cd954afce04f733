// Decoder and encoder throughput (packets/s = items_per_second): protocol v1 (CRC) and v2 (the
// MAC: sealing, verifying, both per packet), and the driver core's full per-measurement path
// over v2 (verify, replay check, convert, estimate, watchdogs, limit, seal the command).
#include <benchmark/benchmark.h>

#include <vector>

#include "rig_driver/protocol.h"
#include "rig_driver/rig_driver_core.h"

using namespace rig_driver;

namespace {
std::vector<std::array<std::uint8_t, kMeasurementSize>> packets(int n) {
  std::vector<std::array<std::uint8_t, kMeasurementSize>> v(n);
  for (int i = 0; i < n; ++i) {
    MeasurementPacket p;
    p.sequence = i + 1;
    p.controller_time_us = 4000ull * (i + 1);
    p.encoder_counts = 1000 + i;
    p.psi1_raw = static_cast<std::uint16_t>(i * 7);
    p.psi2_raw = static_cast<std::uint16_t>(i * 3);
    p.servo_pulse = 15000;
    encode(p, v[i].data());
  }
  return v;
}
}  // namespace

static void BM_DecodeMeasurement(benchmark::State& state) {
  const auto v = packets(1024);
  std::size_t i = 0;
  MeasurementPacket p;
  for (auto _ : state) {
    benchmark::DoNotOptimize(decode(v[i].data(), kMeasurementSize, p));
    benchmark::DoNotOptimize(p);
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodeMeasurement);

static void BM_DecodeRejectBadCrc(benchmark::State& state) {
  auto v = packets(1);
  v[0][30] ^= 1;
  MeasurementPacket p;
  for (auto _ : state) benchmark::DoNotOptimize(decode(v[0].data(), kMeasurementSize, p));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodeRejectBadCrc);

static void BM_EncodeCommand(benchmark::State& state) {
  CommandPacket c;
  std::uint8_t b[kCommandSize];
  for (auto _ : state) {
    ++c.sequence;
    encode(c, b);
    benchmark::DoNotOptimize(b);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeCommand);

// v2: HMAC-SHA-256 of the 80 bytes before the tag (libsodium), per measurement packet.
static void BM_V2SealMeasurement(benchmark::State& state) {
  rig_rt::LinkConfig lc;
  lc.key = rig_rt::randomKey();
  rig_rt::LinkEndpoint rig(lc, rig_rt::LinkEndpoint::Receives::kCommands);
  MeasurementPacket p;
  std::uint8_t b[kMaxPacketSize];
  for (auto _ : state) {
    ++p.controller_time_us;
    benchmark::DoNotOptimize(rig.seal(p, b));
    benchmark::DoNotOptimize(b);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_V2SealMeasurement);

// v2: decode with the MAC check (constant-time compare), per measurement packet.
static void BM_V2VerifyMeasurement(benchmark::State& state) {
  const rig_rt::LinkKey k = rig_rt::randomKey();
  rig_rt::AuthFields a;
  a.key_id = k.id;
  MeasurementPacket p;
  std::uint8_t b[kMeasurementSizeV2];
  encodeV2(p, a, k, b);
  for (auto _ : state) {
    benchmark::DoNotOptimize(decodeV2(b, sizeof b, k, p, a));
    benchmark::DoNotOptimize(p);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_V2VerifyMeasurement);

// v2: one packet sealed by one endpoint and accepted by the other (MAC + verify + replay rule):
// the per-packet cost the issue bounds (<= 2 us).
static void BM_V2MacAndVerifyPerPacket(benchmark::State& state) {
  rig_rt::LinkConfig lc;
  lc.key = rig_rt::randomKey();
  rig_rt::LinkEndpoint pc(lc, rig_rt::LinkEndpoint::Receives::kMeasurements);
  rig_rt::LinkEndpoint rig(lc, rig_rt::LinkEndpoint::Receives::kCommands);
  std::uint8_t b[kMaxPacketSize];
  MeasurementPacket m;
  CommandPacket c;
  // Open the sessions (one round trip).
  pc.receive(b, rig.seal(m, b), m);
  rig.receive(b, pc.seal(c, b), c);
  std::size_t accepted = 0;
  for (auto _ : state) {
    const std::size_t n = rig.seal(m, b);
    accepted += pc.receive(b, n, m) == rig_rt::LinkEndpoint::Verdict::kAccepted;
  }
  if (accepted != static_cast<std::size_t>(state.iterations()))
    state.SkipWithError("a packet was not accepted");
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_V2MacAndVerifyPerPacket);

static void BM_DriverCoreMeasurementToCommand(benchmark::State& state) {
  // A v2 rig endpoint seals the measurements as they are needed (the sealing is not timed).
  DriverConfig c;
  c.link.key = rig_rt::randomKey();
  rig_rt::LinkEndpoint rig(c.link, rig_rt::LinkEndpoint::Receives::kCommands);
  RigDriverCore d{c};
  std::uint8_t cmd[kMaxPacketSize], meas[kMaxPacketSize];
  RigSample s;
  double t = 0.0;
  std::uint64_t i = 0;
  CommandPacket back;
  for (auto _ : state) {
    state.PauseTiming();
    MeasurementPacket p;
    p.controller_time_us = 4000ull * (++i);
    p.encoder_counts = static_cast<std::int32_t>(1000 + (i & 1023));
    p.servo_pulse = 15000;
    const std::size_t n = rig.seal(p, meas);
    state.ResumeTiming();
    t += 0.004;
    d.onDatagram(t, meas, n, &s);
    d.onSteering(t, 0.01);
    d.makeCommand(t, cmd);
    benchmark::DoNotOptimize(cmd);
    state.PauseTiming();
    rig.receive(cmd, d.commandSize(), back);  // the rig's echo opens the driver's session
    state.ResumeTiming();
  }
  if (d.link().stats().accepted + 2 < static_cast<std::uint64_t>(state.iterations()))
    state.SkipWithError("measurements were not accepted");
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DriverCoreMeasurementToCommand);

BENCHMARK_MAIN();
