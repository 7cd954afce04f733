// Parameters of the single-track car-trailer model, paper 000 Tables 1 and 2.
#pragma once

#include <string>

#include "sim_core/param_map.h"

namespace trailer_model {

struct CarTrailerParams {
  double m1 = 1300.0;   // mass of the car [kg]
  double m2 = 400.0;    // mass of the trailer [kg]
  double J1 = 1500.0;   // yaw inertia of the car about C1 [kg m^2]
  double J2 = 160.0;    // yaw inertia of the trailer about C2 [kg m^2]
  double e_f = 1.4;     // C1 to front axle [m]
  double e_r = 1.6;     // C1 to rear axle [m]
  double b = 1.8;       // C1 to hitch point I [m]
  double l_c = 0.7;     // hitch I to trailer centre of gravity C2 [m]
  double l_2 = 1.3;     // C2 to trailer axle T [m]
  double C_F = 20000.;  // cornering stiffness of the front axle [N/rad]
  double C_R = 20000.;  // cornering stiffness of the rear axle [N/rad]
  double C_T = 20000.;  // cornering stiffness of the trailer axle [N/rad]

  // Table 1 (full scale) and Table 2 (1:10 rig) of paper 000.
  static CarTrailerParams table1();
  static CarTrailerParams table2();
};

// The keys of CarTrailerParams, in the order of doc/interfaces.md.
const char* const* carTrailerParamKeys();  // null-terminated list

// Reads and validates every key (all must be present, finite and positive). Throws ParamError.
CarTrailerParams carTrailerParamsFromMap(const sim_core::ParamMap& map);

// Validates a filled struct (all positive and finite). Throws ParamError naming the key.
void validate(const CarTrailerParams& p);

// The struct as a ParamMap (the inverse of carTrailerParamsFromMap).
sim_core::ParamMap toParamMap(const CarTrailerParams& p);

// The longitudinal speed must be finite and non-zero: the model is singular at V = 0.
// Throws ParamError for key `key`.
double checkSpeed(double V, const std::string& key = "V");

}  // namespace trailer_model
