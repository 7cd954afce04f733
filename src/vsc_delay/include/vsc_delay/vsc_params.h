// Vehicle parameters of paper 003 (Tables 1 and 2), read from a ParamMap in one place.
#pragma once

#include "sim_core/param_map.h"
#include "vsc_delay/tyre.h"

namespace vsc_delay {

enum class TyreKind { kLinear, kPac2002 };

// The optional key tyre_model: 'pac2002' (default) or 'linear'. Throws ParamError otherwise.
TyreKind tyreKindFromParams(const sim_core::ParamMap& map);

struct VscParams {
  double m = 0.0;         // mass [kg]
  double I_z = 0.0;       // yaw inertia [kg m^2]
  double a = 0.0;         // CG to front axle [m]
  double b = 0.0;         // CG to rear axle [m]
  double C_f = 0.0;       // linear cornering stiffness, front axle [N/rad]
  double C_r = 0.0;       // linear cornering stiffness, rear axle [N/rad]
  double mu_f = 1.0;      // friction scaling lambda_muy, front [-]
  double mu_r = 1.0;      // friction scaling lambda_muy, rear [-]
  double g = 9.81;        // gravity [m/s^2]
  bool has_tyre = false;  // the `tyre/...` map was given
  Pac2002Coefficients tyre;

  double l() const { return a + b; }                             // wheel base [m]
  double frontLoad() const { return b / l() * m * g; }           // eq. (4) [N]
  double rearLoad() const { return a / l() * m * g; }            // eq. (4) [N]
  double understeerMoment() const { return C_f * a - C_r * b; }  // eq. (10) [N m]

  // Required: m, I_z, a, b, C_f, C_r, mu_f, mu_r; optional g (9.81) and the tyre map (all its
  // keys once one is present). Throws sim_core::ParamError naming key, value, range.
  static VscParams fromParams(const sim_core::ParamMap& map);
};

// Driver inputs, checked: u > 0 (the model of paper 003 is for forward driving), |delta| < 1.
double checkSpeed(double u);     // returns u or throws ParamError("speed")
double checkSteering(double d);  // returns d or throws ParamError("steer")

}  // namespace vsc_delay
