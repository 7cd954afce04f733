#include "trailer_model/car_trailer_params.h"

#include <cmath>
#include <sstream>

namespace trailer_model {

namespace {
const char* const kKeys[] = {"m1",  "m2",  "J1",  "J2",  "e_f", "e_r",  "b",
                             "l_c", "l_2", "C_F", "C_R", "C_T", nullptr};

// Pointer to member for each key, same order as kKeys.
double CarTrailerParams::*const kMembers[] = {
    &CarTrailerParams::m1,  &CarTrailerParams::m2,  &CarTrailerParams::J1,  &CarTrailerParams::J2,
    &CarTrailerParams::e_f, &CarTrailerParams::e_r, &CarTrailerParams::b,   &CarTrailerParams::l_c,
    &CarTrailerParams::l_2, &CarTrailerParams::C_F, &CarTrailerParams::C_R, &CarTrailerParams::C_T};
}  // namespace

CarTrailerParams CarTrailerParams::table1() { return CarTrailerParams{}; }

CarTrailerParams CarTrailerParams::table2() {
  CarTrailerParams p;
  p.m1 = 0.92;
  p.m2 = 0.4;
  p.J1 = 0.009;
  p.J2 = 0.0013;
  p.e_f = 0.1;
  p.e_r = 0.14;
  p.b = 0.19;
  p.l_c = 0.2;
  p.l_2 = 0.02;
  p.C_F = p.C_R = p.C_T = 50.0;
  return p;
}

const char* const* carTrailerParamKeys() { return kKeys; }

CarTrailerParams carTrailerParamsFromMap(const sim_core::ParamMap& map) {
  CarTrailerParams p;
  for (int i = 0; kKeys[i] != nullptr; ++i) {
    p.*kMembers[i] = sim_core::checkedParam(map, kKeys[i], sim_core::Range::positive());
  }
  return p;
}

void validate(const CarTrailerParams& p) {
  for (int i = 0; kKeys[i] != nullptr; ++i)
    sim_core::checkValue(kKeys[i], p.*kMembers[i], sim_core::Range::positive());
}

sim_core::ParamMap toParamMap(const CarTrailerParams& p) {
  sim_core::ParamMap m;
  for (int i = 0; kKeys[i] != nullptr; ++i) m.numbers[kKeys[i]] = p.*kMembers[i];
  return m;
}

double checkSpeed(double V, const std::string& key) {
  if (!std::isfinite(V) || V == 0.0) {
    std::ostringstream s;
    s << "parameter '" << key << "' = " << V
      << " is not allowed: the speed must be finite and non-zero (the single-track model is "
         "singular at V = 0); allowed: (-inf, 0) or (0, inf), V < 0 is reversing";
    throw sim_core::ParamError(key, s.str());
  }
  return V;
}

}  // namespace trailer_model
