#include "vsc_delay/gain_chart.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "delay_stability/parallel_for.h"
#include "vsc_delay/d_subdivision.h"

namespace vsc_delay {

using cd = std::complex<double>;

namespace {

struct RowSolver {
  const PlantMatrix& M;
  double tau;
  std::vector<cd> seeds;
  long engine_calls = 0;

  void fromEngine(const delay_stability::RankOneDde& sys) {
    delay_stability::RootOptions opt;
    opt.count = 6;
    const auto res = delay_stability::rightmostRoots(sys, opt);
    ++engine_calls;
    seeds.clear();
    for (const cd& z : res.roots) {
      if (z.imag() >= -1e-12) seeds.push_back(z);
      if (seeds.size() >= 3) break;
    }
  }

  // rightmost real part at (kv, kr), warm started
  double solve(double kv, double kr) {
    const auto sys = rankOne(M, kv, kr, tau);
    if (seeds.empty() || tau == 0.0) {
      fromEngine(sys);
    } else {
      std::vector<cd> found;
      for (cd z : seeds) {
        if (!delay_stability::newtonRoot(sys, z, 1e-12, 30)) continue;
        if (z.imag() < 0.0) z = std::conj(z);
        bool dup = false;
        for (const cd& w : found) dup = dup || std::abs(w - z) < 1e-7 * (1.0 + std::abs(z));
        if (!dup) found.push_back(z);
      }
      double mre = -std::numeric_limits<double>::infinity();
      for (const cd& z : found) mre = std::max(mre, z.real());
      // verification: no root right of mre (Stepan's count of the shifted function)
      const double d = 1e-7 * (1.0 + std::abs(mre));
      if (found.empty() || stepanCount(M, kv, kr, tau, -(mre + d)) != 0) {
        fromEngine(sys);
      } else {
        std::sort(found.begin(), found.end(),
                  [](const cd& a, const cd& b) { return a.real() > b.real(); });
        seeds = found;
        // keep the seed set alive: top it up when roots merged
        if (seeds.size() < 2) fromEngine(sys);
      }
    }
    double mre = -std::numeric_limits<double>::infinity();
    for (const cd& z : seeds) mre = std::max(mre, z.real());
    return mre;
  }
};

}  // namespace

std::vector<ChartPoint> computeChart(const PlantMatrix& M, double tau,
                                     const delay_stability::GridAxis& kv,
                                     const delay_stability::GridAxis& kr, int threads,
                                     const Progress& progress, ChartStats* stats) {
  std::vector<ChartPoint> out(static_cast<std::size_t>(kv.n) * kr.n);
  std::atomic<long> engine{0};
  delay_stability::parallelFor(
      kr.n, threads,
      [&](long j) {
        RowSolver rs{M, tau, {}, 0};
        for (int i = 0; i < kv.n; ++i) {
          ChartPoint& p = out[static_cast<std::size_t>(j) * kv.n + i];
          p.kv = kv.at(i);
          p.kr = kr.at(j);
          p.max_re = rs.solve(p.kv, p.kr);
          // the verified max_re < 0 already proves that no root is unstable
          p.unstable = p.max_re < -1e-9 ? 0 : stepanCount(M, p.kv, p.kr, tau, 0.0);
          if (p.unstable < 0)
            p.unstable = delay_stability::unstableRootCount(rankOne(M, p.kv, p.kr, tau));
        }
        engine += rs.engine_calls;
      },
      progress, kv.n);
  if (stats) {
    stats->engine_calls = engine;
    stats->points = static_cast<long>(out.size());
  }
  return out;
}

std::vector<GlobalPoint> computeGlobalMap(const BicycleModel& model, double delta, double u,
                                          const Equilibrium& desired, double tau,
                                          const delay_stability::GridAxis& kv,
                                          const delay_stability::GridAxis& kr, int threads,
                                          const Progress& progress) {
  PlantMatrix M;
  M.A = desired.J;
  const auto chart = computeChart(M, tau, kv, kr, threads, nullptr);
  const EquilibriumFinder finder(model, delta, u);
  std::vector<GlobalPoint> out(chart.size());
  delay_stability::parallelFor(
      kr.n, threads,
      [&](long j) {
        for (int i = 0; i < kv.n; ++i) {
          const std::size_t idx = static_cast<std::size_t>(j) * kv.n + i;
          GlobalPoint& g = out[idx];
          g.kv = chart[idx].kv;
          g.kr = chart[idx].kr;
          g.max_re = chart[idx].max_re;
          g.unstable = chart[idx].unstable;
          const auto eqs = finder.find(g.kv, g.kr, desired.v, desired.r);
          g.equilibria = static_cast<int>(eqs.size());
          double best = std::numeric_limits<double>::infinity();
          g.epsilon = std::nan("");
          for (const auto& e : eqs) {
            if (e.type != "saddle") continue;
            ++g.saddles;
            const double d = std::abs(e.r - desired.r);
            if (d < best) {
              best = d;
              g.beta_u = e.beta;
              g.epsilon = std::log(std::abs(desired.beta - e.beta));  // (45)
            }
          }
          if (g.unstable != 0) {
            g.cls = 0;
          } else {
            g.cls = g.equilibria <= 1 ? 1 : 2;
          }
        }
      },
      progress, kv.n);
  return out;
}

}  // namespace vsc_delay
