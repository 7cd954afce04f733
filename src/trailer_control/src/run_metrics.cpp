#include "trailer_control/run_metrics.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

namespace trailer_control {

using trailer_model::State;

const char* toString(StopReason r) {
  switch (r) {
    case StopReason::kDuration:
      return "duration";
    case StopReason::kSettled:
      return "settled";
    case StopReason::kDiverged:
      return "diverged";
    case StopReason::kJackknife:
      return "jackknife";
    case StopReason::kGrowing:
      return "growing";
  }
  return "unknown";
}

double deviation(const State& x, double Y_target) {
  using namespace trailer_model;
  double e = std::fabs(x[kY] - Y_target);
  e = std::max(e, std::fabs(x[kPsi1]));
  e = std::max(e, std::fabs(x[kPsi2]));
  e = std::max(e, std::fabs(x[kSigma1]));
  e = std::max(e, std::fabs(x[kSigma2]));
  e = std::max(e, std::fabs(x[kSigma3]));
  return e;
}

namespace {

struct FitSample {
  double t, e, c[3];  // stamp [s], deviation, Y - Y_target, psi1, psi2
};

// Prony: s[j + p] = sum_k a_k s[j + p - k] for every channel (least squares), modes = roots of
// the characteristic polynomial; the rate of the slowest one. Samples are equally spaced by h.
double pronyRate(const std::vector<FitSample>& v, std::size_t from, std::size_t to, double h) {
  const int p = 6;
  const int n = static_cast<int>(to - from);
  if (n < 30) return RunMetrics::kNone;
  const int rows_per = n - p;
  Eigen::MatrixXd M(3 * rows_per, p);
  Eigen::VectorXd rhs(3 * rows_per);
  int row = 0;
  for (int c = 0; c < 3; ++c) {
    double scale = 0.0;
    for (int j = 0; j < n; ++j) scale = std::max(scale, std::fabs(v[from + j].c[c]));
    if (scale == 0.0) scale = 1.0;
    for (int j = 0; j < rows_per; ++j, ++row) {
      for (int k = 0; k < p; ++k) M(row, k) = v[from + j + p - 1 - k].c[c] / scale;
      rhs(row) = v[from + j + p].c[c] / scale;
    }
  }
  const Eigen::VectorXd a = M.colPivHouseholderQr().solve(rhs);
  if (!a.allFinite()) return RunMetrics::kNone;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(p, p);
  for (int k = 0; k < p; ++k) C(0, k) = a(k);
  for (int k = 1; k < p; ++k) C(k, k - 1) = 1.0;
  const Eigen::VectorXcd z = Eigen::EigenSolver<Eigen::MatrixXd>(C, false).eigenvalues();
  // Amplitudes of the modes in each channel (least squares on the Vandermonde matrix): a root
  // the data does not carry (the fit's spare order) has no amplitude and is left out.
  Eigen::MatrixXcd Vm(n, p);
  for (int k = 0; k < p; ++k) {  // each column scaled to a largest magnitude of 1
    std::complex<double> w(1.0, 0.0);
    if (std::abs(z(k)) <= 1.0) {
      for (int j = 0; j < n; ++j, w *= z(k)) Vm(j, k) = w;
    } else {
      const std::complex<double> zi = 1.0 / z(k);
      for (int j = n - 1; j >= 0; --j, w *= zi) Vm(j, k) = w;
    }
  }
  const auto qr = Vm.colPivHouseholderQr();
  std::vector<double> weight(p, 0.0);
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXcd y(n);
    double scale = 0.0;
    for (int j = 0; j < n; ++j) {
      y(j) = v[from + j].c[c];
      scale = std::max(scale, std::fabs(v[from + j].c[c]));
    }
    if (scale == 0.0) continue;
    const Eigen::VectorXcd amp = qr.solve(y);
    for (int k = 0; k < p; ++k) {
      weight[k] = std::max(weight[k], std::abs(amp(k)) / scale);
    }
  }
  double zmax = 0.0;
  for (int k = 0; k < p; ++k)
    if (weight[k] > 1e-3 && std::isfinite(weight[k])) zmax = std::max(zmax, std::abs(z(k)));
  if (!(zmax > 0.0) || !std::isfinite(zmax)) return RunMetrics::kNone;
  return -std::log(zmax) / h;
}

}  // namespace

