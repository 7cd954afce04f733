#include "delay_stability/max_re_minimiser.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace delay_stability {

using cd = std::complex<double>;

Vertex nelderMead(const std::function<double(double, double)>& f, double x0, double y0, double hx,
                  double hy, double tol_x, double tol_y, int max_evals, int& evals) {
  Vertex v[3] = {{x0, y0, f(x0, y0)}, {x0 + hx, y0, 0}, {x0, y0 + hy, 0}};
  v[1].f = f(v[1].x, v[1].y);
  v[2].f = f(v[2].x, v[2].y);
  evals += 3;
  auto sortv = [&]() {
    std::sort(v, v + 3, [](const Vertex& a, const Vertex& b) { return a.f < b.f; });
  };
  while (evals < max_evals) {
    sortv();
    const double sx = std::max(std::abs(v[1].x - v[0].x), std::abs(v[2].x - v[0].x));
    const double sy = std::max(std::abs(v[1].y - v[0].y), std::abs(v[2].y - v[0].y));
    if (sx <= tol_x && sy <= tol_y) break;
    const double cx = 0.5 * (v[0].x + v[1].x), cy = 0.5 * (v[0].y + v[1].y);
    const Vertex r{cx + (cx - v[2].x), cy + (cy - v[2].y), 0};
    const double fr = f(r.x, r.y);
    ++evals;
    if (fr < v[0].f) {
      const Vertex e{cx + 2 * (cx - v[2].x), cy + 2 * (cy - v[2].y), 0};
      const double fe = f(e.x, e.y);
      ++evals;
      v[2] = fe < fr ? Vertex{e.x, e.y, fe} : Vertex{r.x, r.y, fr};
    } else if (fr < v[1].f) {
      v[2] = {r.x, r.y, fr};
    } else {
      const bool outside = fr < v[2].f;
      const Vertex c = outside ? Vertex{cx + 0.5 * (r.x - cx), cy + 0.5 * (r.y - cy), 0}
                               : Vertex{cx + 0.5 * (v[2].x - cx), cy + 0.5 * (v[2].y - cy), 0};
      const double fc = f(c.x, c.y);
      ++evals;
      if (fc < std::min(fr, v[2].f)) {
        v[2] = {c.x, c.y, fc};
      } else {  // shrink towards the best vertex
        for (int i = 1; i < 3; ++i) {
          v[i].x = v[0].x + 0.5 * (v[i].x - v[0].x);
          v[i].y = v[0].y + 0.5 * (v[i].y - v[0].y);
          v[i].f = f(v[i].x, v[i].y);
          ++evals;
        }
      }
    }
  }
  sortv();
  return v[0];
}

namespace {

// Root of `roots(x, y)` nearest to `ref` (tracking a branch under small parameter changes).
cd nearest(const std::vector<cd>& rs, cd ref) {
  cd best = rs.empty() ? cd(std::nan(""), 0) : rs.front();
  double bd = std::numeric_limits<double>::infinity();
  for (const cd& z : rs) {
    const double d = std::abs(z - ref);
    if (d < bd) {
      bd = d;
      best = z;
    }
  }
  return best;
}

// Active root groups (upper half plane, distinct) within delta of the maximum.
std::vector<cd> activeGroups(const std::vector<cd>& rs, double delta) {
  std::vector<cd> g;
  if (rs.empty()) return g;
  const double top = rs.front().real();
  for (const cd& z : rs) {
    if (z.imag() < 0.0 || z.real() < top - delta) continue;
    bool dup = false;
    for (const cd& w : g)
      if (std::abs(w - z) < 1e-7 * (1.0 + std::abs(z))) dup = true;
    if (!dup) g.push_back(z);
  }
  return g;
}

}  // namespace

