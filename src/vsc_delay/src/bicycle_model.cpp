#include "vsc_delay/bicycle_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsc_delay {

namespace {
Pac2002Coefficients tyreOrDefault(const VscParams& p) {
  if (p.has_tyre) return p.tyre;
  // Placeholder that is never evaluated for the linear model (keeps the members constructible).
  Pac2002Coefficients c;
  c.p_Cy1 = 1.3;
  c.p_Dy1 = 1.0;
  c.p_Ky1 = -20.0;
  c.p_Ky2 = 3.0;
  c.F_z0 = 4000.0;
  return c;
}
}  // namespace

BicycleModel::BicycleModel(const VscParams& p, TyreKind kind)
    : p_(p),
      kind_(kind),
      lin_f_{p.C_f},
      lin_r_{p.C_r},
      pac_f_(tyreOrDefault(p), p.frontLoad(), p.mu_f),
      pac_r_(tyreOrDefault(p), p.rearLoad(), p.mu_r) {
  if (kind == TyreKind::kPac2002 && !p.has_tyre) {
    throw sim_core::ParamError(
        "tyre", "the PAC2002 model needs the 'tyre' map (p_Cy1 ... gamma) in the parameter file");
  }
}

double BicycleModel::frontForce(double al) const {
  return kind_ == TyreKind::kLinear ? lin_f_.force(al) : pac_f_.force(al);
}
double BicycleModel::rearForce(double al) const {
  return kind_ == TyreKind::kLinear ? lin_r_.force(al) : pac_r_.force(al);
}
double BicycleModel::frontSlope(double al) const {
  return kind_ == TyreKind::kLinear ? lin_f_.slope(al) : pac_f_.slope(al);
}
double BicycleModel::rearSlope(double al) const {
  return kind_ == TyreKind::kLinear ? lin_r_.slope(al) : pac_r_.slope(al);
}
double BicycleModel::frontPeak() const {
  return kind_ == TyreKind::kLinear ? lin_f_.C * M_PI / 2 : pac_f_.Dy();
}
double BicycleModel::rearPeak() const {
  return kind_ == TyreKind::kLinear ? lin_r_.C * M_PI / 2 : pac_r_.Dy();
}

AxleForces BicycleModel::forces(double v, double r, double delta, double u) const {
  AxleForces f;
  f.alpha_f = delta - std::atan((v + p_.a * r) / u);  // (2)
  f.alpha_r = -std::atan((v - p_.b * r) / u);         // (2)
  f.F_f = frontForce(f.alpha_f);
  f.F_r = rearForce(f.alpha_r);
  return f;
}

Eigen::Vector2d BicycleModel::rhs(const Eigen::Vector2d& x, double delta, double u,
                                  double Mz) const {
  const AxleForces f = forces(x[0], x[1], delta, u);
  const double c = std::cos(delta);
  return {(f.F_f * c + f.F_r) / p_.m - u * x[1],             // (1)
          (p_.a * f.F_f * c - p_.b * f.F_r + Mz) / p_.I_z};  // (1), (36)
}

Eigen::Matrix2d BicycleModel::jacobian(const Eigen::Vector2d& x, double delta, double u) const {
  const double v = x[0], r = x[1];
  const AxleForces f = forces(v, r, delta, u);
  const double c = std::cos(delta);
  const double sf = frontSlope(f.alpha_f), sr = rearSlope(f.alpha_r);
  const double wf = u / (u * u + (v + p_.a * r) * (v + p_.a * r));
  const double wr = u / (u * u + (v - p_.b * r) * (v - p_.b * r));
  const double daf_dv = -wf, daf_dr = -p_.a * wf;  // d alpha_f
  const double dar_dv = -wr, dar_dr = p_.b * wr;   // d alpha_r
  Eigen::Matrix2d J;
  J(0, 0) = (sf * daf_dv * c + sr * dar_dv) / p_.m;
  J(0, 1) = (sf * daf_dr * c + sr * dar_dr) / p_.m - u;
  J(1, 0) = (p_.a * sf * daf_dv * c - p_.b * sr * dar_dv) / p_.I_z;
  J(1, 1) = (p_.a * sf * daf_dr * c - p_.b * sr * dar_dr) / p_.I_z;
  return J;
}

double BicycleModel::lateralAcceleration(const Eigen::Vector2d& x, double delta, double u,
                                         double Mz) const {
  return rhs(x, delta, u, Mz)[0] + u * x[1];
}

std::string classifyEquilibrium(const Eigen::Matrix2d& J) {
  const double tr = J.trace(), det = J.determinant();
  if (det < 0.0) return "saddle";
  const double disc = tr * tr - 4.0 * det;
  if (tr < 0.0) return disc < 0.0 ? "stable spiral" : "stable node";
  return disc < 0.0 ? "unstable spiral" : "unstable node";
}

