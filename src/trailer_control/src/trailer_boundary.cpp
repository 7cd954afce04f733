// Car-trailer assembly of the D-subdivision and delay-margin engines. See trailer_boundary.h.
#include "trailer_control/trailer_boundary.h"

#include <cmath>

namespace trailer_control {

namespace {

using trailer_model::feedbackRow;

Eigen::VectorXd pad(const Eigen::VectorXd& k, Eigen::Index n) {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(n);
  r.head(k.size()) = k;
  return r;
}

}  // namespace

delay_stability::AffineLoop trailerAffineLoop(const TrailerStability& model, double P_psi2,
                                              const LoopOptions& o) {
  validate(o);
  validate(TrailerGains{0.0, 0.0, P_psi2});
  const auto& lin = model.linearisation();
  const Eigen::VectorXd k0 = feedbackRow(0.0, 0.0, P_psi2), k1 = feedbackRow(1.0, 0.0, 0.0),
                        k2 = feedbackRow(0.0, 1.0, 0.0);
  delay_stability::AffineLoop L;
  if (o.T_s <= 0.0) {
    delay_stability::RankOneDde s;
    s.A = lin.A;
    s.b = lin.b;
    s.k = k0;
    if (o.T_a > 0.0) s = withInputLag(s, o.T_a);
    if (o.T_f > 0.0) s = withInputLag(s, o.T_f);  // the filter, moved to the input side
    L.A = s.A;
    L.b = s.b;
    L.k0 = s.k;
    L.k1 = pad(k1, s.A.rows());
    L.k2 = pad(k2, s.A.rows());
    L.tau = o.tau;
    return L;
  }
  // Sampled: continuous part [x; filtered Y, psi1, psi2; lag], the gains on the sampled signal.
  const int n = trailer_model::kLinearSize;
  const int nf = o.T_f > 0.0 ? 3 : 0;
  delay_stability::RankOneDde c;
  c.A = Eigen::MatrixXd::Zero(n + nf, n + nf);
  c.A.topLeftCorner(n, n) = lin.A;
  for (int i = 0; i < nf; ++i) {
    c.A(n + i, trailer_model::kLY + i) = 1.0 / o.T_f;
    c.A(n + i, n + i) = -1.0 / o.T_f;
  }
  c.b = Eigen::VectorXd::Zero(n + nf);
  c.b.head(n) = lin.b;
  c.tau = o.tau;
  // Where the measured signals sit in the continuous state.
  auto measured = [&](const Eigen::VectorXd& k) {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(n + nf);
    if (nf == 0) {
      r.head(n) = k;
    } else {
      for (int i = 0; i < 3; ++i) r[n + i] = k[trailer_model::kLY + i];
    }
    return r;
  };
  if (o.T_a > 0.0) {
    c.k = Eigen::VectorXd::Zero(c.A.rows());
    c = withInputLag(c, o.T_a);
  }
  const Eigen::Index nc = c.A.rows();
  c.k = Eigen::VectorXd::Zero(nc);
  const Eigen::MatrixXd F0 = sampledMap(c, o.T_s);
  c.k[0] = 1.0;
  const Eigen::MatrixXd F1 = sampledMap(c, o.T_s);
  L.A = F0;
  L.b = (F1 - F0).col(0);  // F(k) = F0 + beta [k^T 0]
  L.k0 = pad(measured(k0), F0.rows());
  L.k1 = pad(measured(k1), F0.rows());
  L.k2 = pad(measured(k2), F0.rows());
  L.T_s = o.T_s;
  return L;
}

TrailerBoundary trailerBoundary(const TrailerStability& model, double P_psi2, const LoopOptions& o,
                                const delay_stability::GainWindow& w, bool with_regions,
                                const delay_stability::BoundaryOptions& bo) {
  TrailerBoundary r;
  const delay_stability::AffineLoop L = trailerAffineLoop(model, P_psi2, o);
  r.curves = traceBoundary(L, w, bo, &r.stats);
  if (with_regions) {
    r.regions = assembleRegions(r.curves, w, [&](double x, double y) {
      return model.spectrum({x, y, P_psi2}, o, 1).unstable;
    });
  }
  return r;
}

delay_stability::DelayMarginResult trailerDelayMargin(
    const TrailerStability& model, const TrailerGains& g, const LoopOptions& o,
    const delay_stability::DelayMarginOptions& dm) {
  LoopOptions c = o;
  c.tau = 0.0;
  c.T_s = 0.0;
  return delayMargin(model.closedLoop(g, c), dm);
}

}  // namespace trailer_control
