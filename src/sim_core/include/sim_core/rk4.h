// Classical fixed-step Runge-Kutta 4 step, shared by every simulator of the suite.
#pragma once

namespace sim_core {

// One RK4 step of x' = f(t, x) from (t, x) over dt [s]. F: Vec(double t, const Vec& x).
template <class Vec, class F>
Vec rk4Step(const F& f, double t, const Vec& x, double dt) {
  const Vec k1 = f(t, x);
  const Vec k2 = f(t + 0.5 * dt, Vec(x + (0.5 * dt) * k1));
  const Vec k3 = f(t + 0.5 * dt, Vec(x + (0.5 * dt) * k2));
  const Vec k4 = f(t + dt, Vec(x + dt * k3));
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace sim_core
