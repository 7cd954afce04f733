// Car-trailer closed-loop stability: delay, filter, sample-and-hold, charts and the optimiser.
#include "trailer_control/trailer_stability.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include "delay_stability/parallel_for.h"

namespace trailer_control {

using sim_core::ParamError;
using cd = std::complex<double>;

namespace {

void checkNonNegative(const std::string& key, double v, const std::string& what) {
  if (!std::isfinite(v) || v < 0.0 || v > 100.0) {
    std::ostringstream s;
    s << "'" << key << "' = " << v << " is not allowed: " << what
      << " must be finite and in [0, 100] s";
    throw ParamError(key, s.str());
  }
}

void checkFinite(const std::string& key, double v) {
  if (!std::isfinite(v)) {
    std::ostringstream s;
    s << "'" << key << "' = " << v << " is not allowed: a gain must be finite";
    throw ParamError(key, s.str());
  }
}

}  // namespace

void validate(const LoopOptions& o) {
  checkNonNegative("delay", o.tau, "the feedback delay tau");
  checkNonNegative("filter", o.T_f, "the filter time constant T_f");
  checkNonNegative("sample", o.T_s, "the sampling period T_s");
  checkNonNegative("lag", o.T_a, "the actuator lag T_a");
}

void validate(const TrailerGains& g) {
  checkFinite("P_Y", g.P_Y);
  checkFinite("P_psi1", g.P_psi1);
  checkFinite("P_psi2", g.P_psi2);
}

TrailerStability::TrailerStability(const trailer_model::CarTrailerParams& p, double V)
    : V_(V), lin_(trailer_model::CarTrailerModel(p).linearise(V)) {}

delay_stability::RankOneDde TrailerStability::closedLoop(const TrailerGains& g,
                                                         const LoopOptions& o) const {
  validate(g);
  validate(o);
  const Eigen::VectorXd k = trailer_model::feedbackRow(g.P_Y, g.P_psi1, g.P_psi2);
  delay_stability::RankOneDde s;
  s.tau = o.tau;
  const int n = trailer_model::kLinearSize;
  if (o.T_f > 0.0) {
    s.A = Eigen::MatrixXd::Zero(n + 1, n + 1);
    s.A.topLeftCorner(n, n) = lin_.A;
    s.A.block(n, 0, 1, n) = k.transpose() / o.T_f;
    s.A(n, n) = -1.0 / o.T_f;
    s.b = Eigen::VectorXd::Zero(n + 1);
    s.b.head(n) = lin_.b;
    s.k = Eigen::VectorXd::Zero(n + 1);
    s.k[n] = 1.0;
  } else {
    s.A = lin_.A;
    s.b = lin_.b;
    s.k = k;
  }
  if (o.T_a > 0.0) s = withInputLag(s, o.T_a);
  return s;
}

delay_stability::Spectrum TrailerStability::spectrum(const TrailerGains& g, const LoopOptions& o,
                                                     int count) const {
  const delay_stability::RankOneDde s = closedLoop(g, o);
  if (o.T_s > 0.0) return sampledSpectrum(s, o.T_s, count);
  delay_stability::RootOptions ro;
  ro.count = count;
  const delay_stability::RootResult r = rightmostRoots(s, ro);
  delay_stability::Spectrum sp;
  sp.roots = r.roots;
  sp.max_re = r.max_re;
  sp.unstable = r.unstable;
  sp.converged = r.converged;
  sp.nodes_used = r.nodes_used;
  return sp;
}

double TrailerStability::maxRe(const TrailerGains& g, const LoopOptions& o) const {
  return spectrum(g, o, 1).max_re;
}

std::vector<ChartPoint> stabilityChart(const TrailerStability& model, double P_psi2,
                                       const delay_stability::GridAxis& py,
                                       const delay_stability::GridAxis& ppsi1, const LoopOptions& o,
                                       const ChartOptions& co) {
  validate(o);
  checkFinite("P_psi2", P_psi2);
  if (py.n < 1 || ppsi1.n < 1) throw ParamError("py", "chart axes need N >= 1");
  std::vector<ChartPoint> out(static_cast<long>(py.n) * ppsi1.n);
  const int threads = std::max(1, std::min(co.threads, 64));
  delay_stability::parallelFor(
      py.n, threads,
      [&](long r) {
        for (int c = 0; c < ppsi1.n; ++c) {
          ChartPoint& p = out[r * ppsi1.n + c];
          p.P_Y = py.at(static_cast<int>(r));
          p.P_psi1 = ppsi1.at(c);
          const delay_stability::Spectrum s = model.spectrum({p.P_Y, p.P_psi1, P_psi2}, o, 1);
          p.max_re = s.max_re;
          p.unstable = s.unstable;
          p.converged = s.converged;
        }
      },
      co.progress, ppsi1.n);
  return out;
}

delay_stability::Box2 defaultGainBox() { return {-3.0, -1e-3, -5.0, 30.0}; }

delay_stability::OptimumResult optimiseGains(const TrailerStability& model, double P_psi2,
                                             const LoopOptions& o, const delay_stability::Box2& box,
                                             const delay_stability::OptimiseOptions& opt) {
  validate(o);
  checkFinite("P_psi2", P_psi2);
  auto f = [&](double x, double y) { return model.maxRe({x, y, P_psi2}, o); };
  delay_stability::MaxReProblem p;
  p.f = f;
  p.roots = [&](double x, double y) { return model.spectrum({x, y, P_psi2}, o, 8).roots; };
  if (o.T_s == 0.0) {
    p.characteristic = [&](double x, double y, cd lambda) {
      return characteristic(model.closedLoop({x, y, P_psi2}, o), lambda);
    };
  }
  return minimiseMaxRe(p, box, opt);
}

}  // namespace trailer_control
