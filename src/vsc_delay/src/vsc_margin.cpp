// VSC assembly of the delay-margin engine. See include/vsc_delay/vsc_margin.h.
#include "vsc_delay/vsc_margin.h"

namespace vsc_delay {

trailer_control::AffineLoop vscAffineLoop(const PlantMatrix& M) {
  const trailer_control::RankOneDde s = rankOne(M, 0.0, 0.0, 0.0);
  trailer_control::AffineLoop L;
  L.A = s.A;
  L.b = s.b;
  L.k0 = s.k;
  L.k1 = rankOne(M, 1.0, 0.0, 0.0).k;
  L.k2 = rankOne(M, 0.0, 1.0, 0.0).k;
  return L;
}

trailer_control::DelayMarginResult vscDelayMargin(const PlantMatrix& M, double kv, double kr,
                                                  const trailer_control::DelayMarginOptions& opt) {
  return trailer_control::delayMargin(rankOne(M, kv, kr, 0.0), opt);
}

}  // namespace vsc_delay
