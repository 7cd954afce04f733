// Delay margins from the crossing frequencies of a rank-one loop. See delay_margin.h.
#include "delay_stability/delay_margin.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "delay_stability/eigenvalues.h"
#include "delay_stability/parallel_for.h"

namespace delay_stability {

using cd = std::complex<double>;

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

Poly fromRoots(const Eigen::VectorXcd& r) {
  std::vector<cd> c{cd(1.0)};
  for (int i = 0; i < r.size(); ++i) {
    std::vector<cd> n(c.size() + 1, cd(0.0));
    for (std::size_t j = 0; j < c.size(); ++j) {
      n[j + 1] += c[j];
      n[j] -= r[i] * c[j];
    }
    c = n;
  }
  Poly p(c.size());
  for (std::size_t j = 0; j < c.size(); ++j) p[j] = c[j].real();
  return p;
}

Poly mul(const Poly& a, const Poly& b) {
  Poly c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

void addTo(Poly& a, const Poly& b, double f) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += f * b[i];
}

// p(i omega) = E(w) + i omega O(w), w = omega^2.
void evenOdd(const Poly& p, Poly& E, Poly& O) {
  E.assign(p.size() / 2 + 1, 0.0);
  O.assign(p.size() / 2 + 1, 0.0);
  for (std::size_t j = 0; j < p.size(); ++j) {
    const double sg = ((j / 2) % 2) ? -1.0 : 1.0;
    if (j % 2 == 0)
      E[j / 2] += sg * p[j];
    else
      O[j / 2] += sg * p[j];
  }
}

// |p(i omega)|^2 - |q(i omega)|^2 as a polynomial in w = omega^2.
Poly crossingPoly(const Poly& p, const Poly& q) {
  Poly Ep, Op, Eq, Oq;
  evenOdd(p, Ep, Op);
  evenOdd(q, Eq, Oq);
  Poly Q = mul(Ep, Ep);
  const Poly w{0.0, 1.0};
  addTo(Q, mul(w, mul(Op, Op)), 1.0);
  addTo(Q, mul(Eq, Eq), -1.0);
  addTo(Q, mul(w, mul(Oq, Oq)), -1.0);
  while (Q.size() > 1 && Q.back() == 0.0) Q.pop_back();
  return Q;
}

double hornerReal(const Poly& c, double x, double* d = nullptr) {
  double v = 0.0, dv = 0.0;
  for (std::size_t i = c.size(); i-- > 0;) {
    dv = dv * x + v;
    v = v * x + c[i];
  }
  if (d) *d = dv;
  return v;
}

// Positive real roots of Q (companion eigenvalues, Newton-polished).
std::vector<double> positiveRoots(const Poly& Q) {
  std::vector<double> out;
  const int n = static_cast<int>(Q.size()) - 1;
  if (n < 1) return out;
  const double lead = Q.back();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) C(0, i) = -Q[n - 1 - i] / lead;
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  Eigen::VectorXcd ev;
  if (!eigenvalues(C, ev)) return out;
  for (int i = 0; i < n; ++i) {
    const cd r = ev[i];
    if (r.real() <= 0.0 || std::abs(r.imag()) > 1e-6 * std::abs(r)) continue;
    double x = r.real();
    for (int it = 0; it < 4; ++it) {
      double d = 0.0;
      const double v = hornerReal(Q, x, &d);
      if (d == 0.0) break;
      const double nx = x - v / d;
      if (!(nx > 0.0) || std::abs(nx - x) > 1e-3 * x) break;
      x = nx;
    }
    out.push_back(x);
  }
  std::sort(out.begin(), out.end());
  return out;
}

double tauAt(const Poly& p, const Poly& q, double omega) {
  const cd G = polyEval(q, cd(0.0, omega)) / polyEval(p, cd(0.0, omega));
  double a = std::arg(G);
  if (a < 0.0) a += kTwoPi;
  return a / omega;
}

// Rightmost real part without delay, with the stability test.
double maxReNoDelay(const Eigen::MatrixXd& Acl) {
  const Eigen::VectorXcd ev = eigenvaluesOf(Acl);
  double m = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < ev.size(); ++i) m = std::max(m, ev[i].real());
  return m;
}

// G(i omega) = k^T (i omega I - A)^-1 b.
cd loopGain(const RankOneDde& s, double omega) {
  const int n = static_cast<int>(s.A.rows());
  Eigen::MatrixXcd M = -s.A.cast<cd>();
  for (int i = 0; i < n; ++i) M(i, i) += cd(0.0, omega);
  const Eigen::VectorXcd v = M.partialPivLu().solve(s.b.cast<cd>());
  return s.k.cast<cd>().dot(v);
}

}  // namespace

cd polyEval(const Poly& c, cd s) {
  cd v = 0.0;
  for (std::size_t i = c.size(); i-- > 0;) v = v * s + c[i];
  return v;
}

