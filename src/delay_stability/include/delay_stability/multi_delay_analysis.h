// Generic analyses of a two-parameter family of several-delay systems (the cores of
// `dde_stability chart`, `boundary`, `delay-margin` and `margin-chart`):
//
//   x'(t) = A_0(x, y) x(t) + sum_k A_k(x, y) x(t - tau_k(x, y)),
//   D(lambda; x, y) = det(lambda I - A_0 - sum_k A_k e^{-lambda tau_k})
//
// The family is a callback (x, y) -> MultiDelayDde; x and y are the two chart axes and may be
// parameters or delays, entering in any way (not assumed affine).
//
// - chart: rightmostRoots (multi_delay_dde.h) on a grid, x outermost.
// - boundary (D-subdivision): the static branch D(0; x, y) = 0 (one real equation, a curve in
//   the plane) and the Hopf branches D(i omega; x, y) = 0, omega > 0 (two real equations in
//   (omega, x, y), a curve in 3-space projected to the plane), each traced by pseudo-arclength
//   continuation. The Newton Jacobian is by central finite differences (in omega too); every
//   returned point is a Newton-converged solution with relativeResidual <= residual_tol. Seeds
//   come from a coarse scan: the sign of D(0) on the grid (static) and the unstable-root count of
//   rightmostRoots on the grid (Hopf: where neighbouring counts differ, the edge is bisected and
//   the root nearest the axis starts Newton), so closed curves larger than a scan cell are found.
//   Curves end exactly on the window's edges (the edge point is solved with the edge coordinate
//   fixed). An axis that is a delay (D 2 pi / omega-periodic in it) gets the copies of every Hopf
//   point at tau + 2 pi k / omega.
// - delay margin of one delay (the terms `terms` share the varied delay tau, the others stay):
//   at lambda = i omega, det(P(omega) - z Q) = 0 with z = e^{-i omega tau},
//   P = i omega I - A_0 - sum_{k not varied} A_k e^{-i omega tau_k}, Q = sum_{k varied} A_k, i.e.
//   1 / z is an eigenvalue mu of P^{-1} Q. A crossing is a frequency where |mu| = 1: found by the
//   change of #{|mu| > 1} on an omega grid up to the bound ||A_0|| + sum ||A_k|| (no crossing
//   above it), bisected to machine precision and polished by Newton on D(i omega; tau) = 0 in
//   (omega, tau); tau = (arg mu mod 2 pi) / omega is its first delay. The margin is the smallest
//   such tau when the system is stable at tau = 0 (0 when it is not, +inf without crossing), then
//   confirmed by rightmostRoots (stable just below, a root on the axis at the margin), with a
//   fallback to bisection on max_re when that check fails.
//
// Contract (implemented in src/multi_delay_analysis.cpp, tested in
// test/test_multi_delay_analysis.cpp).
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "delay_stability/boundary_io.h"
#include "delay_stability/d_boundary.h"
#include "delay_stability/delay_margin.h"
#include "delay_stability/grid_axis.h"
#include "delay_stability/multi_delay_dde.h"
#include "delay_stability/parallel_for.h"

