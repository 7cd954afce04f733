#include "trailer_model/car_trailer_simulator.h"

#include <algorithm>
#include <cmath>

#include "sim_core/rk4.h"

namespace trailer_model {

void SimulatorSettings::validate() const {
  checkSpeed(V, "V");
  sim_core::checkValue("dt", dt, sim_core::Range{0.0, 1.0, true, false});
  sim_core::checkValue("jackknife_limit", jackknife_limit,
                       sim_core::Range{0.0, 3.14159265358979, true, false});
  sim_core::checkValue("steering_limit", steering_limit,
                       sim_core::Range{0.0, 1.5707963267949, true, true});
}

CarTrailerSimulator::CarTrailerSimulator(const CarTrailerParams& p, const SimulatorSettings& s)
    : model_(p), s_(s) {
  s_.validate();
}

void CarTrailerSimulator::reset(const State& x0, double t0) {
  x_ = x0;
  t_ = t_base_ = t0;
  steps_ = steps_base_ = 0;
  jackknifed_ = isJackknifed(x_, s_.jackknife_limit);
}

bool CarTrailerSimulator::step(double delta) {
  delta_ = std::clamp(delta, -s_.steering_limit, s_.steering_limit);
  const double V = s_.V, d = delta_, cd = std::cos(delta_);  // delta is held over the step
  const auto f = [this, V, d, cd](double, const State& x) {
    return model_.derivative(x, d, cd, V);
  };
  x_ = sim_core::rk4Step(f, t_, x_, s_.dt);
  ++steps_;
  t_ = t_base_ + static_cast<double>(steps_ - steps_base_) * s_.dt;
  if (!jackknifed_ && isJackknifed(x_, s_.jackknife_limit)) {
    jackknifed_ = true;
    return true;
  }
  return false;
}

void CarTrailerSimulator::setSettings(const SimulatorSettings& s) {
  s.validate();
  t_base_ = t_;
  steps_base_ = steps_;
  s_ = s;
}

void CarTrailerSimulator::setParams(const CarTrailerParams& p) { model_ = CarTrailerModel(p); }

}  // namespace trailer_model
