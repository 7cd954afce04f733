// Configuration of the plant node, loaded and validated in one place (no ROS here: the node reads
// its private namespace into a ParamMap and calls plantConfigFromMap).
#pragma once

#include "sim_core/param_map.h"
#include "trailer_model/car_trailer_model.h"
#include "trailer_model/car_trailer_simulator.h"

namespace trailer_dynamics {

struct PlantConfig {
  trailer_model::CarTrailerParams vehicle;  // geometry, inertia, tyres (keys of doc/interfaces.md)
  trailer_model::SimulatorSettings
      sim;                        // V [m/s], dt [s], jackknife_limit [rad], steering_limit [rad]
  int publish_every = 1;          // publish outputs every N steps [-]
  double real_time_factor = 0.0;  // 0: as fast as possible (sim time only) [-]
  bool lockstep = false;          // wait for the command computed from each published state
  double lockstep_timeout = 1.0;  // wall time to wait in lockstep [s]
  double command_timeout = 0.5;   // sim time without a fresh command -> zero steering [s]
  double duration = 0.0;          // stop at this sim time, 0 = forever [s]
  bool start_paused = false;
  bool use_robot_description = false;  // geometry/inertia from the URDF
  trailer_model::State initial =
      trailer_model::State::Zero();  // initial state (X, Y, psi1, psi2, sigma1..3)
};

// Reads every key (vehicle keys required unless use_robot_description, where the caller fills
// the geometry from the URDF afterwards; the rest optional with the defaults above).
// Throws ParamError naming key, value and allowed range, or an unknown key of the map (keys
// declared on the map beforehand, e.g. dynamic_reconfigure's, are known).
PlantConfig plantConfigFromMap(const sim_core::ParamMap& map);

}  // namespace trailer_dynamics
