// Fixed-step simulation of the car-trailer model with jackknife detection. Time is passed in
// (reset) and advanced by the caller's steps; nothing here reads a clock.
#pragma once

#include "trailer_model/car_trailer_model.h"

namespace trailer_model {

struct SimulatorSettings {
  double V = -1.0;               // signed longitudinal speed [m/s], V < 0 reversing
  double dt = 1e-3;              // integration step [s]
  double jackknife_limit = 1.2;  // |psi2| beyond this is a jackknife event [rad]
  double steering_limit = 0.6;   // |delta| is clamped to this [rad]

  // Throws ParamError naming the field (V non-zero, dt in (0, 1], limits positive).
  void validate() const;
};

class CarTrailerSimulator {
 public:
  CarTrailerSimulator(const CarTrailerParams& p, const SimulatorSettings& s);

  // Sets the state and the time [s]; clears the jackknife event.
  void reset(const State& x0, double t0);

  // Advances one step of settings().dt with steering angle delta [rad] held over the step
  // (clamped to the steering limit). Returns true when this step raised the jackknife event.
  bool step(double delta);

  const State& state() const { return x_; }
  double time() const { return t_; }
  long steps() const { return steps_; }
  double appliedSteering() const { return delta_; }  // after clamping [rad]
  bool jackknifed() const { return jackknifed_; }
  const SimulatorSettings& settings() const { return s_; }
  const CarTrailerModel& model() const { return model_; }

  // Changes take effect from the next step (the caller applies them at a step boundary).
  void setSettings(const SimulatorSettings& s);
  void setParams(const CarTrailerParams& p);

 private:
  CarTrailerModel model_;
  SimulatorSettings s_;
  State x_ = State::Zero();
  double t_ = 0.0;
  double t_base_ = 0.0;  // time of the last reset or step-size change [s]
  long steps_ = 0;
  long steps_base_ = 0;  // steps_ at t_base_ (t = t_base + (steps - steps_base) dt, no drift)
  double delta_ = 0.0;
  bool jackknifed_ = false;
};

// True when |psi2| exceeds the limit [rad].
inline bool isJackknifed(const State& x, double limit) {
  return x[kPsi2] > limit || x[kPsi2] < -limit;
}

}  // namespace trailer_model
