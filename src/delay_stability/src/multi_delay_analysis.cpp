// Generic chart, D-subdivision boundary and delay margin of a several-delay family. See
// include/delay_stability/multi_delay_analysis.h.
#include "delay_stability/multi_delay_analysis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "delay_stability/eigenvalues.h"

namespace delay_stability {

namespace {

using cd = std::complex<double>;
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kUnstable = 1e-9;  // Re > kUnstable counts as unstable (as rightmostRoots)

[[noreturn]] void fail(const std::string& m) { throw std::invalid_argument(m); }

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

void checkAxis(const GridAxis& a, const char* name) {
  if (a.n < 1 || !std::isfinite(a.lo) || !std::isfinite(a.hi))
    fail(std::string("chart axis ") + name + " [" + num(a.lo) + ", " + num(a.hi) + "] with " +
         std::to_string(a.n) + " values: needs finite ends and n >= 1");
}

// The family at (x, y), with the point named in any error it throws.
MultiDelayDde at(const DdeFamily& f, double x, double y) {
  try {
    MultiDelayDde s = f(x, y);
    validateDde(s);
    return s;
  } catch (const std::invalid_argument& e) {
    fail("the system at x = " + num(x) + ", y = " + num(y) + ": " + e.what());
  }
}

Eigen::MatrixXd termMatrix(const DelayTerm& t) {
  return t.A.size() > 0 ? t.A : Eigen::MatrixXd(t.B * t.C);
}

// Rightmost roots with every unstable root counted (count doubled while all found are unstable).
MultiDelayResult allUnstable(const MultiDelayDde& s, MultiDelayOptions o) {
  for (;;) {
    MultiDelayResult r = rightmostRoots(s, o);
    const bool all = !r.roots.empty() && static_cast<int>(r.roots.size()) >= o.count &&
                     r.roots.back().real() > kUnstable;
    if (!all || o.count >= 256) return r;
    o.count *= 2;
  }
}

FamilyChartCell cellOf(double x, double y, const MultiDelayResult& r) {
  FamilyChartCell c;
  c.x = x;
  c.y = y;
  c.max_re = r.roots.empty() ? -INFINITY : r.roots.front().real();
  c.omega = r.roots.empty() ? 0.0 : std::abs(r.roots.front().imag());
  c.unstable_roots = 0;
  for (const cd& z : r.roots) c.unstable_roots += z.real() > kUnstable;
  c.converged = r.converged;
  return c;
}

double rightmostRe(const MultiDelayDde& s, const MultiDelayOptions& o) {
  const MultiDelayResult r = rightmostRoots(s, o);
  return r.roots.empty() ? -INFINITY : r.roots.front().real();
}

// ---------------------------------------------------------------- boundary machinery

// Scaled coordinates: v = (omega / Ws, (x - x_lo) / Wx, (y - y_lo) / Wy); the window is
// [0, 1]^2 in (v1, v2). The static branch uses v1, v2 only (v0 = 0).
struct Tracer {
  const DdeFamily& f;
  GainWindow w;
  const FamilyBoundaryOptions& opt;
  FamilyBoundaryStats& st;
  double Ws = 1.0;

  double px(const Eigen::Vector3d& v) const { return w.x_lo + v[1] * (w.x_hi - w.x_lo); }
  double py(const Eigen::Vector3d& v) const { return w.y_lo + v[2] * (w.y_hi - w.y_lo); }
  double pw(const Eigen::Vector3d& v) const { return v[0] * Ws; }
  MultiDelayDde sysAt(const Eigen::Vector3d& v) const { return at(f, px(v), py(v)); }

  // Hopf: (Re, Im) of the normalised D at i omega; static: (D(0), 0).
  Eigen::Vector2d F(const Eigen::Vector3d& v, bool hopf) const {
    ++st.evaluations;
    const cd d = normalisedCharacteristic(sysAt(v), cd(0.0, hopf ? pw(v) : 0.0));
    return {d.real(), hopf ? d.imag() : 0.0};
  }
  // Central differences (columns: v0, v1, v2); the static branch's v0 column is 0.
  Eigen::Matrix<double, 2, 3> J(const Eigen::Vector3d& v, bool hopf) const {
    Eigen::Matrix<double, 2, 3> j = Eigen::Matrix<double, 2, 3>::Zero();
    for (int c = hopf ? 0 : 1; c < 3; ++c) {
      const double h = 1e-7 * (1.0 + std::abs(v[c]));
      Eigen::Vector3d a = v, b = v;
      a[c] += h;
      b[c] -= h;
      j.col(c) = (F(a, hopf) - F(b, hopf)) / (2.0 * h);
    }
    return j;
  }
  bool residualOk(const Eigen::Vector3d& v, bool hopf) const {
    return relativeResidual(sysAt(v), cd(0.0, hopf ? pw(v) : 0.0)) <= opt.residual_tol;
  }

