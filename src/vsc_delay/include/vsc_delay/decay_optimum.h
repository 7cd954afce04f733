// Decay-rate optimisation of section 5.1-5.2: the gains (k_v, k_r) that minimise the real part of
// the rightmost characteristic root, zeta_max = -min max Re(lambda), for the 2-state model with
// delay tau. Closed forms (41)/(42) and (44) next to a numerical optimum of the spectrum.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vsc_delay/linear_analysis.h"

namespace vsc_delay {

// Real part of the rightmost root by the shared engine (delay_stability::rightmostRoots).
double rightmostRe(const PlantMatrix& M, double kv, double kr, double tau);

// A double complex pair lambda = -zeta +- i omega (the peak of a shifted D-curve, eq. 43-44).
struct DoublePair {
  double zeta = 0.0, omega = 0.0, kv = 0.0, kr = 0.0;
};
// All solutions with 0 < omega < omega_max (default 2 pi / tau) and zeta > 0 found from a grid of
// starting points, largest zeta first.
std::vector<DoublePair> solveDoublePair(const PlantMatrix& M, double tau, double omega_max = 0.0);
// Residuals of eq. (44) as printed (two lines), for cross-checking solveDoublePair.
Eigen::Vector2d eq44Residual(double b0, double c0, double tau, double zeta, double omega);

struct DecayOptimum {
  double zeta = 0.0, kv = 0.0, kr = 0.0;  // numerical optimum (1/s, gains of eq. 19)
  double omega = 0.0;                     // frequency of the rightmost pair (0: real root)
  std::string method;          // "triple real root", "double complex pair" or "direct search"
  double engine_max_re = 0.0;  // rightmost real part at (kv, kr) by the engine
  std::optional<double> formula41, formula44, tau_star;
};

// Coarse grid + Nelder-Mead on the engine's rightmost real part inside the first lobe of the
// D-curve, then polished by Newton on the coalescence conditions (triple real root: D = D' = D''
// = 0; double complex pair: D = D' = 0) and verified with the engine. tau > 0.
DecayOptimum optimiseDecay(const PlantMatrix& M, double tau);

// tau_bar: the delay in (0, tau_star) where (41) is smallest (Fig. 7). Empty without tau_star.
std::optional<double> tauBar(double b0, double c0);

}  // namespace vsc_delay
