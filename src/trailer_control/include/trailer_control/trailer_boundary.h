// Exact stability boundaries and delay margins of the controlled reversing car-trailer: the
// car-trailer assembly of the generic D-subdivision (d_boundary.h) and delay-margin
// (delay_margin.h) engines.
//
// With P_psi2 fixed the characteristic function is affine in (P_Y, P_psi1) (the feedback is rank
// one, k = feedbackRow(P_Y, P_psi1, P_psi2)). Continuous loop (delay tau, filter T_f, actuator
// lag T_a): the filter and the lag are first-order elements between the delayed scalar and the
// plant input (they commute with the gain combination and the delay), so the gains stay in k.
// Sampled loop (T_s > 0): the measurement filter acts before the sampler, on the three measured
// states (Y, psi1, psi2); the exact sample-and-hold map is F = F0 + beta [k^T 0] and its
// characteristic polynomial det(z I - F) is affine in the gains as well.
#pragma once

#include <vector>

#include "delay_stability/d_boundary.h"
#include "delay_stability/delay_margin.h"
#include "trailer_control/trailer_stability.h"

namespace trailer_control {

// x = P_Y, y = P_psi1. Throws ParamError on bad options.
delay_stability::AffineLoop trailerAffineLoop(const TrailerStability& model, double P_psi2,
                                              const LoopOptions& o);

struct TrailerBoundary {
  std::vector<delay_stability::BoundaryCurve> curves;
  std::vector<delay_stability::Region> regions;  // unstable_roots from TrailerStability::spectrum
  delay_stability::BoundaryStats stats;
};

// Curves clipped to the window; regions when `with_regions`. Throws std::invalid_argument on an
// empty window or a singular configuration.
TrailerBoundary trailerBoundary(const TrailerStability& model, double P_psi2, const LoopOptions& o,
                                const delay_stability::GainWindow& w, bool with_regions = true,
                                const delay_stability::BoundaryOptions& bo = {});

// Delay margin of the loop at gains g with filter and lag of `o` (o.tau and o.T_s ignored).
delay_stability::DelayMarginResult trailerDelayMargin(
    const TrailerStability& model, const TrailerGains& g, const LoopOptions& o,
    const delay_stability::DelayMarginOptions& dm = {});

}  // namespace trailer_control