  Eigen::Vector3d tangent(const Eigen::Matrix<double, 2, 3>& j, bool hopf) const {
    Eigen::Vector3d t;
    if (hopf) {
      t = Eigen::Vector3d(j.row(0)).cross(Eigen::Vector3d(j.row(1)));
    } else {
      t = Eigen::Vector3d(0.0, -j(0, 2), j(0, 1));
    }
    const double n = t.norm();
    return n > 0.0 ? Eigen::Vector3d(t / n) : Eigen::Vector3d::Zero();
  }

  // Newton on F = 0 plus one linear constraint c . (v - v_c) = 0 (the pseudo-arclength
  // hyperplane, or a fixed coordinate). The static branch has one equation: rows 0 and 2.
  bool correct(Eigen::Vector3d& v, const Eigen::Vector3d& c, const Eigen::Vector3d& vc,
               bool hopf) const {
    for (int it = 0; it < 12; ++it) {
      const Eigen::Vector2d r = F(v, hopf);
      const Eigen::Matrix<double, 2, 3> j = J(v, hopf);
      Eigen::Vector3d dv;
      const double g = c.dot(v - vc);
      if (hopf) {
        Eigen::Matrix3d K;
        K.row(0) = j.row(0);
        K.row(1) = j.row(1);
        K.row(2) = c.transpose();
        const Eigen::FullPivLU<Eigen::Matrix3d> lu(K);
        if (!lu.isInvertible()) return false;
        dv = -lu.solve(Eigen::Vector3d(r[0], r[1], g));
      } else {
        Eigen::Matrix2d K;
        K << j(0, 1), j(0, 2), c[1], c[2];
        const double det = K.determinant();
        if (!(std::abs(det) > 0.0)) return false;
        const Eigen::Vector2d d = -K.inverse() * Eigen::Vector2d(r[0], g);
        dv = Eigen::Vector3d(0.0, d[0], d[1]);
      }
      if (!dv.allFinite()) return false;
      v += dv;
      if (hopf && v[0] < -0.5) return false;
      if (std::abs(v[1] - 0.5) > 3.0 || std::abs(v[2] - 0.5) > 3.0) return false;
      if (dv.norm() <= 1e-13 * (1.0 + v.norm())) return residualOk(v, hopf);
    }
    return residualOk(v, hopf);
  }

  // v with scaled coordinate `k` fixed at `value`.
  bool solveFixed(Eigen::Vector3d& v, int k, double value, bool hopf) const {
    v[k] = value;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    c[k] = 1.0;
    const Eigen::Vector3d vc = v;
    return correct(v, c, vc, hopf);
  }

  static bool inside(const Eigen::Vector3d& v) {
    return v[1] >= 0.0 && v[1] <= 1.0 && v[2] >= 0.0 && v[2] <= 1.0;
  }

  // The exact point where the segment a (inside) -> b (outside) leaves the window.
  bool edgePoint(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool hopf,
                 Eigen::Vector3d& e) const {
    double tbest = 2.0;
    int kbest = -1;
    double vbest = 0.0;
    for (int k = 1; k <= 2; ++k)
      for (double edge : {0.0, 1.0}) {
        const double d = b[k] - a[k];
        if (d == 0.0) continue;
        const double t = (edge - a[k]) / d;
        if (t >= 0.0 && t <= 1.0 && t < tbest) {
          tbest = t;
          kbest = k;
          vbest = edge;
        }
      }
    if (kbest < 0) return false;
    e = a + tbest * (b - a);
    if (!solveFixed(e, kbest, vbest, hopf)) return false;
    e[kbest] = vbest;
    return inside(e) && (!hopf || e[0] > 0.0);
  }

  // Continuation from v0 along +-t0. Returns the points after v0; closed = back at v0.
  std::vector<Eigen::Vector3d> branch(const Eigen::Vector3d& v0, Eigen::Vector3d t, bool hopf,
                                      bool& closed) const {
    std::vector<Eigen::Vector3d> out;
    closed = false;
    Eigen::Vector3d v = v0;
    double h = opt.step, arc = 0.0;
    while (static_cast<int>(out.size()) < opt.max_points) {
      Eigen::Vector3d vn = v + h * t;
      bool ok = correct(vn, t, v + h * t, hopf);
      Eigen::Vector3d tn;
      if (ok) {
        tn = tangent(J(vn, hopf), hopf);
        if (tn.dot(t) < 0.0) tn = -tn;
        const double turn = std::acos(std::min(1.0, tn.dot(t)));
        ok = tn.norm() > 0.5 && turn <= opt.max_turn && (vn - v).norm() <= 2.0 * h;
      }
      if (!ok) {
        ++st.rejected_points;
        h *= 0.5;
        if (h < opt.min_step) break;
        continue;
      }
      if (hopf && vn[0] <= 0.0) {
        // reached omega = 0 (the static line): end at a small omega, solved with omega fixed
        const double eps = std::min(1e-4, 0.5 * v[0]);
        Eigen::Vector3d e = v + (v[0] - eps) / (v[0] - vn[0]) * (vn - v);
        if (eps > 0.0 && solveFixed(e, 0, eps, true) && inside(e)) out.push_back(e);
        break;
      }
      if (!inside(vn)) {
        Eigen::Vector3d e;
        if (edgePoint(v, vn, hopf, e)) out.push_back(e);
        break;
      }
      if (hopf && pw(vn) > st.omega_max) break;
      arc += (vn - v).norm();
      if (arc > 4.0 * h && (vn - v0).norm() <= 1.5 * h && (v0 - v).dot(t) > 0.0) {
        closed = true;
        out.push_back(v0);
        break;
      }
      out.push_back(vn);
      v = vn;
      t = tn;
      h = std::min(h * 1.4, opt.max_step);
    }
    return out;
  }

