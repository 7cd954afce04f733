// Spectrum of a rank-one delayed loop under sample-and-hold: the exact discrete-time map of the
// state and the held samples (period T_s, delay tau = d T_s + tau_r), and its multipliers mu
// reported as exponents lambda = ln(mu) / T_s (principal branch). Also the loop with a first-order
// input lag. No ROS: Eigen and std.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "delay_stability/dde_roots.h"

namespace delay_stability {

struct Spectrum {
  std::vector<std::complex<double>> roots;  // rightmost first
  double max_re = 0.0;                      // [1/s]
  int unstable = 0;                         // roots (multipliers) with Re > 1e-9 (|mu| > 1)
  bool converged = true;                    // root engine self-check
  int nodes_used = 0;                       // Chebyshev nodes (0: no delay or sampled)
};

// The loop with a first-order lag T > 0 [s] between the delayed scalar and the input b (one more
// state, last): T d' = u(t - tau) - d, x' = A x + b d.
delay_stability::RankOneDde withInputLag(const delay_stability::RankOneDde& sys, double T);

// Spectrum of the exact sample-and-hold map of a continuous rank-one loop (delay sys.tau).
Spectrum sampledSpectrum(const delay_stability::RankOneDde& sys, double T_s, int count = 6);

// The discrete-time map itself (state [z; held samples]) for tests.
Eigen::MatrixXd sampledMap(const delay_stability::RankOneDde& sys, double T_s);

}  // namespace delay_stability
