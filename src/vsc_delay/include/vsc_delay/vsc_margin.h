// Delay margins of the 2-state VSC loop (paper 003, eqs. 18-21): the VSC assembly of the generic
// delay-margin engine (delay_stability/delay_margin.h). The plant matrix is the completely
// linearised (13) or the Jacobian (35) at the equilibrium; the feedback B = [0 0; k_v -k_r] is
// rank one (b = [0, 1], k = [k_v, -k_r]) and affine in (k_v, k_r).
#pragma once

#include "delay_stability/d_boundary.h"
#include "delay_stability/delay_margin.h"
#include "vsc_delay/linear_analysis.h"

namespace vsc_delay {

// x = k_v, y = k_r (tau = 0; the margin engines ignore it).
delay_stability::AffineLoop vscAffineLoop(const PlantMatrix& M);

delay_stability::DelayMarginResult vscDelayMargin(
    const PlantMatrix& M, double kv, double kr,
    const delay_stability::DelayMarginOptions& opt = {});

}  // namespace vsc_delay