bool tripleRealRoot(const std::function<cd(double, double, cd)>& D, double s0, double& s, double& x,
                    double& y) {
  // Columns: D(.; 0, 0), dD/dx, dD/dy (affine); rows: value, first, second derivative in lambda.
  auto W = [&](double c) {
    const int M = 32;
    const double r = 0.05 * (1.0 + std::abs(c));
    Eigen::Matrix3d w = Eigen::Matrix3d::Zero();
    for (int j = 0; j < M; ++j) {
      const double th = 2.0 * 3.14159265358979323846 * (j + 0.5) / M;
      const cd e = std::exp(cd(0.0, th));
      const cd z = c + r * e;
      const cd d0 = D(0.0, 0.0, z), dx = D(1.0, 0.0, z) - d0, dy = D(0.0, 1.0, z) - d0;
      const cd cols[3] = {d0, dx, dy};
      for (int m = 0; m < 3; ++m) {
        const cd em = std::pow(e, -m);
        for (int q = 0; q < 3; ++q) w(m, q) += (cols[q] * em).real();
      }
    }
    for (int m = 0; m < 3; ++m) w.row(m) *= (m == 2 ? 2.0 : 1.0) / (M * std::pow(r, m));
    // Scale rows so that the determinant is well balanced.
    for (int m = 0; m < 3; ++m) {
      const double nr = w.row(m).norm();
      if (nr > 0) w.row(m) /= nr;
    }
    return w;
  };
  double a = s0, b = s0 + 1e-3 * (1.0 + std::abs(s0));
  double fa = W(a).determinant(), fb = W(b).determinant();
  for (int it = 0; it < 60; ++it) {
    if (fb == fa) break;
    const double c = b - fb * (b - a) / (fb - fa);
    a = b;
    fa = fb;
    b = c;
    fb = W(b).determinant();
    if (!std::isfinite(b)) return false;
    if (std::abs(b - a) < 1e-14 * (1.0 + std::abs(b))) break;
  }
  if (!std::isfinite(b) || std::abs(b - s0) > 0.5 * (1.0 + std::abs(s0))) return false;
  s = b;
  const Eigen::Matrix3d w = W(s);
  Eigen::Matrix2d J;
  J << w(0, 1), w(0, 2), w(1, 1), w(1, 2);
  const Eigen::Vector2d sol = J.colPivHouseholderQr().solve(-Eigen::Vector2d(w(0, 0), w(1, 0)));
  x = sol[0];
  y = sol[1];
  return std::isfinite(x) && std::isfinite(y);
}

namespace {

using Cost = std::function<double(double, double)>;

void checkBox(const Box2& box) {
  if (!(box.x_hi > box.x_lo) || !(box.y_hi > box.y_lo) || !std::isfinite(box.x_lo) ||
      !std::isfinite(box.x_hi) || !std::isfinite(box.y_lo) || !std::isfinite(box.y_hi))
    throw std::invalid_argument("minimiseMaxRe: the box needs finite lo < hi on both axes");
}

// The coarse multi-start grid: g by g values of f over the box, steps hx, hy.
struct CoarseGrid {
  int g = 0;
  double hx = 0.0, hy = 0.0;
  std::vector<double> F;  // F[i * g + j] = f(x_lo + i hx, y_lo + j hy)
};

CoarseGrid sampleGrid(const Cost& f, const Box2& box, int grid, int& evals) {
  CoarseGrid c;
  const int g = c.g = std::max(3, grid);
  c.hx = (box.x_hi - box.x_lo) / (g - 1);
  c.hy = (box.y_hi - box.y_lo) / (g - 1);
  c.F.resize(g * g);
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) c.F[i * g + j] = f(box.x_lo + i * c.hx, box.y_lo + j * c.hy);
  evals += g * g;
  return c;
}

// Whether grid point id is finite and no lower than any of its 8 neighbours.
bool isGridLocalMin(const CoarseGrid& c, int id) {
  const int g = c.g, i = id / g, j = id % g;
  const std::vector<double>& F = c.F;
  bool localMin = std::isfinite(F[id]);
  for (int di = -1; di <= 1 && localMin; ++di)
    for (int dj = -1; dj <= 1; ++dj) {
      const int a = i + di, b = j + dj;
      if (a < 0 || b < 0 || a >= g || b >= g || (di == 0 && dj == 0)) continue;
      if (F[a * g + b] < F[id]) localMin = false;
    }
  return localMin;
}

