// Metrics of one closed-loop run (ClosedLoop) and the rules that stop a run early.
//
// Deviation from the straight equilibrium about the reference's target lane, in the scaled norm
//   e(t) = max(|Y - Y_target| / 1 m, |psi1|, |psi2|, |sigma1| / (1 m/s), |sigma2| 1 s,
//              |sigma3| 1 s)                                                       [-]
// (every state but X; Y_target = the reference's final lane).
//
// Early stop rules (checked after every step, each reported as stop_reason):
//   jackknife  the simulator raised its jackknife event (|psi2| > jackknife_limit):
//              verdict jackknife, jackknife_time = the stamp of the first state beyond it;
//   diverged   a state value is not finite, or e > divergence_factor * e_scale with
//              e_scale = max(e(0), |lane width|, 1e-3), or, when the linear theory of the
//              point says unstable (max_re > 0: the equilibrium is unstable by Lyapunov's
//              indirect method), max(|Y - Y_target| / 1 m, |psi1|, |psi2|) >
//              max(unstable_growth_factor * e_scale, jackknife_limit) (the observed growth
//              confirms it; a run heading for a jackknife still gets there first): verdict
//              unstable;
//   settled    ALL of: (a) the linear theory of the same point says the equilibrium is locally
//              asymptotically stable (max_re < 0, given and finite; Lyapunov's indirect method);
//              (b) the reference has reached its final lane (t >= lane-change end);
//              (c) e <= settle_fraction * e_peak (e_peak = the largest e so far) at every step of
//              the last settle_dwell + 2 (tau + T_s) + 5 T_f seconds, so the whole delay history,
//              the held sample and the filter state are that small too: verdict stable.
//              A run that is unstable in the linear sense (max_re >= 0, however slowly it grows
//              and however small it is) is never stopped as settled: it runs to the duration
//              (or until the growth rule of diverged) and gets its verdict from the fit below. And
//              with max_re < 0 a run is only stopped after its observed deviation fell by the
//              factor settle_fraction (1e-2) below its peak and stayed there for the dwell, which a
//              run outside the basin of attraction does not do (from the small perturbations of a
//              sweep, 0.01 rad, that is 1e-4 rad: deep in the range where the linearisation holds).
//   duration   none of the above before the duration: the verdict comes from the fitted decay
//              rate on the analysis window (stable when the rate is > 0, unstable otherwise; no
//              fit: stable when the deviation at the end of the window is below 10 % of its
//              start).
//
// decay_rate: Prony fit (least-squares linear prediction of order 6 over Y - Y_target, psi1,
// psi2 sampled every 0.02 s) on the analysis window [max(lane-change end, t_stop / 2), t_stop],
// samples below 1e-8 e_peak left out; the rate of the slowest fitted mode that carries
// an amplitude (> 1e-3 of the channel), > 0 decays [1/s].
// Empty (NaN) when there are fewer than 30 usable samples.
#pragma once

#include <limits>
#include <string>

#include "trailer_control/closed_loop.h"

namespace trailer_control {

struct EarlyStopOptions {
  bool enabled = true;                   // false: every run goes to the duration (jackknife too)
  double settle_fraction = 1e-2;         // [-]
  double settle_dwell = 1.0;             // [s], plus 2 (tau + T_s) + 5 T_f
  double divergence_factor = 1e3;        // [-]
  double unstable_growth_factor = 10.0;  // [-], when the linear theory says unstable
  double fit_spacing = 0.02;             // decimation of the fit samples [s]
};

enum class StopReason { kDuration, kSettled, kDiverged, kJackknife };
const char* toString(StopReason r);

struct RunMetrics {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::string verdict;            // stable | unstable | jackknife
  double decay_rate = kNone;      // [1/s], > 0 decays
  double peak_psi2 = 0.0;         // max |psi2| [rad]
  double jackknife_time = kNone;  // [s]
  double lane_error = kNone;      // Y - target at the end (lane change only) [m]
  double lane_overshoot = kNone;  // beyond the target in the change's direction [m]
  StopReason stop_reason = StopReason::kDuration;
  double t_end = 0.0;  // stamp of the last state [s]
  long steps = 0;
};

// Runs `loop` from reset() under the rules above. max_re: the linear theory's rightmost real
// part for the same point (NaN when unknown: no settled stop).
RunMetrics runMetrics(ClosedLoop& loop, const EarlyStopOptions& options, double max_re);

// The deviation e(t) of the state x for the target lane Y_target [m].
double deviation(const trailer_dynamics::State& x, double Y_target);

}  // namespace trailer_control
