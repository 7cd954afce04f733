// 400 x 400 gain chart with decay-rate levels (max Re of the rightmost root and Stepan's count per
// point) for the 2-state delayed model, 2 threads. Target: <= 2 s.
#include <benchmark/benchmark.h>

#include "delay_stability/tool_process.h"
#include "sim_core/param_file.h"
#include "vsc_delay/bicycle_model.h"
#include "vsc_delay/gain_chart.h"
#include "vsc_delay/linear_analysis.h"
#include "vsc_delay/vsc_margin.h"

using namespace vsc_delay;

namespace {
PlantMatrix plant(const char* file, bool linear) {
  const VscParams p = VscParams::fromParams(sim_core::loadParamFile(
      delay_stability::findPackageFile("vsc_delay", "config/" + std::string(file))));
  if (linear) return linearMatrix(p, 35.0);
  const BicycleModel m(p, TyreKind::kPac2002);
  PlantMatrix M;
  M.A = principalEquilibrium(EquilibriumFinder(m, 0.2, 15.0).find()).J;
  return M;
}

void run(benchmark::State& st, const PlantMatrix& M, double tau, delay_stability::GridAxis kv,
         delay_stability::GridAxis kr) {
  ChartStats s;
  for (auto _ : st) {
    auto c = computeChart(M, tau, kv, kr, 2, nullptr, &s);
    benchmark::DoNotOptimize(c.data());
  }
  st.counters["points"] = static_cast<double>(s.points);
  st.counters["engine_calls"] = static_cast<double>(s.engine_calls);
}
}  // namespace

static void BM_Chart400_OversteerLinear_tau02(benchmark::State& st) {
  run(st, plant("vsc_oversteer.yaml", true), 0.2, {-1.0, 3.0, 400}, {-10.0, 30.0, 400});
}
static void BM_Chart400_UndersteerPac2002_tau02(benchmark::State& st) {
  run(st, plant("vsc_understeer.yaml", false), 0.2, {-1.5, 1.0, 400}, {-3.0, 8.0, 400});
}
BENCHMARK(BM_Chart400_OversteerLinear_tau02)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_Chart400_UndersteerPac2002_tau02)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);
// 400 x 400 delay-margin map of the 2-state loop (linear oversteer, 35 m/s), 2 threads.
static void BM_MarginMap400_OversteerLinear(benchmark::State& st) {
  const delay_stability::MarginMap map(vscAffineLoop(plant("vsc_oversteer.yaml", true)));
  std::vector<double> kv, kr;
  for (int i = 0; i < 400; ++i) {
    kv.push_back(-1.0 + 4.0 * i / 399.0);
    kr.push_back(-10.0 + 40.0 * i / 399.0);
  }
  for (auto _ : st) {
    auto m = map.grid(kv, kr, 2);
    benchmark::DoNotOptimize(m.data());
  }
}
BENCHMARK(BM_MarginMap400_OversteerLinear)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_MAIN();
