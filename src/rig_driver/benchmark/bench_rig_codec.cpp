// Decoder and encoder throughput (packets/s = items_per_second) and the driver core's full
// per-measurement path (decode, convert, estimate, watchdogs, limit, encode the command).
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

static void BM_DriverCoreMeasurementToCommand(benchmark::State& state) {
  const auto v = packets(1 << 16);
  RigDriverCore d{DriverConfig{}};
  std::size_t i = 0;
  std::uint8_t cmd[kCommandSize];
  RigSample s;
  double t = 0.0;
  for (auto _ : state) {
    t += 0.004;
    d.onDatagram(t, v[i].data(), kMeasurementSize, &s);
    d.onSteering(t, 0.01);
    d.makeCommand(t, cmd);
    benchmark::DoNotOptimize(cmd);
    if (++i == v.size()) {
      state.PauseTiming();
      i = 0;
      d = RigDriverCore{DriverConfig{}};
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DriverCoreMeasurementToCommand);

BENCHMARK_MAIN();