// Starts: grid local minima (8-neighbourhood), best first; then the best remaining points.
std::vector<int> pickStarts(const CoarseGrid& c, int n) {
  const int g = c.g;
  const std::vector<double>& F = c.F;
  std::vector<int> idx(g * g);
  for (int i = 0; i < g * g; ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return F[a] < F[b]; });
  std::vector<int> starts;
  for (int id : idx) {
    if (static_cast<int>(starts.size()) >= n) break;
    if (isGridLocalMin(c, id)) starts.push_back(id);
  }
  for (int id : idx) {
    if (static_cast<int>(starts.size()) >= n) break;
    if (std::find(starts.begin(), starts.end(), id) == starts.end() && std::isfinite(F[id]))
      starts.push_back(id);
  }
  return starts;
}

// Nelder-Mead from (x0, y0), then restarts with a fresh, smaller simplex until no further
// improvement (NM can stall on the kinks of a max of smooth functions).
Vertex nelderMeadWithRestarts(const Cost& f, double x0, double y0, double hx, double hy, double tx,
                              double ty, int max_evals, int& evals) {
  int e = 0;
  Vertex v = nelderMead(f, x0, y0, 0.5 * hx, 0.5 * hy, tx, ty, max_evals, e);
  double s = 0.05;
  for (int k = 0; k < 8 && e < max_evals; ++k) {
    Vertex w = nelderMead(f, v.x, v.y, s * hx, s * hy, tx, ty, max_evals - e, e);
    if (w.f < v.f - 1e-15) {
      v = w;
    } else {
      s *= 0.1;
    }
  }
  evals += e;
  return v;
}

// Best Nelder-Mead result over the starts picked from the coarse grid.
Vertex multiStart(const Cost& f, const Box2& box, const OptimiseOptions& opt, const CoarseGrid& c,
                  int& evals) {
  Vertex best{box.x_lo, box.y_lo, std::numeric_limits<double>::infinity()};
  const double tx = opt.tol * (box.x_hi - box.x_lo), ty = opt.tol * (box.y_hi - box.y_lo);
  for (int id : pickStarts(c, opt.starts)) {
    const double x0 = box.x_lo + (id / c.g) * c.hx, y0 = box.y_lo + (id % c.g) * c.hy;
    const Vertex v = nelderMeadWithRestarts(f, x0, y0, c.hx, c.hy, tx, ty, opt.max_evals, evals);
    if (v.f < best.f) best = v;
  }
  return best;
}

// A refined candidate and how it was found ("" = none).
struct Candidate {
  Vertex v;
  std::string how;
  double triple_root = std::numeric_limits<double>::quiet_NaN();
};

// Refinement by the structure of the active roots at the Nelder-Mead point. Finite differences
// use steps h times the grid steps (scale_x, scale_y); evaluations are counted into evals.
class RootRefiner {
 public:
  RootRefiner(const MaxReProblem& problem, const Cost& f, double scale_x, double scale_y,
              int& evals)
      : problem_(problem), f_(f), scale_x_(scale_x), scale_y_(scale_y), evals_(evals) {}

  Candidate refine(const Vertex& best) {
    // Active root groups at the Nelder-Mead point: the optimum of a max of smooth real parts
    // sits where several of them tie.
    const std::vector<cd> rs = problem_.roots(best.x, best.y);
    const std::vector<cd> act = activeGroups(rs, std::max(1e-4, 1e-3 * std::abs(best.f)));
    Candidate cand{best, "", std::numeric_limits<double>::quiet_NaN()};
    if (isTripleCluster(rs, best.f)) {
      tripleRoot(rs, cand);
    } else if (act.size() >= 3) {
      cand = {tie3(best, std::vector<cd>(act.begin(), act.begin() + 3)), "tie-3",
              std::numeric_limits<double>::quiet_NaN()};
    } else if (act.size() == 2) {
      tie2(best, std::vector<cd>(act.begin(), act.end()), cand);
    }
    return cand;
  }

 private:
  static constexpr double h = 1e-6;

