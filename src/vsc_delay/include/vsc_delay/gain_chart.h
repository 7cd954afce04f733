// Gain-plane maps of paper 003: the stability chart with decay-rate levels (Figs. 2, 3, 5, 6) and
// the global-stability map with the domain-of-attraction measure epsilon (45) (Fig. 11).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "delay_stability/grid_axis.h"
#include "delay_stability/parallel_for.h"
#include "vsc_delay/bicycle_model.h"
#include "vsc_delay/linear_analysis.h"

namespace vsc_delay {

using Progress = delay_stability::ProgressFn;

struct ChartPoint {
  double kv = 0.0, kr = 0.0;
  double max_re = 0.0;  // rightmost real part [1/s]; -max_re is the decay rate
  int unstable = 0;     // roots with Re > 0 (Stepan's count (27); engine on a boundary)
};

struct ChartStats {
  long engine_calls = 0;  // full collocation solves (row starts and failed verifications)
  long points = 0;
};

// Row by row (k_r fixed, k_v running): warm-started Newton from the neighbour's rightmost roots,
// each result verified by Stepan's count of the roots right of max_re (shifted formula (39)/(27));
// a failed check falls back to the shared engine. Rows are spread over `threads` threads.
std::vector<ChartPoint> computeChart(const PlantMatrix& M, double tau,
                                     const delay_stability::GridAxis& kv,
                                     const delay_stability::GridAxis& kr, int threads = 2,
                                     const Progress& progress = nullptr,
                                     ChartStats* stats = nullptr);

struct GlobalPoint {
  double kv = 0.0, kr = 0.0, max_re = 0.0;
  int unstable = 0;
  int equilibria = 0;  // of the closed loop (7)+(36) for constant histories
  int saddles = 0;
  double beta_u = 0.0;   // side slip of the saddle U with the yaw rate closest to r0 [rad]
  double epsilon = 0.0;  // eq. (45): ln |beta_s - beta_u| (NaN when there is no saddle)
  // 0: locally unstable; 1: locally stable, the desired state is the only equilibrium (globally
  // stable in the sense of section 5.5); 2: locally stable with other equilibria (epsilon).
  int cls = 0;
};

std::vector<GlobalPoint> computeGlobalMap(const BicycleModel& model, double delta, double u,
                                          const Equilibrium& desired, double tau,
                                          const delay_stability::GridAxis& kv,
                                          const delay_stability::GridAxis& kr, int threads = 2,
                                          const Progress& progress = nullptr);

}  // namespace vsc_delay