Poly charPoly(const Eigen::MatrixXd& M) {
  Eigen::VectorXcd ev;
  if (!eigenvalues(M, ev)) throw std::runtime_error("charPoly: eigenvalues failed");
  return fromRoots(ev);
}

bool hurwitzStable(const Poly& c) {
  int n = static_cast<int>(c.size()) - 1;
  while (n > 0 && c[n] == 0.0) --n;
  if (n < 1) return false;
  // Descending, leading coefficient positive.
  std::vector<double> a(n + 1);
  const double sg = c[n] > 0 ? 1.0 : -1.0;
  for (int i = 0; i <= n; ++i) a[i] = sg * c[n - i];
  for (double v : a)
    if (!(v > 0.0)) return false;
  std::vector<double> r0, r1;
  for (int i = 0; i <= n; i += 2) r0.push_back(a[i]);
  for (int i = 1; i <= n; i += 2) r1.push_back(a[i]);
  for (int k = 0; k < n; ++k) {
    if (r1.empty() || !(r1[0] > 0.0)) return false;
    std::vector<double> r2;
    for (std::size_t j = 0; j + 1 < r0.size(); ++j) {
      const double b = j + 1 < r1.size() ? r1[j + 1] : 0.0;
      r2.push_back(r0[j + 1] - r0[0] * b / r1[0]);
    }
    r0 = r1;
    r1 = r2;
    if (r1.empty()) return k + 1 == n;
  }
  return true;
}

DelayMarginResult polyDelayMargin(const Poly& p, const Poly& q) {
  DelayMarginResult r;
  r.tau_margin = std::numeric_limits<double>::infinity();
  for (double w : positiveRoots(crossingPoly(p, q))) {
    const double om = std::sqrt(w);
    r.crossing_omegas.push_back(om);
    const double t = tauAt(p, q, om);
    if (t < r.tau_margin) {
      r.tau_margin = t;
      r.omega = om;
    }
  }
  return r;
}

