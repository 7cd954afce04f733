// Parameters of the controller node, filled from its private namespace (a ParamMap) in one
// place. No ROS here: the node converts its parameter server into a ParamMap first.
//
// keys (all optional; defaults below):
//   P_Y, P_psi1, P_psi2, tau, T_f, T_s, steering_limit, steering_rate_limit, enable,
//   interpolation ("linear" | "zoh")            -> ControlSettings (dynamic_reconfigure)
//   tau_max            1.0    delay buffer size [s], the largest tau accepted
//   min_state_period   1e-4   shortest expected spacing of state messages [s] (buffer size)
//   mode               "event": one command per state message (lockstep); "timer": at control_rate
//   control_rate       100    [Hz], timer mode
//   state_timeout      0.5    no fresh state for this long [s] -> zero steering, reported
//   reference/...      see referenceFromMap (times relative to the first state received)
//   V                  signed speed [m/s]; only to convert reference/length into a duration
#pragma once

#include <string>

#include "sim_core/param_map.h"
#include "trailer_control/control_law.h"

namespace trailer_control {

struct ControllerParams {
  ControlSettings settings;
  ReferencePath reference;
  double tau_max = 1.0;            // [s]
  double min_state_period = 1e-4;  // [s]
  enum class Mode { kEvent, kTimer };
  Mode mode = Mode::kEvent;
  double control_rate = 100.0;  // [Hz]
  double state_timeout = 0.5;   // [s]
};

// Throws sim_core::ParamError naming the key, the value and what is allowed, or a key of the map
// that the controller does not know (keys declared on the map beforehand count as known).
ControllerParams controllerParamsFromMap(const sim_core::ParamMap& map);

}  // namespace trailer_control