  // The whole curve through the seed s0 (solved already).
  std::vector<Eigen::Vector3d> curve(const Eigen::Vector3d& s0, bool hopf) const {
    const Eigen::Vector3d t = tangent(J(s0, hopf), hopf);
    if (t.norm() < 0.5) return {s0};
    bool closed = false, closed2 = false;
    const auto fwd = branch(s0, t, hopf, closed);
    std::vector<Eigen::Vector3d> pts;
    if (!closed) {
      const auto bwd = branch(s0, -t, hopf, closed2);
      pts.assign(bwd.rbegin(), bwd.rend());
    }
    pts.push_back(s0);
    pts.insert(pts.end(), fwd.begin(), fwd.end());
    return pts;
  }

  // Root sensitivity side: +1 when the crossing root moves to Re > 0 on the left of the
  // direction of travel p -> q, -1 on the right.
  int side(const Eigen::Vector3d& p, const Eigen::Vector3d& q, bool hopf) const {
    const Eigen::Vector3d& v = p;  // a solved point of the curve
    const double Wx = w.x_hi - w.x_lo, Wy = w.y_hi - w.y_lo;
    const Eigen::Matrix<double, 2, 3> j = J(v, hopf);
    cd Dl, Dx, Dy;
    if (hopf) {
      // D_omega = i D_lambda
      const cd Dw(j(0, 0) / Ws, j(1, 0) / Ws);
      Dl = Dw / cd(0.0, 1.0);
      Dx = cd(j(0, 1), j(1, 1)) / Wx;
      Dy = cd(j(0, 2), j(1, 2)) / Wy;
    } else {
      const double h = 1e-7;
      const MultiDelayDde s = sysAt(v);
      Dl = (normalisedCharacteristic(s, h) - normalisedCharacteristic(s, -h)) / (2.0 * h);
      Dx = j(0, 1) / Wx;
      Dy = j(0, 2) / Wy;
    }
    if (std::abs(Dl) == 0.0) return 0;
    const cd lx = -Dx / Dl, ly = -Dy / Dl;
    const double dx = px(q) - px(p), dy = py(q) - py(p);
    const double s = (lx * (-dy) + ly * dx).real();
    return s > 0.0 ? 1 : (s < 0.0 ? -1 : 0);
  }
};

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double l = d.squaredNorm();
  const double t = l > 0.0 ? std::clamp((p - a).dot(d) / l, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

bool onTraced(const std::vector<std::vector<Eigen::Vector3d>>& traced, const Eigen::Vector3d& p,
              double tol) {
  for (const auto& c : traced) {
    if (c.size() == 1 && (c[0] - p).norm() <= tol) return true;
    for (std::size_t i = 1; i < c.size(); ++i)
      if (segmentDistance(p, c[i - 1], c[i]) <= tol) return true;
  }
  return false;
}

struct Seed {
  Eigen::Vector3d v;
  bool hopf = true;
  bool copy = false;
};

// The grid loop of the charts: cell(x, y) at every point, x outermost, rows of x on the threads.
template <class Cell, class F>
std::vector<Cell> gridOf(const GridAxis& x, const GridAxis& y, int threads,
                         const ProgressFn& progress, const F& cell) {
  checkAxis(x, "x");
  checkAxis(y, "y");
  std::vector<Cell> out(static_cast<std::size_t>(x.n) * y.n);
  parallelFor(
      x.n, threads,
      [&](long i) {
        for (int j = 0; j < y.n; ++j)
          out[static_cast<std::size_t>(i) * y.n + j] = cell(x.at(static_cast<int>(i)), y.at(j));
      },
      progress, y.n);
  return out;
}

}  // namespace

// ---------------------------------------------------------------- chart

std::vector<FamilyChartCell> familyChart(const DdeFamily& f, const GridAxis& x, const GridAxis& y,
                                         const FamilyChartOptions& opt) {
  if (!f) fail("familyChart: no system family given");
  return gridOf<FamilyChartCell>(x, y, opt.threads, opt.progress, [&](double xv, double yv) {
    return cellOf(xv, yv, allUnstable(at(f, xv, yv), opt.roots));
  });
}

void writeFamilyChartCsv(const std::string& path, const std::vector<FamilyChartCell>& cells,
                         const std::string& x, const std::string& y) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error("cannot write '" + path + "'");
  o << x << "," << y << ",max_re,unstable_roots,omega\n";
  o.precision(12);
  for (const FamilyChartCell& c : cells)
    o << c.x << "," << c.y << "," << c.max_re << "," << c.unstable_roots << "," << c.omega << "\n";
  o.close();
  if (!o) throw std::runtime_error("writing '" + path + "' failed");
}

// ---------------------------------------------------------------- boundary

cd normalisedCharacteristic(const MultiDelayDde& sys, cd lambda) {
  const Eigen::MatrixXcd M = characteristicMatrix(sys, lambda);
  // s_i^2 = |lambda|^2 + ||row_i A_0||^2 + sum_k |e^{-lambda tau_k}|^2 ||row_i A_k||^2: the size of
  // the terms of row i (smooth in lambda and the parameters, never small at a root)
  Eigen::ArrayXd s2 = sys.A0.rowwise().squaredNorm().array() + std::norm(lambda);
  for (const DelayTerm& t : sys.terms)
    s2 += std::norm(std::exp(-lambda * t.tau)) * termMatrix(t).rowwise().squaredNorm().array();
  double scale = 1.0;
  for (Eigen::Index i = 0; i < s2.size(); ++i) scale *= s2[i] > 0.0 ? std::sqrt(s2[i]) : 1.0;
  return Eigen::PartialPivLU<Eigen::MatrixXcd>(M).determinant() / scale;
}

namespace {

void validateBoundaryOptions(const FamilyBoundaryOptions& opt) {
  if (opt.scan < 2 || opt.scan > 1000)
    fail("familyBoundary: scan = " + std::to_string(opt.scan) +
         " points per axis, allowed 2..1000");
  if (!(opt.step > 0.0) || !(opt.max_step >= opt.step) || !(opt.min_step > 0.0) ||
      !(opt.min_step <= opt.step) || !(opt.max_turn > 0.0) || !(opt.residual_tol > 0.0) ||
      opt.max_points < 2 || !(opt.omega_max >= 0.0))
    fail(
        "familyBoundary: bad options (need 0 < min_step <= step <= max_step, max_turn > 0, "
        "residual_tol > 0, max_points >= 2, omega_max >= 0)");
}

int unstableCount(const MultiDelayResult& r) {
  int c = 0;
  for (const cd& z : r.roots) c += z.real() > kUnstable;
  return c;
}

// The seed scan: roots, D(0) and the frequency bound at the scan points (x outermost).
struct Scan {
  int n = 0;
  GridAxis ax, ay;
  std::vector<MultiDelayResult> roots;
  std::vector<double> d0, bound;
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(i) * n + j; }
};

Scan seedScan(const DdeFamily& f, const GainWindow& w, const FamilyBoundaryOptions& opt) {
  Scan sc;
  sc.n = opt.scan;
  sc.ax = GridAxis{w.x_lo, w.x_hi, sc.n};
  sc.ay = GridAxis{w.y_lo, w.y_hi, sc.n};
  sc.roots.resize(static_cast<std::size_t>(sc.n) * sc.n);
  sc.d0.resize(sc.roots.size());
  sc.bound.resize(sc.roots.size());
  parallelFor(
      sc.n, opt.threads,
      [&](long i) {
        for (int j = 0; j < sc.n; ++j) {
          const std::size_t k = sc.index(static_cast<int>(i), j);
          const MultiDelayDde s = at(f, sc.ax.at(static_cast<int>(i)), sc.ay.at(j));
          sc.roots[k] = allUnstable(s, opt.roots);
          sc.d0[k] = normalisedCharacteristic(s, 0.0).real();
          double b = s.A0.norm();
          for (const DelayTerm& t : s.terms) b += termMatrix(t).norm();
          sc.bound[k] = b;
        }
      },
      opt.progress, sc.n);
  return sc;
}

// The scan edge (i, j) -> (i + 1, j) (dir 0, y fixed) or (i, j) -> (i, j + 1) (dir 1, x fixed).
struct Edge {
  std::size_t ka = 0, kb = 0;
  double xa = 0.0, ya = 0.0, xb = 0.0, yb = 0.0;
  int fixed = 1;  // scaled coordinate held on the edge
  double x(double s) const { return xa + s * (xb - xa); }
  double y(double s) const { return ya + s * (yb - ya); }
};

Eigen::Vector3d scaled(const Tracer& tr, double x, double y, double om) {
  return Eigen::Vector3d(om / tr.Ws, (x - tr.w.x_lo) / (tr.w.x_hi - tr.w.x_lo),
                         (y - tr.w.y_lo) / (tr.w.y_hi - tr.w.y_lo));
}

// Static seed: a sign change of D(0) along the edge.
void staticSeed(const Tracer& tr, const Scan& sc, const Edge& e, std::vector<Seed>& seeds) {
  const double da = sc.d0[e.ka], db = sc.d0[e.kb];
  if (!(da == 0.0 || da * db < 0.0)) return;
  const double s = da == 0.0 ? 0.0 : da / (da - db);
  Eigen::Vector3d v = scaled(tr, e.x(s), e.y(s), 0.0);
  if (!tr.solveFixed(v, e.fixed, v[e.fixed], false)) return;
  v[0] = 0.0;
  seeds.push_back({v, false, false});
  ++tr.st.seeds_static;
}

// Hopf seed: the unstable count differs along the edge; 7 bisections on the count, then Newton
// from the complex roots nearest the axis.
void hopfSeed(const Tracer& tr, const Scan& sc, const Edge& e, std::vector<Seed>& seeds) {
  const int ca = unstableCount(sc.roots[e.ka]);
  if (ca == unstableCount(sc.roots[e.kb])) return;
  double sa = 0.0, sb = 1.0;
  MultiDelayResult rb = sc.roots[e.kb];
  for (int b = 0; b < 7; ++b) {
    const double sm = 0.5 * (sa + sb);
    MultiDelayResult r = allUnstable(at(tr.f, e.x(sm), e.y(sm)), tr.opt.roots);
    if (unstableCount(r) == ca) {
      sa = sm;
    } else {
      sb = sm;
      rb = std::move(r);
    }
  }
  std::vector<cd> cand;
  for (const cd& z : rb.roots)
    if (z.imag() > 1e-6 * (1.0 + std::abs(z))) cand.push_back(z);
  std::sort(cand.begin(), cand.end(),
            [](const cd& p, const cd& q) { return std::abs(p.real()) < std::abs(q.real()); });
  if (cand.size() > 3) cand.resize(3);
  const double sm = 0.5 * (sa + sb);
  for (const cd& z : cand) {
    Eigen::Vector3d v = scaled(tr, e.x(sm), e.y(sm), z.imag());
    if (tr.solveFixed(v, e.fixed, v[e.fixed], true) && v[0] > 0.0) {
      seeds.push_back({v, true, false});
      ++tr.st.seeds_hopf;
      return;
    }
  }
}

std::vector<Seed> scanSeeds(const Tracer& tr, const Scan& sc) {
  std::vector<Seed> seeds;
  const int n = sc.n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int dir = 0; dir < 2; ++dir) {
        const int i2 = i + (dir == 0), j2 = j + (dir == 1);
        if (i2 >= n || j2 >= n) continue;
        const Edge e{sc.index(i, j), sc.index(i2, j2), sc.ax.at(i),     sc.ay.at(j),
                     sc.ax.at(i2),   sc.ay.at(j2),     dir == 0 ? 2 : 1};
        if (!tr.st.static_identically_zero) staticSeed(tr, sc, e, seeds);
        hopfSeed(tr, sc, e, seeds);
      }
  return seeds;
}