namespace delay_stability {

// The system at the chart point (x, y). Must be safe to call from several threads at once.
using DdeFamily = std::function<MultiDelayDde(double x, double y)>;

// ---------------------------------------------------------------- chart
struct FamilyChartCell {
  double x = 0.0, y = 0.0;
  double max_re = 0.0;     // real part of the rightmost root [1/s]
  int unstable_roots = 0;  // roots with Re > 1e-9 (all of them: count is raised until one is not)
  double omega = 0.0;      // |imaginary part| of the rightmost root [rad/s], >= 0
  bool converged = false;  // rightmostRoots' convergence flag
};

struct FamilyChartOptions {
  int threads = 1;
  ProgressFn progress;  // (done, total) in points, e.g. ProgressEta(std::cerr, "chart", "points")
  MultiDelayOptions roots;  // count is the first count; raised while every root found is unstable
};

// n_x n_y cells, x outermost (index i_x n_y + i_y). Throws std::invalid_argument on an axis with
// n < 1 or non-finite ends, and whatever the family or rightmostRoots throw (naming the point).
std::vector<FamilyChartCell> familyChart(const DdeFamily& f, const GridAxis& x, const GridAxis& y,
                                         const FamilyChartOptions& opt = {});

// CSV "<x>,<y>,max_re,unstable_roots,omega". Throws std::runtime_error when it cannot write.
void writeFamilyChartCsv(const std::string& path, const std::vector<FamilyChartCell>& cells,
                         const std::string& x, const std::string& y);

// ---------------------------------------------------------------- boundary
struct FamilyBoundaryOptions {
  int scan = 24;            // seed scan: scan x scan points over the window (>= 2)
  bool x_is_delay = false;  // D is 2 pi / omega-periodic in x: add the copies x + 2 pi k / omega
  bool y_is_delay = false;  // the same for y
  double step = 0.01;       // first continuation step, relative to the window (scaled units)
  double max_step = 0.02;   // largest step
  double min_step = 1e-6;   // smallest step before a branch is given up
  double max_turn = 0.1;    // largest tangent turn per step [rad] (else the step is halved)
  double residual_tol = 1e-10;  // largest relativeResidual of a returned point
  int max_points = 4000;        // per branch (each direction)
  double omega_max = 0.0;       // [rad/s]; 0: 1.5 max(||A_0||_F + sum ||A_k||_F) over the scan
  int threads = 1;              // the seed scan's rightmostRoots
  ProgressFn progress;          // seed scan progress (points)
  MultiDelayOptions roots;      // for the seed scan
};

struct FamilyBoundaryStats {
  long evaluations = 0;                  // determinant evaluations
  int seeds_static = 0, seeds_hopf = 0;  // seeds found by the scan
  int curves_static = 0, curves_hopf = 0, copies = 0;
  int rejected_points = 0;               // Newton failures or residual above residual_tol
  bool static_identically_zero = false;  // lambda = 0 is a root at every scan point
  double omega_max = 0.0;                // [rad/s]
};

// Curves clipped to the window (BoundaryCurve of d_boundary.h: kind kStatic (omega 0) or kHopf,
// crossing_roots 1 or 2, unstable_side from the root's sensitivity). Write them with
// writeBoundaryCsv / boundaryJson (boundary_io.h). Throws std::invalid_argument on an empty
// window or bad options.
std::vector<BoundaryCurve> familyBoundary(const DdeFamily& f, const GainWindow& w,
                                          const FamilyBoundaryOptions& opt = {},
                                          FamilyBoundaryStats* stats = nullptr);

// D(lambda) / prod_i s_i, s_i^2 = |lambda|^2 + ||row_i A_0||^2 + sum_k |e^{-lambda tau_k}|^2
// ||row_i A_k||^2 (rows of the terms, so smooth and not small at a root; |.| <= (1 + K)^{n/2} for
// K terms by Hadamard's inequality): the function the boundary tracer solves.
std::complex<double> normalisedCharacteristic(const MultiDelayDde& sys,
                                              std::complex<double> lambda);

// ---------------------------------------------------------------- delay margin
struct DelayCrossing {
  double omega = 0.0;  // [rad/s] > 0
  double tau = 0.0;    // first delay with the root i omega [s]; the others at tau + 2 pi k / omega
};

struct FamilyMarginResult {
  double tau_margin = 0.0;  // [s]: 0 unstable at tau = 0, +inf stable for every tau
  double omega = std::numeric_limits<double>::quiet_NaN();  // crossing at the margin [rad/s]
  // "unstable at tau = 0", "no crossing (stable for every tau)", "crossing" (verified by
  // rightmostRoots), "crossing (unverified)", or "bisection" (fallback on max_re).
  std::string method;
  std::vector<DelayCrossing> crossings;  // every crossing frequency, ascending in tau
  double max_re_0 = 0.0;                 // rightmost real part at tau = 0 [1/s]
  // stable at 0 and max_re at tau = 1e-4 / (1 + |lambda_0|) is below max_re_0
  bool delay_helps = false;
};

struct FamilyMarginOptions {
  bool verify = true;       // confirm with rightmostRoots (and fall back to bisection)
  int omega_samples = 600;  // at least this many omega samples up to the bound
  double tau_max = 100.0;   // bisection fallback: search limit [s]
  MultiDelayOptions roots;
};

// Delay margin of the delay shared by sys.terms[terms[i]] (their tau is ignored; the other terms
// keep theirs). Throws std::invalid_argument on an empty, repeated or out-of-range index list,
// or a bad system.
FamilyMarginResult familyDelayMargin(const MultiDelayDde& sys, const std::vector<int>& terms,
                                     const FamilyMarginOptions& opt = {});

// The delay-margin JSON, with the vehicle tools' field names: "tau_margin" (null when +inf),
// "omega", "method", "crossing_omegas", "crossings" [{omega, tau}], "max_re_0",
// "stable_without_delay", "delay_helps".
sim_core::json::Json familyMarginJson(const FamilyMarginResult& r);

struct FamilyMarginChartOptions {
  int threads = 1;
  ProgressFn progress;         // points
  FamilyMarginOptions margin;  // verify defaults to false here (see familyMarginChart)
  FamilyMarginChartOptions() { margin.verify = false; }
};

// Margins over a grid, x outermost (MarginPoint of delay_margin.h; write with writeMarginCsv /
// marginJson of boundary_io.h). Without verify by default (it costs two more rightmostRoots per
// point). The family's tau of the varied terms is ignored (it may be 0). Errors name the point.
std::vector<MarginPoint> familyMarginChart(const DdeFamily& f, const std::vector<int>& terms,
                                           const GridAxis& x, const GridAxis& y,
                                           const FamilyMarginChartOptions& opt = {});

}  // namespace delay_stability
