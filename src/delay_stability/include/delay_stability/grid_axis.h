// One axis of a parameter grid, given on command lines as "A:B:N".
#pragma once

#include <string>

namespace delay_stability {

// An axis "A:B:N": N >= 1 equally spaced values from A to B (N = 1 gives A).
struct GridAxis {
  double lo = 0.0, hi = 0.0;
  int n = 1;
  double at(int i) const { return n <= 1 ? lo : lo + (hi - lo) * i / (n - 1); }
};
// Parses "A:B:N"; throws sim_core::ParamError(key) with the reason.
GridAxis parseAxis(const std::string& text, const std::string& key);

}  // namespace delay_stability