RunMetrics runMetrics(ClosedLoop& loop, const EarlyStopOptions& o, double max_re) {
  using namespace trailer_model;
  loop.reset();
  const ClosedLoopConfig& cfg = loop.config();
  const ReferencePath& ref = cfg.controller.reference;
  const ControlSettings& cs = cfg.controller.settings;
  const bool lane = ref.kind == ReferencePath::Kind::kLaneChange;
  const double Yt = ref.target();
  const double t_ref_end = lane ? ref.start + ref.duration : 0.0;
  const double dwell = o.settle_dwell + 2.0 * (cs.tau + cs.T_s) + 5.0 * cs.T_f;
  const bool may_settle = o.enabled && std::isfinite(max_re) && max_re < 0.0;
  const bool linear_unstable = o.enabled && std::isfinite(max_re) && max_re > 0.0;
  const double dt = cfg.plant.sim.dt;
  const long fit_every = std::max(1L, std::lround(o.fit_spacing / dt));
  const double h = static_cast<double>(fit_every) * dt;

  RunMetrics m;
  double e = deviation(loop.state(), Yt);
  double e_peak = e;
  const double e_scale = std::max({e, lane ? std::fabs(ref.width) : 0.0, 1e-3});
  double quiet_since = e <= 0.0 ? loop.time() : -1.0;  // start of the run of small e
  double confirm_since = quiet_since;                  // the same for confirm_fraction
  // Fit-confirmed stops (checked every confirm_interval while their cheap conditions hold).
  const double T = cfg.plant.duration;
  const double steer_limit = std::min(cs.steering_limit, cfg.plant.sim.steering_limit);
  const bool may_grow = linear_unstable && T > 0.0 && cs.steering_rate_limit == 0.0;
  const double tol = o.confirm_tolerance * std::fabs(max_re);
  double next_check = -1.0;
  std::size_t win_from = 0;  // first fit sample of the check window
  long fit_countdown = fit_every;
  double overshoot = 0.0;
  bool reached_lane = false;
  std::vector<FitSample> fit;
  // the whole run's samples, at most 2^20 ahead of time (the vector grows past that)
  fit.reserve(static_cast<std::size_t>(std::min(cfg.plant.duration / h + 2.0, 1048576.0)));
  auto record = [&](const State& x, double t) {
    fit.push_back({t, e, {x[kY] - Yt, x[kPsi1], x[kPsi2]}});
  };
  record(loop.state(), loop.time());
  m.peak_psi2 = std::fabs(loop.state()[kPsi2]);

  while (!loop.finished()) {
    const bool jk = loop.advance();
    const State& x = loop.state();
    const double t = loop.time();
    ++m.steps;
    m.peak_psi2 = std::max(m.peak_psi2, std::fabs(x[kPsi2]));
    if (lane && t >= ref.start) {
      reached_lane = true;
      const double sgn = ref.width >= 0 ? 1.0 : -1.0;
      overshoot = std::max(overshoot, sgn * (x[kY] - Yt));
    }
    if (jk && !std::isfinite(m.jackknife_time)) {
      m.jackknife_time = t;
      if (o.enabled) {
        m.stop_reason = StopReason::kJackknife;
        break;
      }
    }
    e = deviation(x, Yt);
    const bool finite = std::isfinite(x.sum());  // NaN or inf anywhere makes the sum so
    if (!finite || !(e <= o.divergence_factor * e_scale)) {
      if (!finite || o.enabled) {
        m.stop_reason = StopReason::kDiverged;
        break;
      }
    }
    if (--fit_countdown == 0) {  // loop.index() % fit_every == 0
      fit_countdown = fit_every;
      record(x, t);
    }
    e_peak = std::max(e_peak, e);
    if (may_settle) {
      if (e <= o.settle_fraction * e_peak) {
        if (quiet_since < 0.0) quiet_since = t;
        if (t >= t_ref_end && t - quiet_since >= dwell) {
          m.stop_reason = StopReason::kSettled;
          break;
        }
      } else {
        quiet_since = -1.0;
      }
      if (e <= o.confirm_fraction * e_peak) {
        if (confirm_since < 0.0) confirm_since = t;
      } else {
        confirm_since = -1.0;
      }
    }
    const bool settle_candidate =
        may_settle && confirm_since >= 0.0 && t >= t_ref_end && t - confirm_since >= dwell;
    const bool grow_candidate = may_grow && t >= t_ref_end + dwell;
    if ((settle_candidate || grow_candidate) && t >= next_check) {
      next_check = t + o.confirm_interval;
      const double t_a = std::max({t_ref_end, 0.5 * t, t - o.confirm_window});
      while (win_from < fit.size() && fit[win_from].t < t_a - 1e-9) ++win_from;
      if (win_from < fit.size() && t - fit[win_from].t >= o.confirm_min_window) {
        bool fit_now = settle_candidate;
        if (grow_candidate) {
          // The linear growth from the window's largest deviation to the duration must stay in
          // the linear regime: small angles and an unsaturated command.
          double env = 0.0, cmd = 0.0;
          for (std::size_t i = win_from; i < fit.size(); ++i) {
            env = std::max(env, fit[i].e);
            cmd =
                std::max(cmd, std::fabs(cs.P_Y * fit[i].c[0]) + std::fabs(cs.P_psi1 * fit[i].c[1]) +
                                  std::fabs(cs.P_psi2 * fit[i].c[2]));
          }
          const double growth = std::exp(max_re * (T - t));
          fit_now = env * growth <= o.linear_bound * cfg.plant.sim.jackknife_limit &&
                    cmd * growth <= o.command_bound * steer_limit;
        }
        if (fit_now) {
          const double rate = pronyRate(fit, win_from, fit.size(), h);
          if (settle_candidate && rate > 0.0 && std::fabs(rate + max_re) <= tol) {
            m.stop_reason = StopReason::kSettled;
            break;
          }
          if (grow_candidate && rate < 0.0 && std::fabs(rate + max_re) <= tol) {
            m.stop_reason = StopReason::kGrowing;
            break;
          }
        }
      }
    }
  }
  const State& x = loop.state();
  m.t_end = loop.time();
  if (lane && reached_lane && x.allFinite()) {
    m.lane_error = x[kY] - Yt;
    m.lane_overshoot = std::max(0.0, overshoot);
  }

  // Analysis window and fit.
  const double t_a = std::max(t_ref_end, 0.5 * m.t_end);
  std::size_t from = 0;
  while (from < fit.size() && fit[from].t < t_a - 1e-9) ++from;
  std::size_t to = from;
  const double floor = 1e-8 * e_peak;
  bool finite = true;
  while (to < fit.size() && fit[to].e > floor) {
    finite = finite && std::isfinite(fit[to].e);
    ++to;
  }
  if (finite) m.decay_rate = pronyRate(fit, from, to, h);
  double a0 = 0.0, a1 = 0.0;
  if (to > from) {
    const std::size_t n = to - from, edge = std::max<std::size_t>(1, n / 10);
    for (std::size_t i = 0; i < edge; ++i) {
      a0 = std::max(a0, fit[from + i].e);
      a1 = std::max(a1, fit[to - 1 - i].e);
    }
  }

  if (std::isfinite(m.jackknife_time)) {
    m.verdict = "jackknife";
  } else if (m.stop_reason == StopReason::kDiverged || m.stop_reason == StopReason::kGrowing) {
    m.verdict = "unstable";
  } else if (m.stop_reason == StopReason::kSettled) {
    m.verdict = "stable";
  } else if (e_peak == 0.0) {
    m.verdict = "stable";  // at the equilibrium from the start, and exactly there throughout
  } else if (std::isfinite(m.decay_rate)) {
    m.verdict = m.decay_rate > 0.0 ? "stable" : "unstable";
  } else {
    m.verdict = to > from && a1 < 0.1 * a0 ? "stable" : "unstable";
  }
  return m;
}

}  // namespace trailer_control