  // A cluster of three roots (a real one and a pair, or three real) within a small radius of
  // a real point: multiplicity-induced dominancy, solved exactly.
  bool isTripleCluster(const std::vector<cd>& rs, double fbest) const {
    if (!problem_.characteristic || rs.size() < 3) return false;
    const double rad = std::max(std::abs(rs[0] - rs[1]), std::abs(rs[0] - rs[2]));
    return rad < 5e-2 * (1.0 + std::abs(fbest));
  }

  void tripleRoot(const std::vector<cd>& rs, Candidate& cand) {
    double s0 = (rs[0].real() + rs[1].real() + rs[2].real()) / 3.0, s = 0, x = 0, y = 0;
    if (tripleRealRoot(problem_.characteristic, s0, s, x, y)) {
      cand.v = {x, y, f_(x, y)};
      ++evals_;
      cand.triple_root = s;
      cand.how = "triple-root";
    }
  }

  // Real parts of the roots at (x, y) nearest to each of ref (the tracked branches).
  std::vector<double> branches(double x, double y, const std::vector<cd>& ref) const {
    const std::vector<cd> r = problem_.roots(x, y);
    std::vector<double> g2;
    for (const cd& z : ref) g2.push_back(nearest(r, z).real());
    return g2;
  }

  // Three-way tie: Newton on g1 - g2 = 0, g1 - g3 = 0.
  Vertex tie3(const Vertex& best, std::vector<cd> ref) {
    double x = best.x, y = best.y;
    for (int it = 0; it < 20; ++it) {
      const auto g0 = branches(x, y, ref);
      const auto gx = branches(x + h * scale_x_, y, ref);
      const auto gy = branches(x, y + h * scale_y_, ref);
      evals_ += 3;
      const double r1 = g0[0] - g0[1], r2 = g0[0] - g0[2];
      Eigen::Matrix2d J;
      J << ((gx[0] - gx[1]) - r1) / (h * scale_x_), ((gy[0] - gy[1]) - r1) / (h * scale_y_),
          ((gx[0] - gx[2]) - r2) / (h * scale_x_), ((gy[0] - gy[2]) - r2) / (h * scale_y_);
      if (std::abs(J.determinant()) < 1e-300) break;
      const Eigen::Vector2d d = J.partialPivLu().solve(Eigen::Vector2d(r1, r2));
      x -= d[0];
      y -= d[1];
      const std::vector<cd> r = problem_.roots(x, y);
      for (auto& z : ref) z = nearest(r, z);
      if (std::abs(d[0]) < 1e-13 * scale_x_ && std::abs(d[1]) < 1e-13 * scale_y_) break;
    }
    ++evals_;
    return {x, y, f_(x, y)};
  }

  // Projects (x, y) onto the tie curve g1 = g2 by Newton; false if the gradient vanishes.
  bool project(double& x, double& y, const std::vector<cd>& ref) {
    for (int it = 0; it < 12; ++it) {
      const auto g0 = branches(x, y, ref);
      const auto gx = branches(x + h * scale_x_, y, ref);
      const auto gy = branches(x, y + h * scale_y_, ref);
      evals_ += 3;
      const double c = g0[0] - g0[1];
      const double cx = ((gx[0] - gx[1]) - c) / (h * scale_x_);
      const double cy = ((gy[0] - gy[1]) - c) / (h * scale_y_);
      const double nn = cx * cx + cy * cy;
      if (!(nn > 0.0)) return false;
      x -= c * cx / nn;
      y -= c * cy / nn;
      if (std::abs(c) < 1e-14 * (1.0 + std::abs(g0[0]))) break;
    }
    return true;
  }

  // Unit tangent (in scaled coordinates) of the tie curve at (x0, y0); false if degenerate.
  bool tieTangent(double x0, double y0, const std::vector<cd>& ref, double& tx2,
                  double& ty2) const {
    const auto g0 = branches(x0, y0, ref);
    const auto gx = branches(x0 + h * scale_x_, y0, ref);
    const auto gy = branches(x0, y0 + h * scale_y_, ref);
    tx2 = -(((gy[0] - gy[1]) - (g0[0] - g0[1])) / (h * scale_y_));
    ty2 = ((gx[0] - gx[1]) - (g0[0] - g0[1])) / (h * scale_x_);
    const double tn = std::hypot(tx2 / scale_x_, ty2 / scale_y_);
    if (!(tn > 0.0)) return false;
    tx2 /= tn;
    ty2 /= tn;
    return true;
  }