EquilibriumFinder::EquilibriumFinder(const BicycleModel& model, double delta, double u, int grid)
    : model_(model), delta_(delta), u_(u), n_(std::max(grid, 20)) {
  const VscParams& p = model.params();
  const double lim = 1.5;  // slip-angle window (-lim, lim) [rad]
  const int n = n_;
  v_.resize(n * n);
  r_.resize(n * n);
  F_.resize(n * n);
  G_.resize(n * n);
  const double c = std::cos(delta);
  for (int i = 0; i < n; ++i) {  // alpha_f index
    const double af = -lim + 2.0 * lim * i / (n - 1);
    const double Ff = model.frontForce(af) * c;
    for (int j = 0; j < n; ++j) {  // alpha_r index
      const double ar = -lim + 2.0 * lim * j / (n - 1);
      const double Fr = model.rearForce(ar);
      // (2) inverted: v + a r = u tan(delta - alpha_f), v - b r = -u tan(alpha_r)
      const double sf = u * std::tan(delta - af), sr = -u * std::tan(ar);
      const double r = (sf - sr) / p.l();
      const double v = sr + p.b * r;
      const int k = i * n + j;
      v_[k] = v;
      r_[k] = r;
      F_[k] = (Ff + Fr) / p.m - u * r;
      G_[k] = (p.a * Ff - p.b * Fr) / p.I_z;
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const int k = i * n + j;
      const double f[4] = {F_[k], F_[k + 1], F_[k + n], F_[k + n + 1]};
      const bool pos = f[0] > 0 || f[1] > 0 || f[2] > 0 || f[3] > 0;
      const bool neg = f[0] <= 0 || f[1] <= 0 || f[2] <= 0 || f[3] <= 0;
      if (pos && neg) cells_.push_back(k);
    }
  }
}

namespace {

// The closed loop of EquilibriumFinder::find: the model at steering delta and speed u with the
// feedback M_z = kv (v - v0) - kr (r - r0) (per unit yaw inertia) added to the yaw equation.
struct FeedbackLoop {
  const BicycleModel& model;
  double delta, u, kv, kr, v0, r0;

  Eigen::Vector2d rhs(const Eigen::Vector2d& x) const {
    Eigen::Vector2d f = model.rhs(x, delta, u);
    f[1] += kv * (x[0] - v0) - kr * (x[1] - r0);
    return f;
  }
  Eigen::Matrix2d jacobian(const Eigen::Vector2d& x) const {
    Eigen::Matrix2d J = model.jacobian(x, delta, u);
    J(1, 0) += kv;
    J(1, 1) -= kr;
    return J;
  }
};

// Damped Newton from x (steps limited to a few cells of size cell = (v, r)); true when it
// converged or ends on a residual that small. scale: (v, r) scales of the tolerances.
bool newtonEquilibrium(const FeedbackLoop& loop, Eigen::Vector2d& x, const Eigen::Vector2d& cell,
                       const Eigen::Vector2d& scale) {
  const double vscale = scale[0], rscale = scale[1];
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d f = loop.rhs(x);
    const Eigen::Matrix2d J = loop.jacobian(x);
    if (std::abs(J.determinant()) < 1e-300) break;
    Eigen::Vector2d dx = -J.inverse() * f;
    // damp steps larger than a few cells
    const double lim = 3.0;
    const double sv = std::abs(dx[0]) / (lim * cell[0] + 1e-9 * vscale);
    const double sr = std::abs(dx[1]) / (lim * cell[1] + 1e-9 * rscale);
    const double s = std::max({1.0, sv, sr});
    x += dx / s;
    if (std::abs(dx[0]) < 1e-12 * vscale && std::abs(dx[1]) < 1e-12 * rscale) return true;
  }
  const Eigen::Vector2d f = loop.rhs(x);
  return std::abs(f[0]) < 1e-9 * loop.u * rscale && std::abs(f[1]) < 1e-9 * rscale * rscale;
}

// The equilibrium at x = (v, r) with its Jacobian, type and slip angles.
Equilibrium makeEquilibrium(const FeedbackLoop& loop, const Eigen::Vector2d& x) {
  Equilibrium e;
  e.v = x[0];
  e.r = x[1];
  e.beta = std::atan(x[0] / loop.u);
  e.J = loop.jacobian(x);
  e.b0 = e.J.trace();
  e.c0 = e.J.determinant();
  e.type = classifyEquilibrium(e.J);
  const AxleForces af = loop.model.forces(e.v, e.r, loop.delta, loop.u);
  e.alpha_f = af.alpha_f;
  e.alpha_r = af.alpha_r;
  return e;
}

}  // namespace

