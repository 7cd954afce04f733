// Phase plane of the delayed non-linear loop (Figs. 9-10): 400 trajectories of 10 s (PAC2002,
// tau = 0.2 s, RK4 with dt = 5 ms), 2 threads. Target: <= 5 s.
#include <benchmark/benchmark.h>

#include "delay_stability/tool_process.h"
#include "sim_core/param_file.h"
#include "vsc_delay/bicycle_model.h"
#include "vsc_delay/delayed_simulation.h"

using namespace vsc_delay;

static void BM_PhasePlane400x10s(benchmark::State& st) {
  const VscParams p = VscParams::fromParams(sim_core::loadParamFile(
      delay_stability::findPackageFile("vsc_delay", "config/vsc_understeer.yaml")));
  const BicycleModel m(p, TyreKind::kPac2002);
  const Equilibrium e = principalEquilibrium(EquilibriumFinder(m, 0.2, 15.0).find());
  LoopSetup s;
  s.delta = 0.2;
  s.u = 15.0;
  s.kv = -0.2733;
  s.kr = 1.2918;
  s.tau = 0.2;
  s.v0 = e.v;
  s.r0 = e.r;
  std::vector<Eigen::Vector2d> starts;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) starts.emplace_back(-0.4 + 0.8 * i / 19.0, -0.4 + 1.8 * j / 19.0);
  SimOptions o;
  o.duration = 10.0;
  o.dt_max = 0.005;
  o.sample_every = 4;
  long steps = 0;
  for (auto _ : st) {
    const auto tr = phasePlane(m, s, starts, o, 2);
    steps = 0;
    for (const auto& t : tr) steps += static_cast<long>(t.t.size());
    benchmark::DoNotOptimize(tr.data());
  }
  st.counters["trajectories"] = static_cast<double>(starts.size());
  st.counters["samples"] = static_cast<double>(steps);
}
BENCHMARK(BM_PhasePlane400x10s)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_MAIN();
