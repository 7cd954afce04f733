// Metrics of one closed-loop run (ClosedLoop) and the rules that stop a run early.
//
// Deviation from the straight equilibrium about the reference's target lane, in the scaled norm
//   e(t) = max(|Y - Y_target| / 1 m, |psi1|, |psi2|, |sigma1| / (1 m/s), |sigma2| 1 s,
//              |sigma3| 1 s)                                                       [-]
// (every state but X; Y_target = the reference's final lane).
//
// Early stop rules (checked after every step, each reported as stop_reason). The aim: a run
// stopped early gets the verdict the full run would get (measured on the README benchmark's
// 100 x 100 map and on a delayed, filtered map: no verdict differs, doc/batch.md).
//   jackknife  the simulator raised its jackknife event (|psi2| > jackknife_limit):
//              verdict jackknife, jackknife_time = the stamp of the first state beyond it;
//   diverged   a state value is not finite, or e > divergence_factor * e_scale with
//              e_scale = max(e(0), |lane width|, 1e-3): verdict unstable. (There is no stop on
//              moderate growth: a growing run keeps going until its jackknife, the growing rule
//              below or the duration, so that a run on its way to a jackknife gets there.)
//   settled    (a) the linear theory of the same point says the equilibrium is locally
//              asymptotically stable (max_re < 0, given and finite; Lyapunov's indirect
//              method); (b) the reference has reached its final lane (t >= lane-change end);
//              and either
//              (c1) e <= settle_fraction * e_peak (e_peak = the largest e so far) at every step
//              of the last dwell = settle_dwell + 2 (tau + T_s) + 5 T_f seconds (the whole
//              delay history, the held sample and the filter state are that small too), or
//              (c2) e <= confirm_fraction * e_peak over the last dwell, and the Prony fit of
//              the check window (below) gives a decay rate > 0 within confirm_tolerance of
//              -max_re: the run decays at the linear theory's own slowest rate, i.e. it is in
//              the regime where the linearisation holds, and that regime decays. A run
//              converging to anything but the equilibrium (a limit cycle, an offset) fits a
//              rate near 0, not -max_re. Verdict stable.
//              A run that is unstable in the linear sense (max_re >= 0, however slowly it grows
//              and however small it is) is never stopped as settled.
//   growing    (a) the linear theory says unstable (max_re > 0); (b) t >= lane-change end +
//              dwell, no steering-rate limit; (c) from the largest e and the largest
//              |P_Y (Y - Y_target)| + |P_psi1 psi1| + |P_psi2 psi2| of the check window, growth at
//              max_re up to the duration stays in the linear regime: e <= linear_bound
//              jackknife_limit and the command <= command_bound steering_limit (no jackknife and
//              no saturation before the end, so the full run would not jackknife either);
//              (d) the Prony fit of the check window gives a rate < 0 within confirm_tolerance
//              of -max_re (the run grows at the predicted rate): verdict unstable.
//   duration   none of the above before the duration: the verdict comes from the fitted decay
//              rate on the analysis window (stable when the rate is > 0, unstable otherwise; no
//              fit: stable when the deviation at the end of the window is below 10 % of its
//              start).
// Check window of (c2) and (d): [max(lane-change end, t / 2, t - confirm_window), t], at least
// confirm_min_window long; checked every confirm_interval of run time while the other
// conditions hold (a fit costs about as much as a few hundred steps).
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
  bool enabled = true;             // false: every run goes to the duration (jackknife too)
  double settle_fraction = 1e-2;   // [-]
  double settle_dwell = 1.0;       // [s], plus 2 (tau + T_s) + 5 T_f
  double divergence_factor = 1e3;  // [-]
  double fit_spacing = 0.02;       // decimation of the fit samples [s]
  // The fit-confirmed stops (settled by the linear fit, growing): see above.
  double confirm_fraction = 0.25;   // e <= confirm_fraction e_peak over the dwell [-]
  double confirm_tolerance = 0.05;  // |fitted rate + max_re| <= tolerance |max_re| [-]
  double confirm_window = 8.0;      // longest fit window of a check [s]
  double confirm_min_window = 2.0;  // shortest fit window of a check [s]
  double confirm_interval = 1.0;    // run time between two checks of one run [s]
  double linear_bound = 0.1;        // growing: predicted e <= linear_bound jackknife_limit [-]
  double command_bound = 0.5;       // growing: predicted |command| <= command_bound limit [-]
};

enum class StopReason { kDuration, kSettled, kDiverged, kJackknife, kGrowing };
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
double deviation(const trailer_model::State& x, double Y_target);

}  // namespace trailer_control
