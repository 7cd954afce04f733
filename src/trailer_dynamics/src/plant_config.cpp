#include "trailer_dynamics/plant_config.h"

#include <cmath>

namespace trailer_dynamics {

namespace {
bool flag(const ParamMap& m, const std::string& key, bool fallback) {
  return checkedParam(m, key, Range::closed(0.0, 1.0), fallback ? 1.0 : 0.0) != 0.0;
}
}  // namespace

PlantConfig plantConfigFromMap(const ParamMap& m) {
  PlantConfig c;
  c.use_robot_description = flag(m, "use_robot_description", false);
  if (c.use_robot_description) {
    c.vehicle.C_F = checkedParam(m, "C_F", Range::positive());
    c.vehicle.C_R = checkedParam(m, "C_R", Range::positive());
    c.vehicle.C_T = checkedParam(m, "C_T", Range::positive());
  } else {
    c.vehicle = carTrailerParamsFromMap(m);
  }
  c.sim.V = checkSpeed(checkedParam(m, "V", Range::any(), -1.0), "V");
  c.sim.dt = checkedParam(m, "dt", Range{0.0, 0.1, true, false}, 1e-3);
  c.sim.jackknife_limit = checkedParam(m, "jackknife_limit", Range{0.0, M_PI, true, false}, 1.2);
  c.sim.steering_limit = checkedParam(m, "steering_limit", Range{0.0, M_PI / 2, true, true}, 0.6);
  c.publish_every = checkedInt(m, "publish_every", 1, 1000000, 1);
  c.real_time_factor = checkedParam(m, "real_time_factor", Range::closed(0.0, 1e6), 0.0);
  c.lockstep = flag(m, "lockstep", false);
  c.lockstep_timeout = checkedParam(m, "lockstep_timeout", Range{0.0, 60.0, true, false}, 1.0);
  c.command_timeout = checkedParam(m, "command_timeout", Range{0.0, 1e6, true, false}, 0.5);
  c.duration = checkedParam(m, "duration", Range::nonNegative(), 0.0);
  c.start_paused = flag(m, "start_paused", false);
  const char* keys[] = {"initial/Y",      "initial/psi1",   "initial/psi2",
                        "initial/sigma1", "initial/sigma2", "initial/sigma3"};
  const int index[] = {kY, kPsi1, kPsi2, kSigma1, kSigma2, kSigma3};
  for (int i = 0; i < 6; ++i) c.initial[index[i]] = checkedParam(m, keys[i], Range::any(), 0.0);
  c.initial[kX] = checkedParam(m, "initial/X", Range::any(), 0.0);
  if (std::abs(c.initial[kPsi2]) >= c.sim.jackknife_limit) {
    throw ParamError("initial/psi2",
                     "parameter 'initial/psi2' must be inside the jackknife limit " +
                         Range::open(-c.sim.jackknife_limit, c.sim.jackknife_limit).describe());
  }
  return c;
}

}  // namespace trailer_dynamics
