#include "rig_driver/state_estimator.h"

#include <algorithm>
#include <cmath>

namespace rig_driver {

void StateEstimator::reset() {
  started_ = false;
  dY_ = dpsi1_ = dpsi2_ = 0.0;
  e_ = Estimate{};
}

const StateEstimator::Estimate& StateEstimator::update(double t, double Y, double psi1, double psi2,
                                                       double V) {
  if (!started_) {
    started_ = true;
    t_ = t;
    Y_ = Y;
    psi1_ = psi1;
    psi2_ = psi2;
    return e_;
  }
  const double dt = t - t_;
  if (!(dt > 0.0)) return e_;
  const double a = tau_ > 0.0 ? 1.0 - std::exp(-dt / tau_) : 1.0;
  // Angles arrive wrapped to (-pi, pi]: difference on the circle.
  const auto angleDiff = [](double x, double y) { return std::remainder(x - y, 2.0 * M_PI); };
  dY_ += a * ((Y - Y_) / dt - dY_);
  dpsi1_ += a * (angleDiff(psi1, psi1_) / dt - dpsi1_);
  dpsi2_ += a * (angleDiff(psi2, psi2_) / dt - dpsi2_);
  // Eq. (1): Y' = V sin psi1 + sigma1 cos psi1, X' = V cos psi1 - sigma1 sin psi1.
  const double c = std::cos(psi1), s = std::sin(psi1);
  e_.sigma1 = std::abs(c) > 1e-3 ? (dY_ - V * s) / c : 0.0;
  e_.sigma2 = dpsi1_;
  e_.sigma3 = dpsi1_ + dpsi2_;  // psi2' = sigma3 - sigma2
  e_.X += (V * c - e_.sigma1 * s) * dt;
  t_ = t;
  Y_ = Y;
  psi1_ = psi1;
  psi2_ = psi2;
  return e_;
}

double ClockMapper::update(double t_recv, double t_ctrl) {
  const double sample = t_recv - t_ctrl;
  // First sample, or the controller's clock jumped (restart): take the sample as it is.
  if (!started_ || std::abs(sample - offset_) > 1.0) {
    started_ = true;
    offset_ = sample;
  } else {
    offset_ += creep_ * std::max(0.0, t_recv - last_recv_);
    offset_ = std::min(offset_, sample);
  }
  last_recv_ = t_recv;
  return t_ctrl + offset_;
}

}  // namespace rig_driver
