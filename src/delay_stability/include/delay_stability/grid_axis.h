// One axis of a gain grid: N >= 1 equally spaced values from A to B, written "A:B:N" on the
// command line (or "A:B" where the number of values has a default).
#pragma once

#include <string>

namespace delay_stability {

struct GridAxis {
  double lo = 0.0, hi = 0.0;
  int n = 1;
  double at(int i) const { return n <= 1 ? lo : lo + (hi - lo) * i / (n - 1); }
};

struct AxisRules {
  bool n_optional = false;  // "A:B" allowed, giving default_n values
  int default_n = 2;
  int max_n = 10000;        // N in [1, max_n]
  bool increasing = false;  // B > A required when N > 1
};

// Parses "A:B:N" (or "A:B" when rules.n_optional). Throws sim_core::ParamError(key) with the
// reason (the text found and what is allowed).
GridAxis parseAxis(const std::string& text, const std::string& key, const AxisRules& rules = {});

}  // namespace delay_stability