BoundaryCurve toCurve(const Tracer& tr, const std::vector<Eigen::Vector3d>& pts, bool hopf) {
  BoundaryCurve c;
  c.kind = hopf ? CrossingKind::kHopf : CrossingKind::kStatic;
  c.crossing_roots = hopf ? 2 : 1;
  for (const Eigen::Vector3d& v : pts)
    c.points.push_back({hopf ? tr.pw(v) : 0.0, tr.px(v), tr.py(v)});
  // unstable side from a few points
  int plus = 0, minus = 0;
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 4);
  for (std::size_t i = 0; i + 1 < pts.size(); i += stride) {
    const int s = tr.side(pts[i], pts[i + 1], hopf);
    plus += s > 0;
    minus += s < 0;
  }
  c.unstable_side = plus > 0 && minus == 0 ? 1 : (minus > 0 && plus == 0 ? -1 : 0);
  return c;
}

// Copies tau + 2 pi k / omega of a Hopf curve on the delay axes: the first point of every run of
// shifted points inside the window becomes a seed.
void copySeeds(const Tracer& tr, const std::vector<Eigen::Vector3d>& pts,
               std::vector<Seed>& seeds) {
  const GainWindow& w = tr.w;
  double om_hi = 0.0;
  for (const auto& v : pts) om_hi = std::max(om_hi, tr.pw(v));
  const int kx =
      tr.opt.x_is_delay ? static_cast<int>(std::ceil((w.x_hi - w.x_lo) * om_hi / kTwoPi)) : 0;
  const int ky =
      tr.opt.y_is_delay ? static_cast<int>(std::ceil((w.y_hi - w.y_lo) * om_hi / kTwoPi)) : 0;
  for (int a = -kx; a <= kx; ++a)
    for (int b = -ky; b <= ky; ++b) {
      if (a == 0 && b == 0) continue;
      bool prev = false;
      for (const auto& v : pts) {
        const double om = tr.pw(v);
        Eigen::Vector3d s = v;
        s[1] += a * kTwoPi / om / (w.x_hi - w.x_lo);
        s[2] += b * kTwoPi / om / (w.y_hi - w.y_lo);
        const bool in = Tracer::inside(s);
        if (in && !prev && tr.residualOk(s, true)) seeds.push_back({s, true, true});
        prev = in;
      }
    }
}

}  // namespace

