// The grid-axis flag of the delay-stability tools (trailer_stability, vsc_stability) on the suite's
// command-line layer, sim_core/cli.h (CLI11): --flag A:B:N (see grid_axis.h).
#pragma once

#include <string>

#include "delay_stability/grid_axis.h"
#include "sim_core/cli.h"

namespace delay_stability {
namespace cli {

// The value of flag --flag as a grid axis; UsageError naming the flag and the rule broken.
inline GridAxis axis(const sim_core::cli::Args& a, const std::string& flag,
                     const AxisRules& rules = {}) {
  const std::string& t = a.get(flag);
  try {
    return parseAxis(t, flag, rules);
  } catch (const sim_core::ParamError& e) {
    throw sim_core::cli::UsageError("flag --" + flag + ": " + e.what());
  }
}

}  // namespace cli
}  // namespace delay_stability
