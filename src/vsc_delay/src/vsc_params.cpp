#include "vsc_delay/vsc_params.h"

#include <cmath>
#include <sstream>

namespace vsc_delay {

using sim_core::checkedParam;
using sim_core::ParamError;
using sim_core::ParamMap;
using sim_core::Range;

TyreKind tyreKindFromParams(const ParamMap& map) {
  return sim_core::checkedChoice(map, "tyre_model", {"pac2002", "linear"}, "pac2002") == "linear"
             ? TyreKind::kLinear
             : TyreKind::kPac2002;
}

VscParams VscParams::fromParams(const ParamMap& map) {
  VscParams p;
  p.m = checkedParam(map, "m", Range::positive());
  p.I_z = checkedParam(map, "I_z", Range::positive());
  p.a = checkedParam(map, "a", Range::positive());
  p.b = checkedParam(map, "b", Range::positive());
  p.C_f = checkedParam(map, "C_f", Range::positive());
  p.C_r = checkedParam(map, "C_r", Range::positive());
  p.mu_f = checkedParam(map, "mu_f", Range{0.0, 2.0, true, false});
  p.mu_r = checkedParam(map, "mu_r", Range{0.0, 2.0, true, false});
  p.g = checkedParam(map, "g", Range::positive(), 9.81);
  bool any_tyre = false;
  for (const auto& kv : map.numbers) any_tyre = any_tyre || kv.first.rfind("tyre/", 0) == 0;
  for (const auto& kv : map.text) any_tyre = any_tyre || kv.first.rfind("tyre/", 0) == 0;
  if (any_tyre) {
    p.tyre = Pac2002Coefficients::fromParams(map, "tyre/");
    p.has_tyre = true;
  }
  return p;
}

namespace {
std::string str(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}
}  // namespace

double checkSpeed(double u) {
  if (!std::isfinite(u) || !(u > 0.0) || u > 100.0) {
    throw ParamError("speed", "speed u = " + str(u) +
                                  " m/s is not allowed; allowed: (0, 100] (forward driving)");
  }
  return u;
}

double checkSteering(double d) {
  if (!std::isfinite(d) || std::abs(d) >= 1.0) {
    throw ParamError("steer",
                     "steering delta = " + str(d) + " rad is not allowed; allowed: (-1, 1)");
  }
  return d;
}

}  // namespace vsc_delay