std::vector<BoundaryCurve> familyBoundary(const DdeFamily& f, const GainWindow& w,
                                          const FamilyBoundaryOptions& opt,
                                          FamilyBoundaryStats* stats) {
  validateWindow(w);
  if (!f) fail("familyBoundary: no system family given");
  validateBoundaryOptions(opt);
  FamilyBoundaryStats local;
  FamilyBoundaryStats& st = stats ? *stats : local;
  st = FamilyBoundaryStats();
  Tracer tr{f, w, opt, st};
  const Scan sc = seedScan(f, w, opt);
  st.omega_max = opt.omega_max > 0.0 ? opt.omega_max
                                     : 1.5 * *std::max_element(sc.bound.begin(), sc.bound.end());
  if (!(st.omega_max > 0.0)) st.omega_max = 1.0;
  tr.Ws = st.omega_max;
  st.static_identically_zero =
      std::all_of(sc.d0.begin(), sc.d0.end(), [](double v) { return std::abs(v) < 1e-14; });
  std::vector<Seed> seeds = scanSeeds(tr, sc);
  // Trace the seeds (the copies on delay axes are added as seeds).
  std::vector<BoundaryCurve> out;
  std::vector<std::vector<Eigen::Vector3d>> traced;
  const double dup = 3e-3;  // a seed this close (scaled) to a traced curve lies on it
  for (std::size_t q = 0; q < seeds.size(); ++q) {
    const Seed sd = seeds[q];
    if (!Tracer::inside(sd.v) || onTraced(traced, sd.v, dup)) continue;
    std::vector<Eigen::Vector3d> pts = tr.curve(sd.v, sd.hopf);
    traced.push_back(pts);
    if (pts.size() < 2) continue;
    out.push_back(toCurve(tr, pts, sd.hopf));
    if (sd.hopf) {
      ++st.curves_hopf;
      st.copies += sd.copy;
    } else {
      ++st.curves_static;
    }
    if (sd.hopf && (opt.x_is_delay || opt.y_is_delay)) copySeeds(tr, pts, seeds);
  }
  return out;
}

