// The car-trailer closed loop without ROS, built from the very objects the nodes use: the plant's
// CarTrailerSimulator (trailer_model) and the controller's ControlLaw (filter, time-true delay
// buffer, sample-and-hold, limits, reference path), stepped in exactly the order of the lockstep
// ROS loop (trailer_dynamics SimLoop + PlantNode, trailer_control ControllerNode, event mode):
//
//   for k = 0, 1, ...:  t_k = stamp(k dt)   (ros::Time(double) -> toSec(), see rosStampSeconds)
//     1. t_k >= duration - 1e-12: the final state is published, the run ends (no step);
//     2. k % publish_every == 0: the plant publishes the state at t_k (delta = the steering
//        applied over the previous step); the controller drops a state with a non-finite Y,
//        psi1 or psi2 (no command), else adds the measurement at controller time t_k - t_0 and
//        computes the command; the plant takes the command (steering_angle, if finite) and
//        notes its arrival time t_k;
//     3. the plant steps from t_k by dt with its newest command, or with 0 when no command has
//        arrived for more than command_timeout (or none at all yet);
//
// which is what the nodes do when every command arrives before the lockstep timeout (the plant
// waits for the command computed from each published state). Nothing here reads a clock.
#pragma once

#include <functional>
#include <string>

#include "sim_core/param_map.h"
#include "trailer_control/control_law.h"
#include "trailer_control/controller_params.h"
#include "trailer_dynamics/plant_config.h"
#include "trailer_model/car_trailer_simulator.h"

namespace trailer_control {

// t [s] as the nodes see it: ros::Time(t) rounds to whole nanoseconds (floor of the seconds,
// round of the rest) and toSec() gives sec + 1e-9 nsec back. t >= 0.
double rosStampSeconds(double t);

struct ClosedLoopConfig {
  trailer_dynamics::PlantConfig plant;  // vehicle, V, dt, limits, publish_every,
                                        // command_timeout, duration, initial state
  ControllerParams controller;          // settings, reference, tau_max, min_state_period
};

// The two parameter maps a launch of sim.launch gives the nodes: the plant's private namespace
// (scenario block trailer_plant, then the vehicle file over it, then the launch's parameters)
// and the controller's (scenario block trailer_controller, then mode = event and overrides).
struct LoopParamMaps {
  sim_core::ParamMap plant, controller;
};

// Reads a vehicle file and an optional scenario file (empty path: none) into the two maps the
// way car_trailer_sim.launch loads them (dt = 0.001 and publish_every = 1 as the launch's
// defaults, lockstep on). Throws ParamError (key "file") when a file cannot be read, or naming
// a scenario key outside the trailer_plant and trailer_controller blocks.
LoopParamMaps loopParamMaps(const std::string& vehicle_file, const std::string& scenario_file);

// Validates both maps exactly as the nodes do (plantConfigFromMap, controllerParamsFromMap,
// unknown keys included) and checks that the controller is in event mode. Throws ParamError
// naming the key.
ClosedLoopConfig closedLoopConfig(const LoopParamMaps& maps);

// One recorded state: what the plant publishes on `state` at t_k.
struct LoopSample {
  double t = 0.0;  // stamp [s]
  trailer_model::State x;
  double delta = 0.0;  // steering applied over the previous step [rad]
  bool jackknifed = false;
};

class ClosedLoop {
 public:
  // Throws ParamError on a bad configuration (the nodes would refuse to start).
  explicit ClosedLoop(const ClosedLoopConfig& c);

  // Back to the initial state at t = 0; the controller forgets everything.
  void reset();

  // True once t_k reached the duration (step 1 above); duration 0 never finishes.
  bool finished() const;
  // Steps 2 and 3 for the current k, then k + 1. Returns true when this step raised the
  // simulator's jackknife event.
  bool advance();

  // The state the plant publishes at the current t_k.
  LoopSample sample() const;
  double time() const { return t_; }  // t_k [s]
  long index() const { return k_; }
  const trailer_model::State& state() const { return sim_.state(); }
  const ControlOutput& lastOutput() const { return out_; }
  double command() const { return command_; }  // newest command taken by the plant [rad]
  long droppedStates() const { return dropped_; }
  const ClosedLoopConfig& config() const { return cfg_; }
  const ControlLaw& law() const { return law_; }

 private:
  ClosedLoopConfig cfg_;
  trailer_model::CarTrailerSimulator sim_;
  ControlLaw law_;
  ControlOutput out_;
  long k_ = 0;
  double t_ = 0.0;
  double command_ = 0.0;
  double command_time_ = -1e300;  // as the plant: no command yet
  long dropped_ = 0;
};

// Runs from reset() to the duration, calling `record` with every published state (also the
// final one). For traces and the lockstep comparison; the batch uses runMetrics.
void runTrace(ClosedLoop& loop, const std::function<void(const LoopSample&)>& record);

}  // namespace trailer_control
