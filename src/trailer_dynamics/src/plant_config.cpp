#include "trailer_dynamics/plant_config.h"

#include <cmath>

namespace trailer_dynamics {

using namespace trailer_model;  // the model's names (CarTrailerParams, State, kPsi2, ...)

namespace {
bool flag(const sim_core::ParamMap& m, const std::string& key, bool fallback) {
  return sim_core::checkedParam(m, key, sim_core::Range::closed(0.0, 1.0), fallback ? 1.0 : 0.0) !=
         0.0;
}
}  // namespace

PlantConfig plantConfigFromMap(const sim_core::ParamMap& m) {
  PlantConfig c;
  c.use_robot_description = flag(m, "use_robot_description", false);
  if (c.use_robot_description) {
    // The geometry and inertia come from the URDF: the vehicle file's other keys are known.
    for (const char* const* k = carTrailerParamKeys(); *k != nullptr; ++k) m.declare(*k);
    c.vehicle.C_F = sim_core::checkedParam(m, "C_F", sim_core::Range::positive());
    c.vehicle.C_R = sim_core::checkedParam(m, "C_R", sim_core::Range::positive());
    c.vehicle.C_T = sim_core::checkedParam(m, "C_T", sim_core::Range::positive());
  } else {
    c.vehicle = carTrailerParamsFromMap(m);
  }
  c.sim.V = checkSpeed(sim_core::checkedParam(m, "V", sim_core::Range::any(), -1.0), "V");
  c.sim.dt = sim_core::checkedParam(m, "dt", sim_core::Range{0.0, 0.1, true, false}, 1e-3);
  c.sim.jackknife_limit =
      sim_core::checkedParam(m, "jackknife_limit", sim_core::Range{0.0, M_PI, true, false}, 1.2);
  c.sim.steering_limit =
      sim_core::checkedParam(m, "steering_limit", sim_core::Range{0.0, M_PI / 2, true, true}, 0.6);
  c.publish_every = sim_core::checkedInt(m, "publish_every", 1, 1000000, 1);
  c.real_time_factor =
      sim_core::checkedParam(m, "real_time_factor", sim_core::Range::closed(0.0, 1e6), 0.0);
  c.lockstep = flag(m, "lockstep", false);
  c.lockstep_timeout =
      sim_core::checkedParam(m, "lockstep_timeout", sim_core::Range{0.0, 60.0, true, false}, 1.0);
  c.command_timeout =
      sim_core::checkedParam(m, "command_timeout", sim_core::Range{0.0, 1e6, true, false}, 0.5);
  c.duration = sim_core::checkedParam(m, "duration", sim_core::Range::nonNegative(), 0.0);
  c.start_paused = flag(m, "start_paused", false);
  const char* keys[] = {"initial/Y",      "initial/psi1",   "initial/psi2",
                        "initial/sigma1", "initial/sigma2", "initial/sigma3"};
  const int index[] = {kY, kPsi1, kPsi2, kSigma1, kSigma2, kSigma3};
  for (int i = 0; i < 6; ++i)
    c.initial[index[i]] = sim_core::checkedParam(m, keys[i], sim_core::Range::any(), 0.0);
  c.initial[kX] = sim_core::checkedParam(m, "initial/X", sim_core::Range::any(), 0.0);
  if (std::abs(c.initial[kPsi2]) >= c.sim.jackknife_limit) {
    throw sim_core::ParamError(
        "initial/psi2",
        "parameter 'initial/psi2' must be inside the jackknife limit " +
            sim_core::Range::open(-c.sim.jackknife_limit, c.sim.jackknife_limit).describe());
  }
  sim_core::rejectUnknownKeys(m);
  return c;
}

}  // namespace trailer_dynamics