// ---------------------------------------------------------------- delay margin

namespace {

struct MarginSetup {
  MultiDelayDde fixed;  // A0 and the terms that keep their delay
  Eigen::MatrixXd Q;    // sum of the varied terms
  std::vector<DelayTerm> varied;
  MultiDelayDde withTau(double tau) const {
    MultiDelayDde s = fixed;
    for (DelayTerm t : varied) {
      t.tau = tau;
      s.terms.push_back(t);
    }
    return s;
  }
  MultiDelayDde atZero() const {
    MultiDelayDde s = fixed;
    s.A0 += Q;
    return s;
  }
};

MarginSetup marginSetup(const MultiDelayDde& sys, const std::vector<int>& terms) {
  if (terms.empty()) fail("delay margin: no term index given (which terms carry the delay?)");
  const int nt = static_cast<int>(sys.terms.size());
  std::vector<bool> used(sys.terms.size(), false);
  for (int k : terms) {
    if (k < 0 || k >= nt)
      fail("delay margin: term index " + std::to_string(k) + " out of range, the system has " +
           std::to_string(nt) + " delayed term(s) (indices 0.." + std::to_string(nt - 1) + ")");
    if (used[k]) fail("delay margin: term index " + std::to_string(k) + " given twice");
    used[k] = true;
  }
  MultiDelayDde check = sys;
  for (int k : terms) check.terms[k].tau = 1.0;  // the varied delays are ignored
  validateDde(check);
  MarginSetup m;
  m.fixed.A0 = sys.A0;
  m.Q = Eigen::MatrixXd::Zero(sys.A0.rows(), sys.A0.cols());
  for (int k = 0; k < nt; ++k) {
    if (used[k]) {
      m.varied.push_back(sys.terms[k]);
      m.Q += termMatrix(sys.terms[k]);
    } else {
      m.fixed.terms.push_back(sys.terms[k]);
    }
  }
  return m;
}

// Eigenvalues mu of P(omega)^{-1} Q, P = i omega I - A0 - sum_fixed A_k e^{-i omega tau_k}.
Eigen::VectorXcd muOf(const MarginSetup& m, double om) {
  const Eigen::MatrixXcd P = characteristicMatrix(m.fixed, cd(0.0, om));
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(P);
  const Eigen::MatrixXcd G = lu.solve(m.Q.cast<cd>());
  Eigen::VectorXcd mu;
  if (!G.allFinite() || !eigenvalues(G, mu))
    return Eigen::VectorXcd::Constant(1, cd(INFINITY, 0.0));
  return mu;
}

int outside(const Eigen::VectorXcd& mu) {
  int c = 0;
  for (Eigen::Index i = 0; i < mu.size(); ++i) c += !(std::abs(mu[i]) <= 1.0);
  return c;
}

// The first delay of the crossing at omega: tau = (arg mu mod 2 pi) / omega for the mu with
// |mu| nearest 1.
double firstTau(const Eigen::VectorXcd& mu, double om) {
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < mu.size(); ++i)
    if (std::abs(std::abs(mu[i]) - 1.0) < std::abs(std::abs(mu[best]) - 1.0)) best = i;
  double th = std::arg(mu[best]);
  if (th <= 0.0) th += kTwoPi;
  return th / om;
}

