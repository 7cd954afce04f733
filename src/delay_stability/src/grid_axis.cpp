#include "delay_stability/grid_axis.h"

#include <cmath>
#include <sstream>

#include "sim_core/param_map.h"

namespace delay_stability {

using sim_core::ParamError;

GridAxis parseAxis(const std::string& text, const std::string& key) {
  GridAxis a;
  std::istringstream in(text);
  char c1 = 0, c2 = 0;
  std::string rest;
  double n = 0;
  if (!(in >> a.lo >> c1 >> a.hi >> c2 >> n) || c1 != ':' || c2 != ':' || (in >> rest)) {
    throw ParamError(
        key, "'" + key + "' = '" + text + "' is not an axis: expected A:B:N, e.g. -3:0.5:200");
  }
  if (!std::isfinite(a.lo) || !std::isfinite(a.hi) || n != std::floor(n) || n < 1 || n > 10000) {
    throw ParamError(key, "'" + key + "' = '" + text +
                              "': A and B must be finite and N a whole number in [1, 10000]");
  }
  a.n = static_cast<int>(n);
  return a;
}

}  // namespace delay_stability
