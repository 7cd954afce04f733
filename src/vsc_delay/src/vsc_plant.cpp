#include "vsc_delay/vsc_plant.h"

#include <cmath>

#include "sim_core/rk4.h"

namespace vsc_delay {

using sim_core::checkedParam;
using sim_core::Range;

PlantSettings PlantSettings::fromParams(const sim_core::ParamMap& m) {
  PlantSettings s;
  s.tyre = tyreKindFromParams(m);
  s.u = checkedParam(m, "u", Range{0.0, 100.0, true, false}, s.u);
  s.delta = checkedParam(m, "delta", Range::open(-1.0, 1.0), s.delta);
  s.dt = checkedParam(m, "dt", Range::closed(1e-5, 0.05), s.dt);
  s.publish_every = sim_core::checkedInt(m, "publish_every", 1, 10000, 1);
  s.real_time_factor = checkedParam(m, "real_time_factor", Range::closed(0.0, 1000.0), 0.0);
  s.lockstep = checkedParam(m, "lockstep", Range::closed(0, 1), 0.0) != 0.0;
  s.lockstep_timeout = checkedParam(m, "lockstep_timeout", Range::positive(), 1.0);
  s.command_timeout = checkedParam(m, "command_timeout", Range::positive(), 0.5);
  s.yaw_moment_limit = checkedParam(m, "yaw_moment_limit", Range::positive(), 1e5);
  s.duration = checkedParam(m, "duration", Range::nonNegative(), 0.0);
  s.start_at_equilibrium = checkedParam(m, "start_at_equilibrium", Range::closed(0, 1), 1.0) != 0.0;
  s.initial_v = checkedParam(m, "initial/v", Range::closed(-100, 100), 0.0);
  s.initial_r = checkedParam(m, "initial/r", Range::closed(-10, 10), 0.0);
  s.perturb_time = checkedParam(m, "perturb/time", Range::any(), -1.0);
  s.perturb_dv = checkedParam(m, "perturb/dv", Range::closed(-50, 50), 0.0);
  s.perturb_dr = checkedParam(m, "perturb/dr", Range::closed(-5, 5), 0.0);
  s.start_paused = checkedParam(m, "start_paused", Range::closed(0, 1), 0.0) != 0.0;
  return s;
}

VscPlant::VscPlant(const VscParams& p, TyreKind kind) : model_(p, kind) {}

void VscPlant::reset(const Eigen::Vector2d& x, double t) {
  x_ = x;
  t_ = t;
  X_ = Y_ = psi_ = 0.0;
}

void VscPlant::step(double dt, double delta, double u, double Mz) {
  // state [v, r, X, Y, psi]; the pose follows the body velocities
  using V5 = Eigen::Matrix<double, 5, 1>;
  V5 s;
  s << x_[0], x_[1], X_, Y_, psi_;
  auto f = [&](double, const V5& y) {
    const Eigen::Vector2d d = model_.rhs(y.head<2>(), delta, u, Mz);
    V5 o;
    const double c = std::cos(y[4]), sn = std::sin(y[4]);
    o << d[0], d[1], u * c - y[0] * sn, u * sn + y[0] * c, y[1];
    return o;
  };
  s = sim_core::rk4Step(f, t_, s, dt);
  x_ = s.head<2>();
  X_ = s[2];
  Y_ = s[3];
  psi_ = std::remainder(s[4], 2.0 * M_PI);
  t_ += dt;
}

double VscPlant::lateralAcceleration(double delta, double u, double Mz) const {
  return model_.lateralAcceleration(x_, delta, u, Mz);
}

Equilibrium desiredEquilibrium(const BicycleModel& model, double delta, double u) {
  return principalEquilibrium(EquilibriumFinder(model, delta, u, 200).find());
}

}  // namespace vsc_delay