  // Two-way tie: minimise g1 along the tie curve g1 = g2 (golden section in the arc
  // parameter; each trial point is projected back onto the curve by Newton).
  void tie2(const Vertex& best, const std::vector<cd>& ref, Candidate& cand) {
    double x0 = best.x, y0 = best.y, tx2 = 0.0, ty2 = 0.0;
    if (!project(x0, y0, ref) || !tieTangent(x0, y0, ref, tx2, ty2)) return;
    auto phi = [&](double s, double& xs, double& ys) {
      xs = x0 + s * tx2;
      ys = y0 + s * ty2;
      if (!project(xs, ys, ref)) return std::numeric_limits<double>::infinity();
      ++evals_;
      return f_(xs, ys);
    };
    double a = -0.05, b = 0.05, xs, ys;
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - gr * (b - a), d = a + gr * (b - a);
    double fc = phi(c, xs, ys), fd = phi(d, xs, ys);
    for (int it = 0; it < 60 && (b - a) > 1e-11; ++it) {
      if (fc < fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - gr * (b - a);
        fc = phi(c, xs, ys);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + gr * (b - a);
        fd = phi(d, xs, ys);
      }
    }
    const double fm = phi(0.5 * (a + b), xs, ys);
    cand.v = {xs, ys, fm};
    cand.how = "tie-2";
  }

  const MaxReProblem& problem_;
  const Cost& f_;
  double scale_x_, scale_y_;
  int& evals_;
};

// Takes the refined candidate into res when it is better. A triple root is kept when it is
// dominant there (the computed max_re lies within the O(eps^(1/3)) splitting of the cluster,
// 1e-4) and not worse than the Nelder-Mead value (which may sit up to ~1e-6 below it by
// exploiting that splitting). Its value is the root s itself, exact to the solve's accuracy; the
// engine's value at the rounded gains is kept in f_engine.
void acceptRefinement(const Candidate& cand, OptimumResult& res) {
  res.triple_root = cand.triple_root;
  const double ts = res.triple_root;
  if (cand.how == "triple-root" && cand.v.f <= ts + 1e-4 * (1.0 + std::abs(ts)) &&
      ts <= res.f + 1e-6 * (1.0 + std::abs(ts))) {
    res.x = cand.v.x;
    res.y = cand.v.y;
    res.f = ts;
    res.f_engine = cand.v.f;
    res.refinement = "nelder-mead + triple-root";
  } else if (!cand.how.empty() && cand.v.f < res.f) {
    res.x = cand.v.x;
    res.y = cand.v.y;
    res.f = cand.v.f;
    res.refinement = "nelder-mead + " + cand.how;
  } else if (!cand.how.empty()) {
    res.refinement = "nelder-mead (" + cand.how + " did not improve)";
  }
}

}  // namespace

OptimumResult minimiseMaxRe(const MaxReProblem& problem, const Box2& box,
                            const OptimiseOptions& opt) {
  checkBox(box);
  const auto& f_in = problem.f;
  const Cost f = [&f_in](double x, double y) {
    const double v = f_in(x, y);
    return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
  };
  int evals = 0;
  const CoarseGrid grid = sampleGrid(f, box, opt.grid, evals);
  const Vertex best = multiStart(f, box, opt, grid, evals);
  OptimumResult res;
  res.x = best.x;
  res.y = best.y;
  res.f = best.f;
  res.refinement = "nelder-mead";
  if (problem.roots && std::isfinite(best.f)) {
    RootRefiner refiner(problem, f, grid.hx, grid.hy, evals);
    acceptRefinement(refiner.refine(best), res);
    const std::vector<cd> fin = problem.roots(res.x, res.y);
    res.active = activeGroups(fin, 1e-6 * (1.0 + std::abs(res.f)));
  }
  if (!std::isfinite(res.f_engine)) res.f_engine = res.f;
  res.evaluations = evals;
  return res;
}

}  // namespace delay_stability
