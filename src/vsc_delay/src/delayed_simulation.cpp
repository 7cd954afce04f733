#include "vsc_delay/delayed_simulation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "delay_stability/parallel_for.h"

namespace vsc_delay {

Trajectory simulateDelayedLoop(const BicycleModel& model, const LoopSetup& s,
                               const Eigen::Vector2d& history, const Eigen::Vector2d& x0,
                               const SimOptions& opt) {
  if (!(s.tau >= 0.0) || !std::isfinite(s.tau)) throw std::invalid_argument("tau must be >= 0");
  if (!(opt.duration > 0.0) || !(opt.dt_max > 0.0)) throw std::invalid_argument("bad options");
  const int m = s.tau > 0.0 ? static_cast<int>(std::ceil(s.tau / opt.dt_max - 1e-9)) : 0;
  const double h = m > 0 ? s.tau / m : opt.dt_max;
  const int steps = static_cast<int>(std::ceil(opt.duration / h - 1e-9));
  auto f = [&](const Eigen::Vector2d& x, const Eigen::Vector2d& xd) {
    Eigen::Vector2d d = model.rhs(x, s.delta, s.u);
    d[1] += s.kv * (xd[0] - s.v0) - s.kr * (xd[1] - s.r0);  // (7) / I_z
    return d;
  };
  std::vector<Eigen::Vector2d> X, F;  // solution and derivative on the grid
  X.reserve(steps + 1);
  F.reserve(steps + 1);
  X.push_back(x0);
  auto delayedAt = [&](int j) -> Eigen::Vector2d {  // x(t_j), j may be negative
    if (j < 0) return history;
    return X[j];
  };
  auto delayedMid = [&](int j) -> Eigen::Vector2d {  // x(t_j + h/2)
    if (j < 0) return history;
    return 0.5 * (X[j] + X[j + 1]) + (h / 8.0) * (F[j] - F[j + 1]);
  };
  Trajectory tr;
  tr.t.push_back(0.0);
  tr.x.push_back(x0);
  for (int i = 0; i < steps; ++i) {
    const Eigen::Vector2d& x = X[i];
    Eigen::Vector2d k1, k2, k3, k4;
    if (m == 0) {  // no delay: the feedback acts on the current state
      auto g = [&](const Eigen::Vector2d& y) { return f(y, y); };
      k1 = g(x);
      F.push_back(k1);
      k2 = g(x + 0.5 * h * k1);
      k3 = g(x + 0.5 * h * k2);
      k4 = g(x + h * k3);
    } else {
      const int j = i - m;
      k1 = f(x, delayedAt(j));
      F.push_back(k1);  // F[i]; F[j + 1] with j + 1 <= i exists below
      const Eigen::Vector2d xm = delayedMid(j);
      k2 = f(x + 0.5 * h * k1, xm);
      k3 = f(x + 0.5 * h * k2, xm);
      k4 = f(x + h * k3, delayedAt(j + 1));
    }
    const Eigen::Vector2d xn = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    X.push_back(xn);
    const bool out = !xn.allFinite() || std::abs(std::atan(xn[0] / s.u)) > opt.beta_limit ||
                     std::abs(xn[1]) > opt.r_limit;
    if ((i + 1) % std::max(opt.sample_every, 1) == 0 || out || i + 1 == steps) {
      tr.t.push_back((i + 1) * h);
      tr.x.push_back(xn);
    }
    if (out) {
      tr.diverged = true;
      break;
    }
  }
  return tr;
}

double fittedExponent(const Trajectory& tr, const Eigen::Vector2d& x_eq, double t0, double t1) {
  // envelope: local maxima of the (scaled) distance; a pure exponential uses every sample
  std::vector<double> t, y;
  const std::size_t n = tr.t.size();
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = (tr.x[i] - x_eq).norm();
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (tr.t[i] < t0 || tr.t[i] > t1) continue;
    if (d[i] >= d[i - 1] && d[i] >= d[i + 1] && d[i] > 0.0) {
      t.push_back(tr.t[i]);
      y.push_back(std::log(d[i]));
    }
  }
  if (t.size() < 3) {  // monotone decay: use all samples
    t.clear();
    y.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (tr.t[i] >= t0 && tr.t[i] <= t1 && d[i] > 0.0) {
        t.push_back(tr.t[i]);
        y.push_back(std::log(d[i]));
      }
    }
  }
  if (t.size() < 2) return std::nan("");
  double st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    st += t[i];
    sy += y[i];
    stt += t[i] * t[i];
    sty += t[i] * y[i];
  }
  const double k = static_cast<double>(t.size());
  return (k * sty - st * sy) / (k * stt - st * st);
}

}  // namespace vsc_delay

namespace vsc_delay {

std::vector<Trajectory> phasePlane(const BicycleModel& model, const LoopSetup& s,
                                   const std::vector<Eigen::Vector2d>& starts,
                                   const SimOptions& opt, int threads) {
  std::vector<Trajectory> out(starts.size());
  delay_stability::parallelFor(static_cast<long>(starts.size()), threads, [&](long i) {
    const Eigen::Vector2d x(s.u * std::tan(starts[i][0]), starts[i][1]);
    out[i] = simulateDelayedLoop(model, s, x, x, opt);
  });
  return out;
}

}  // namespace vsc_delay