double spectralAbscissaMargin(const RankOneDde& sys, double tau_max, double step, double tol) {
  RootOptions ro;
  ro.count = 2;
  auto unstable = [&](double t) {
    RankOneDde s = sys;
    s.tau = t;
    return rightmostRoots(s, ro).max_re >= 0.0;
  };
  if (unstable(0.0)) return 0.0;
  double lo = 0.0;
  for (double t = step; t <= tau_max + 0.5 * step; t += step) {
    if (unstable(t)) {
      double hi = t;
      while (hi - lo > tol) {
        const double mid = 0.5 * (lo + hi);
        (unstable(mid) ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = t;
  }
  return std::numeric_limits<double>::infinity();
}

DelayMarginResult delayMargin(const RankOneDde& sys_in, const DelayMarginOptions& opt) {
  RankOneDde sys = sys_in;
  sys.tau = 0.0;
  validateDde(sys);
  const Eigen::MatrixXd Acl = sys.A + sys.b * sys.k.transpose();
  const double m0 = maxReNoDelay(Acl);
  const Poly p = charPoly(sys.A);
  Poly q = p;
  addTo(q, charPoly(Acl), -1.0);
  q.resize(p.size() - 1);  // the leading coefficients cancel exactly
  DelayMarginResult r = polyDelayMargin(p, q);
  r.max_re_0 = m0;
  if (!(m0 < 0.0)) {
    r.tau_margin = 0.0;
    r.omega = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  // Polish every crossing on G itself (secant on |G| - 1 in log omega), recompute tau.
  r.tau_margin = std::numeric_limits<double>::infinity();
  r.omega = std::numeric_limits<double>::quiet_NaN();
  for (double& om : r.crossing_omegas) {
    auto f = [&](double w) { return std::log(std::abs(loopGain(sys, w))); };
    double a = om * (1.0 - 1e-7), b = om * (1.0 + 1e-7), fa = f(a), fb = f(b);
    for (int it = 0; it < 30 && fb != fa; ++it) {
      const double c = b - fb * (b - a) / (fb - fa);
      a = b;
      fa = fb;
      b = c;
      fb = f(b);
      if (std::abs(b - a) < 1e-15 * b) break;
    }
    if (std::isfinite(b) && std::abs(b - om) < 1e-3 * om) om = b;
    double arg = std::arg(loopGain(sys, om));
    if (arg < 0.0) arg += kTwoPi;
    const double t = arg / om;
    if (t < r.tau_margin) {
      r.tau_margin = t;
      r.omega = om;
    }
  }
  if (!opt.verify) return r;
  // Verification with the root engine: stable just below the margin, a root at i omega at it.
  bool ok = true;
  RootOptions ro;
  ro.count = 2;
  if (std::isfinite(r.tau_margin)) {
    RankOneDde s = sys;
    s.tau = r.tau_margin * (1.0 - 1e-6);
    ok = rightmostRoots(s, ro).max_re < 0.0;
    // D / p = 1 - e^{-i w tau} G(i w) vanishes at the crossing.
    const cd e = std::exp(cd(0.0, -r.omega * r.tau_margin));
    ok = ok && std::abs(1.0 - e * loopGain(sys, r.omega)) < 1e-8;
  } else {
    for (double t : {0.01, 0.1, 1.0, 10.0}) {
      RankOneDde s = sys;
      s.tau = t;
      if (!(rightmostRoots(s, ro).max_re < 0.0)) ok = false;
    }
  }
  if (ok) return r;
  // Fallback: bisection on the spectral abscissa.
  const double limit = std::isfinite(r.tau_margin) ? r.tau_margin : opt.tau_max;
  const double t = spectralAbscissaMargin(sys, limit, std::max(1e-4, limit / 400.0), 1e-12);
  r.method = "bisection";
  r.tau_margin = t;
  r.omega = std::numeric_limits<double>::quiet_NaN();
  if (std::isfinite(t)) {
    RankOneDde s = sys;
    s.tau = t;
    const RootResult rr = rightmostRoots(s, ro);
    if (!rr.roots.empty()) r.omega = std::abs(rr.roots.front().imag());
  }
  return r;
}

MarginMap::MarginMap(const AffineLoop& L) {
  validateAffineLoop(L);
  if (L.discrete()) throw std::invalid_argument("MarginMap: continuous loops only");
  p_ = charPoly(L.A);
  auto qOf = [&](const Eigen::VectorXd& k) {
    Poly q = p_;
    addTo(q, charPoly(L.A + L.b * k.transpose()), -1.0);
    q.resize(p_.size() - 1);
    return q;
  };
  q0_ = qOf(L.k0);
  // q is linear in k: q(k0 + x k1 + y k2) = q(k0) + x q(k1) + y q(k2).
  q1_ = qOf(L.k1);
  q2_ = qOf(L.k2);
}

MarginPoint MarginMap::at(double x, double y) const {
  MarginPoint m;
  m.x = x;
  m.y = y;
  Poly q = q0_;
  addTo(q, q1_, x);
  addTo(q, q2_, y);
  Poly pcl = p_;
  addTo(pcl, q, -1.0);
  // Rightmost roots of p - q (for max_re_0 and the delay sensitivity).
  const int n = static_cast<int>(pcl.size()) - 1;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) C(0, i) = -pcl[n - 1 - i] / pcl[n];
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  const Eigen::VectorXcd ev = eigenvaluesOf(C);
  double mre = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) mre = std::max(mre, ev[i].real());
  m.max_re_0 = mre;
  const bool stable = hurwitzStable(pcl) && mre < 0.0;
  if (!stable) {
    m.tau_margin = 0.0;
    return m;
  }
  const DelayMarginResult r = polyDelayMargin(p_, q);
  m.tau_margin = r.tau_margin;
  m.omega = r.omega;
  // d lambda / d tau at tau = 0 = -lambda q(lambda) / pcl'(lambda).
  Poly dp(n);
  for (int i = 1; i <= n; ++i) dp[i - 1] = i * pcl[i];
  bool helps = true;
  for (int i = 0; i < n && helps; ++i) {
    const cd l = ev[i];
    if (l.real() < mre - 1e-6 * (1.0 + std::abs(mre))) continue;
    const cd d = polyEval(dp, l);
    if (std::abs(d) < 1e-9 * (1.0 + std::pow(std::abs(l), n - 1))) {
      helps = false;
      break;
    }
    helps = (-l * polyEval(q, l) / d).real() < 0.0;
  }
  m.delay_helps = helps;
  return m;
}

std::vector<MarginPoint> MarginMap::grid(const std::vector<double>& xs,
                                         const std::vector<double>& ys, int threads,
                                         const std::function<void(long, long)>& progress) const {
  std::vector<MarginPoint> out(xs.size() * ys.size());
  parallelFor(
      static_cast<long>(xs.size()), std::max(1, std::min(threads, 64)),
      [&](long i) {
        for (std::size_t j = 0; j < ys.size(); ++j) out[i * ys.size() + j] = at(xs[i], ys[j]);
      },
      progress, static_cast<long>(ys.size()));
  return out;
}

void writeMarginLine(std::ostream& out, double tau_margin, double omega, const std::string& method,
                     double max_re_0) {
  if (tau_margin == 0.0)
    out << "unstable without delay (max_re " << max_re_0 << ")\n";
  else if (std::isinf(tau_margin))
    out << "stable for every delay\n";
  else
    out << "tau_margin " << tau_margin << " s at omega " << omega << " rad/s (" << method << ")\n";
}

}  // namespace delay_stability