std::vector<Equilibrium> EquilibriumFinder::find(double kv, double kr, double v0, double r0) const {
  const int n = n_;
  const VscParams& p = model_.params();
  auto g = [&](int k) { return G_[k] + kv * (v_[k] - v0) - kr * (r_[k] - r0); };
  std::vector<Equilibrium> out;
  const double vscale = u_, rscale = std::max(u_ / p.l(), 1e-3);
  for (int k : cells_) {
    const double gc[4] = {g(k), g(k + 1), g(k + n), g(k + n + 1)};
    const bool pos = gc[0] > 0 || gc[1] > 0 || gc[2] > 0 || gc[3] > 0;
    const bool neg = gc[0] <= 0 || gc[1] <= 0 || gc[2] <= 0 || gc[3] <= 0;
    if (!(pos && neg)) continue;
    // Linearise both residuals at the cell centre (bilinear on the corners, s along alpha_r, t
    // along alpha_f); only cells whose linearised crossing lies in or next to the cell are refined.
    const double fc[4] = {F_[k], F_[k + 1], F_[k + n], F_[k + n + 1]};
    const double Fm = 0.25 * (fc[0] + fc[1] + fc[2] + fc[3]),
                 Gm = 0.25 * (gc[0] + gc[1] + gc[2] + gc[3]);
    const double Fs = 0.5 * (fc[1] - fc[0] + fc[3] - fc[2]),
                 Ft = 0.5 * (fc[2] - fc[0] + fc[3] - fc[1]);
    const double Gs = 0.5 * (gc[1] - gc[0] + gc[3] - gc[2]),
                 Gt = 0.5 * (gc[2] - gc[0] + gc[3] - gc[1]);
    const double det = Fs * Gt - Ft * Gs;
    double ds = 0.0, dt = 0.0;
    if (std::abs(det) > 0.0) {
      ds = -(Fm * Gt - Ft * Gm) / det;
      dt = -(Fs * Gm - Fm * Gs) / det;
      if (std::abs(ds) > 2.0 || std::abs(dt) > 2.0) continue;
    }
    const double sc = std::clamp(0.5 + ds, 0.0, 1.0), tc = std::clamp(0.5 + dt, 0.0, 1.0);
    auto bil = [&](const std::vector<double>& q) {
      return q[k] * (1 - sc) * (1 - tc) + q[k + 1] * sc * (1 - tc) + q[k + n] * (1 - sc) * tc +
             q[k + n + 1] * sc * tc;
    };
    Eigen::Vector2d x(bil(v_), bil(r_));
    const double cell_v = std::max({v_[k], v_[k + 1], v_[k + n], v_[k + n + 1]}) -
                          std::min({v_[k], v_[k + 1], v_[k + n], v_[k + n + 1]});
    const double cell_r = std::max({r_[k], r_[k + 1], r_[k + n], r_[k + n + 1]}) -
                          std::min({r_[k], r_[k + 1], r_[k + n], r_[k + n + 1]});
    const Eigen::Vector2d x_start = x;
    const FeedbackLoop loop{model_, delta_, u_, kv, kr, v0, r0};
    const bool ok = newtonEquilibrium(loop, x, {cell_v, cell_r}, {vscale, rscale});
    if (!ok || !x.allFinite()) continue;
    // keep it only when it belongs to this neighbourhood (another cell finds the others)
    if (std::abs(x[0] - x_start[0]) > 4 * cell_v + 1e-9 * vscale ||
        std::abs(x[1] - x_start[1]) > 4 * cell_r + 1e-9 * rscale)
      continue;
    bool dup = false;
    for (const auto& e : out) {
      if (std::abs(e.v - x[0]) < 1e-7 * vscale && std::abs(e.r - x[1]) < 1e-7 * rscale) dup = true;
    }
    if (dup) continue;
    out.push_back(makeEquilibrium(loop, x));
  }
  std::sort(out.begin(), out.end(), [](const Equilibrium& x, const Equilibrium& y) {
    return x.r != y.r ? x.r < y.r : x.v < y.v;
  });
  return out;
}

Equilibrium principalEquilibrium(const std::vector<Equilibrium>& eqs) {
  if (eqs.empty()) throw std::runtime_error("no equilibrium found for these inputs");
  const Equilibrium* best = &eqs.front();
  double best_s = 1e300;
  for (const auto& e : eqs) {
    const double s = std::max(std::abs(e.alpha_f), std::abs(e.alpha_r));
    if (s < best_s) {
      best_s = s;
      best = &e;
    }
  }
  return *best;
}

}  // namespace vsc_delay
