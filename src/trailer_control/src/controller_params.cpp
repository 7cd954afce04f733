#include "trailer_control/controller_params.h"

#include <limits>

namespace trailer_control {

using sim_core::checkedChoice;
using sim_core::checkedParam;
using sim_core::ParamError;
using sim_core::Range;

ControllerParams controllerParamsFromMap(const sim_core::ParamMap& map) {
  ControllerParams p;
  p.tau_max = checkedParam(map, "tau_max", Range::closed(0.0, 10.0), p.tau_max);
  p.min_state_period =
      checkedParam(map, "min_state_period", Range::closed(1e-6, 1.0), p.min_state_period);
  if (p.tau_max / p.min_state_period > 1e7) {
    throw ParamError("min_state_period", "parameters 'tau_max' / 'min_state_period' = " +
                                             std::to_string(p.tau_max / p.min_state_period) +
                                             " samples of delay history; allowed: at most 1e7");
  }
  p.settings = controlSettingsFromMap(map, p.tau_max);
  p.mode = checkedChoice(map, "mode", {"event", "timer"},
                         p.mode == ControllerParams::Mode::kEvent ? "event" : "timer") == "event"
               ? ControllerParams::Mode::kEvent
               : ControllerParams::Mode::kTimer;
  p.control_rate = checkedParam(map, "control_rate", {0.0, 1e5, true, false}, p.control_rate);
  p.state_timeout = checkedParam(map, "state_timeout", {0.0, 60.0, true, false}, p.state_timeout);
  const double V = map.has("V") ? checkedParam(map, "V", Range::any())
                                : std::numeric_limits<double>::quiet_NaN();
  p.reference = referenceFromMap(map, V);
  sim_core::rejectUnknownKeys(map);
  return p;
}

}  // namespace trailer_control