// Newton on the normalised D(i omega; tau) = 0 in (omega, tau) (central differences).
bool polish(const MarginSetup& m, double& om, double& tau) {
  const auto F = [&](double o, double t) {
    const cd d = normalisedCharacteristic(m.withTau(t), cd(0.0, o));
    return Eigen::Vector2d(d.real(), d.imag());
  };
  double o = om, t = tau;
  for (int it = 0; it < 20; ++it) {
    const double ho = 1e-7 * (1.0 + o), ht = 1e-7 * (1.0 + t);
    Eigen::Matrix2d J;
    J.col(0) = (F(o + ho, t) - F(o - ho, t)) / (2.0 * ho);
    J.col(1) = (F(o, t + ht) - F(o, t - ht)) / (2.0 * ht);
    if (!(std::abs(J.determinant()) > 0.0)) break;
    const Eigen::Vector2d d = -J.inverse() * F(o, t);
    if (!d.allFinite()) return false;
    o += d[0];
    t += d[1];
    if (!(o > 0.0) || !(t > 0.0)) return false;
    if (std::abs(d[0]) <= 1e-14 * (1.0 + o) && std::abs(d[1]) <= 1e-14 * (1.0 + t)) break;
  }
  if (relativeResidual(m.withTau(t), cd(0.0, o)) > 1e-10) return false;
  om = o;
  tau = t;
  return true;
}

double spectralNorm(const Eigen::MatrixXd& A) {
  if (A.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues()[0];
}

// Smallest tau in (0, hi] with max_re >= 0 by steps and bisection (+inf when none).
double bisectMargin(const MarginSetup& m, double hi, const MultiDelayOptions& ro) {
  const int steps = 60;
  double lo = 0.0;
  for (int k = 1; k <= steps; ++k) {
    const double t = hi * k / steps;
    if (rightmostRe(m.withTau(t), ro) >= 0.0) {
      double a = lo, b = t;
      while (b - a > 1e-11 * (1.0 + b)) {
        const double c = 0.5 * (a + b);
        (rightmostRe(m.withTau(c), ro) >= 0.0 ? b : a) = c;
      }
      return b;
    }
    lo = t;
  }
  return INFINITY;
}

}  // namespace

