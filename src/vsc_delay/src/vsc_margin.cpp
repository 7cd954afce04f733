// VSC assembly of the delay-margin engine. See include/vsc_delay/vsc_margin.h.
#include "vsc_delay/vsc_margin.h"

namespace vsc_delay {

delay_stability::AffineLoop vscAffineLoop(const PlantMatrix& M) {
  const delay_stability::RankOneDde s = rankOne(M, 0.0, 0.0, 0.0);
  delay_stability::AffineLoop L;
  L.A = s.A;
  L.b = s.b;
  L.k0 = s.k;
  L.k1 = rankOne(M, 1.0, 0.0, 0.0).k;
  L.k2 = rankOne(M, 0.0, 1.0, 0.0).k;
  return L;
}

delay_stability::DelayMarginResult vscDelayMargin(const PlantMatrix& M, double kv, double kr,
                                                  const delay_stability::DelayMarginOptions& opt) {
  return delay_stability::delayMargin(rankOne(M, kv, kr, 0.0), opt);
}

}  // namespace vsc_delay