namespace {

// Every crossing frequency (|mu| = 1) below the bound, with its first delay, ascending in tau.
std::vector<DelayCrossing> crossingsOf(const MarginSetup& m, int omega_samples) {
  // |mu| <= ||Q|| / (omega - ||A0|| - sum_fixed ||A_k||): no crossing above the bound
  double wmax = spectralNorm(m.fixed.A0) + spectralNorm(m.Q);
  double tfix = 0.0;
  for (const DelayTerm& t : m.fixed.terms) {
    wmax += spectralNorm(termMatrix(t));
    tfix = std::max(tfix, t.tau);
  }
  wmax = 1.01 * wmax + 1e-12;
  double dw = wmax / omega_samples;
  if (tfix > 0.0) dw = std::min(dw, kTwoPi / (16.0 * tfix));
  const long ns = static_cast<long>(std::ceil(wmax / dw));
  std::vector<DelayCrossing> out;
  double wa = 1e-9 * wmax;
  int ca = outside(muOf(m, wa));
  for (long k = 1; k <= ns; ++k) {
    const double wb = std::min(wmax, k * dw);
    const int cb = outside(muOf(m, wb));
    if (cb != ca) {
      double a = wa, b = wb;
      while (b - a > 4e-16 * b) {
        const double c = 0.5 * (a + b);
        if (c <= a || c >= b) break;
        (outside(muOf(m, c)) == ca ? a : b) = c;
      }
      double om = 0.5 * (a + b);
      double tau = firstTau(muOf(m, om), om);
      polish(m, om, tau);
      out.push_back({om, tau});
    }
    wa = wb;
    ca = cb;
  }
  std::sort(out.begin(), out.end(),
            [](const DelayCrossing& p, const DelayCrossing& q) { return p.tau < q.tau; });
  return out;
}

// rightmostRoots just below the margin is stable and at the margin has the root i omega; else
// the margin by bisection on max_re.
void verifyMargin(const MarginSetup& m, const FamilyMarginOptions& opt, FamilyMarginResult& res) {
  const MultiDelayResult below =
      rightmostRoots(m.withTau(res.tau_margin * (1.0 - 1e-4)), opt.roots);
  const MultiDelayResult on = rightmostRoots(m.withTau(res.tau_margin), opt.roots);
  bool hit = false;
  for (const cd& z : on.roots)
    hit = hit || std::abs(z - cd(0.0, res.omega)) <= 1e-6 * (1.0 + res.omega);
  const bool stable_below = !below.roots.empty() && below.roots.front().real() < 0.0;
  if (hit && stable_below) {
    res.method = "crossing";
    return;
  }
  const double tb = bisectMargin(m, std::min(opt.tau_max, 2.0 * res.tau_margin), opt.roots);
  res.tau_margin = tb;
  res.omega = std::nan("");
  if (std::isfinite(tb)) {
    const MultiDelayResult r = rightmostRoots(m.withTau(tb), opt.roots);
    if (!r.roots.empty()) res.omega = std::abs(r.roots.front().imag());
  }
  res.method = "bisection";
}

}  // namespace

FamilyMarginResult familyDelayMargin(const MultiDelayDde& sys, const std::vector<int>& terms,
                                     const FamilyMarginOptions& opt) {
  if (opt.omega_samples < 10) fail("delay margin: omega_samples must be >= 10");
  if (!(opt.tau_max > 0.0)) fail("delay margin: tau_max must be > 0");
  const MarginSetup m = marginSetup(sys, terms);
  FamilyMarginResult res;
  const MultiDelayResult r0 = allUnstable(m.atZero(), opt.roots);
  res.max_re_0 = r0.roots.empty() ? -INFINITY : r0.roots.front().real();
  if (!(res.max_re_0 < -kUnstable)) {
    res.tau_margin = 0.0;
    res.method = "unstable at tau = 0";
    return res;
  }
  res.crossings = crossingsOf(m, opt.omega_samples);
  // delay_helps: stable at 0 and a small delay moves the rightmost root left.
  const double l0 = r0.roots.empty() ? 1.0 : std::abs(r0.roots.front());
  res.delay_helps = rightmostRe(m.withTau(1e-4 / (1.0 + l0)), opt.roots) < res.max_re_0 - 1e-12;
  if (res.crossings.empty()) {
    res.tau_margin = INFINITY;
    res.method = "no crossing (stable for every tau)";
    return res;
  }
  res.tau_margin = res.crossings.front().tau;
  res.omega = res.crossings.front().omega;
  res.method = "crossing (unverified)";
  if (opt.verify) verifyMargin(m, opt, res);
  return res;
}

sim_core::json::Json familyMarginJson(const FamilyMarginResult& r) {
  using sim_core::json::Json;
  using sim_core::json::number;
  Json omegas = Json::array(), crossings = Json::array();
  for (const DelayCrossing& c : r.crossings) {
    omegas.push_back(number(c.omega));
    crossings.push_back(Json{{"omega", number(c.omega)}, {"tau", number(c.tau)}});
  }
  return Json{{"tau_margin", number(r.tau_margin)},
              {"omega", number(r.omega)},
              {"method", r.method},
              {"crossing_omegas", omegas},
              {"crossings", crossings},
              {"max_re_0", number(r.max_re_0)},
              {"stable_without_delay", r.max_re_0 < 0.0},
              {"delay_helps", r.delay_helps}};
}

std::vector<MarginPoint> familyMarginChart(const DdeFamily& f, const std::vector<int>& terms,
                                           const GridAxis& x, const GridAxis& y,
                                           const FamilyMarginChartOptions& opt) {
  if (!f) fail("familyMarginChart: no system family given");
  return gridOf<MarginPoint>(x, y, opt.threads, opt.progress, [&](double xv, double yv) {
    FamilyMarginResult r;
    try {
      r = familyDelayMargin(f(xv, yv), terms, opt.margin);
    } catch (const std::invalid_argument& e) {
      fail(std::string(e.what()) + " (at x = " + num(xv) + ", y = " + num(yv) + ")");
    }
    MarginPoint p;
    p.x = xv;
    p.y = yv;
    p.tau_margin = r.tau_margin;
    p.omega = r.omega;
    p.max_re_0 = r.max_re_0;
    p.delay_helps = r.delay_helps;
    return p;
  });
}

}  // namespace delay_stability
