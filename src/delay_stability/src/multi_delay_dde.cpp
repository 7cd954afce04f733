// Low-rank multi-delay Chebyshev collocation plus Newton refinement.
// See include/delay_stability/multi_delay_dde.h for the contract.
#include "delay_stability/multi_delay_dde.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "delay_stability/dde_roots.h"
#include "delay_stability/eigenvalues.h"

namespace delay_stability {

namespace {

using cd = std::complex<double>;

// As dde_roots.cpp's chooseNodes: Chebyshev nodes per unit of tau rho, base and limits.
constexpr double kNodesPerTauRho = 0.35;
constexpr int kBaseNodes = 8;
// Fewest nodes of a delay much shorter than the longest.
constexpr int kMinNodes = 4;
constexpr int kChosenMaxNodes = 160;
// Delays closer than this (relative) are one delay.
constexpr double kMergeRel = 1e-14;
// Two node counts agree on a root to this (relative to 1 + |lambda|).
constexpr double kSameRoot = 1e-10;
// A rejected estimate that moved less than this between two node counts persists.
constexpr double kPersist = 1e-6;

std::string shapeOf(const Eigen::MatrixXd& m) {
  std::ostringstream s;
  s << m.rows() << " x " << m.cols();
  return s.str();
}

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

void validateTerm(const DelayTerm& t, std::size_t i, Eigen::Index n) {
  std::ostringstream p;
  p << "MultiDelayDde.terms[" << i << "]";
  const std::string name = p.str();
  if (!std::isfinite(t.tau) || !(t.tau > 0.0)) {
    std::ostringstream m;
    m << name << ".tau = " << t.tau
      << " is not allowed: a delay must be finite and > 0 [s] (an undelayed term belongs in A0)";
    fail(m.str());
  }
  const bool hasA = t.A.size() > 0, hasBC = t.B.size() > 0 || t.C.size() > 0;
  if (hasA && hasBC) fail(name + ": give A, or B and C (A = B C), not both");
  if (!hasA && !hasBC) fail(name + " has no matrix: give A (n x n) or B (n x r) and C (r x n)");
  const std::string nn = std::to_string(n);
  if (hasA && (t.A.rows() != n || t.A.cols() != n))
    fail(name + ".A is " + shapeOf(t.A) + ", must be " + nn + " x " + nn + " (the size of A0)");
  if (hasBC && (t.B.rows() != n || t.C.cols() != n || t.B.cols() != t.C.rows() || t.B.cols() < 1))
    fail(name + ": B is " + shapeOf(t.B) + " and C is " + shapeOf(t.C) + ", must be " + nn +
         " x r and r x " + nn + " with the same r >= 1");
  if (!t.A.allFinite() || !t.B.allFinite() || !t.C.allFinite())
    fail(name + ": the matrix entries must be finite (no NaN or inf)");
}

// The truncated SVD A = (U_r S_r) V_r^T with singular values > rank_tol sigma_max.
void factorise(const Eigen::MatrixXd& A, double rank_tol, DelayBlock& b) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  int r = 0;
  while (r < s.size() && s[r] > 0.0 && s[r] > rank_tol * s[0]) ++r;
  b.B = svd.matrixU().leftCols(r) * s.head(r).asDiagonal();
  b.C = svd.matrixV().leftCols(r).transpose();
  b.A = A;
}

// The prepared system: A0, the merged and factorised delays, the norms of the residual scale.
struct Prepared {
  Eigen::MatrixXd A0;
  std::vector<DelayBlock> blocks;
  double normA0 = 0.0;
  std::vector<double> normA;
};

Prepared prepare(const MultiDelayDde& sys, double rank_tol) {
  Prepared p;
  p.A0 = sys.A0;
  p.blocks = factorDelays(sys, rank_tol);
  p.normA0 = sys.A0.norm();
  for (const DelayBlock& b : p.blocks) p.normA.push_back(b.A.norm());
  return p;
}

// M(lambda) and M'(lambda); false when an entry is not finite (e^{-lambda tau} overflows). Real
// and imaginary parts are formed separately (the A_k are real).
bool characteristicPair(const Prepared& p, cd lambda, Eigen::MatrixXcd& M, Eigen::MatrixXcd* Md) {
  const Eigen::Index n = p.A0.rows();
  thread_local Eigen::MatrixXd re, im, dre, dim;
  re = -p.A0;
  re.diagonal().array() += lambda.real();
  im.setZero(n, n);
  im.diagonal().setConstant(lambda.imag());
  if (Md) {
    dre.setIdentity(n, n);
    dim.setZero(n, n);
  }
  for (const DelayBlock& b : p.blocks) {
    const cd e = std::exp(-lambda * b.tau);
    re -= e.real() * b.A;
    im -= e.imag() * b.A;
    if (Md) {
      dre += (b.tau * e.real()) * b.A;
      dim += (b.tau * e.imag()) * b.A;
    }
  }
  M.resize(n, n);
  M.real() = re;
  M.imag() = im;
  if (Md) {
    Md->resize(n, n);
    Md->real() = dre;
    Md->imag() = dim;
  }
  return M.allFinite() && (!Md || Md->allFinite());
}

// LU with partial pivoting of the small complex characteristic matrix, in place (column major):
// at n ~ 10 Eigen's blocked PartialPivLU and its triangular solves cost several times more.
class SmallLu {
 public:
  // False when a pivot is exactly zero (M singular: lambda is a root exactly).
  bool compute(const Eigen::MatrixXcd& m) {
    a_ = m;
    const int n = static_cast<int>(a_.rows());
    piv_.resize(n);
    inv_.resize(n);
    for (int k = 0; k < n; ++k) {
      int p = k;
      double best = std::abs(a_(k, k).real()) + std::abs(a_(k, k).imag());
      for (int i = k + 1; i < n; ++i) {
        const double v = std::abs(a_(i, k).real()) + std::abs(a_(i, k).imag());
        if (v > best) {
          best = v;
          p = i;
        }
      }
      piv_[k] = p;
      if (best == 0.0) return false;
      if (p != k) a_.row(k).swap(a_.row(p));
      const cd inv = 1.0 / a_(k, k);
      inv_[k] = inv;
      for (int i = k + 1; i < n; ++i) a_(i, k) *= inv;
      for (int j = k + 1; j < n; ++j) {
        const cd akj = a_(k, j);
        if (akj == cd(0.0)) continue;
        cd* cj = &a_(0, j);
        const cd* ck = &a_(0, k);
        for (int i = k + 1; i < n; ++i) cj[i] -= ck[i] * akj;
      }
    }
    return true;
  }
  // x := M^-1 x.
  void solve(cd* x) const {
    const int n = static_cast<int>(a_.rows());
    for (int k = 0; k < n; ++k)
      if (piv_[k] != k) std::swap(x[k], x[piv_[k]]);
    for (int j = 0; j < n; ++j) {  // L (unit lower), column oriented
      const cd xj = x[j];
      const cd* c = &a_(0, j);
      for (int i = j + 1; i < n; ++i) x[i] -= c[i] * xj;
    }
    for (int j = n - 1; j >= 0; --j) {  // U
      x[j] *= inv_[j];
      const cd xj = x[j];
      const cd* c = &a_(0, j);
      for (int i = 0; i < j; ++i) x[i] -= c[i] * xj;
    }
  }
  // x := M^-H x (M = P^T L U, so M^-H = P^T L^-H U^-H).
  void solveAdjoint(cd* x) const {
    const int n = static_cast<int>(a_.rows());
    for (int j = 0; j < n; ++j) {  // U^H y = x: row j of U^H is column j of U, conjugated
      const cd* c = &a_(0, j);
      cd s = x[j];
      for (int i = 0; i < j; ++i) s -= std::conj(c[i]) * x[i];
      x[j] = s * std::conj(inv_[j]);
    }
    for (int j = n - 1; j >= 0; --j) {  // L^H z = y
      const cd* c = &a_(0, j);
      cd s = x[j];
      for (int i = j + 1; i < n; ++i) s -= std::conj(c[i]) * x[i];
      x[j] = s;
    }
    for (int k = n - 1; k >= 0; --k)
      if (piv_[k] != k) std::swap(x[k], x[piv_[k]]);
  }

 private:
  Eigen::MatrixXcd a_;
  std::vector<int> piv_;
  std::vector<cd> inv_;  // 1 / U(k, k)
};

struct Eval {
  cd logDeriv;  // D'(lambda) / D(lambda) = tr(M^-1 M')
  bool singular = false;
  bool ok = true;
};

Eval evaluate(const Prepared& p, cd lambda) {
  Eval r;
  thread_local Eigen::MatrixXcd M, Md;
  thread_local SmallLu lu;
  if (!characteristicPair(p, lambda, M, &Md)) {
    r.ok = false;
    return r;
  }
  if (!lu.compute(M)) {
    r.singular = true;
    return r;
  }
  // tr(M^-1 M') from the columns of M^-1 M'.
  cd tr = 0.0;
  for (Eigen::Index j = 0; j < Md.cols(); ++j) {
    lu.solve(&Md(0, j));
    tr += Md(j, j);
  }
  r.logDeriv = tr;
  r.ok = std::isfinite(r.logDeriv.real()) && std::isfinite(r.logDeriv.imag());
  return r;
}

double residualScale(const Prepared& p, cd lambda) {
  double scale = std::abs(lambda) + p.normA0;
  for (std::size_t k = 0; k < p.blocks.size(); ++k)
    scale += std::abs(std::exp(-lambda * p.blocks[k].tau)) * p.normA[k];
  return scale;
}

// relativeResidual by the SVD (sigma_min exactly, to rounding).
double residualOf(const Prepared& p, cd lambda) {
  Eigen::MatrixXcd M;
  if (!characteristicPair(p, lambda, M, nullptr)) return std::numeric_limits<double>::infinity();
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
  const Eigen::VectorXd& s = svd.singularValues();
  const double scale = residualScale(p, lambda);
  return scale > 0.0 ? s[s.size() - 1] / scale : 0.0;
}

// An upper bound of relativeResidual from one LU of M instead of an SVD (about 20 times
// cheaper): ||M v|| / ||v|| >= sigma_min(M) for every v != 0, with M v formed explicitly; v from
// two steps of inverse iteration on M^H M, v <- M^-1 M^-H v, from a fixed start of varied phases
// (orthogonal to no coordinate direction). Each step multiplies the error of v by
// (sigma_min / sigma_next)^2: at a root, where sigma_min is at rounding level, the bound is
// sigma_min to rounding. So the acceptance test residualBound <= residual_tol never accepts what
// the SVD test rejects. Falls back to the SVD when the LU is exactly singular or overflows.
double residualBound(const Prepared& p, cd lambda) {
  thread_local Eigen::MatrixXcd M;
  thread_local SmallLu lu;
  if (!characteristicPair(p, lambda, M, nullptr)) return std::numeric_limits<double>::infinity();
  const Eigen::Index n = M.rows();
  if (!lu.compute(M)) return residualOf(p, lambda);
  Eigen::VectorXcd v(n);
  for (Eigen::Index i = 0; i < n; ++i)
    v[i] = std::polar(1.0 + 0.1 * static_cast<double>(i % 7), 0.9 + 2.3 * static_cast<double>(i));
  for (int it = 0; it < 2; ++it) {
    lu.solveAdjoint(v.data());
    lu.solve(v.data());
    const double nv = v.norm();
    if (!(nv > 0.0) || !std::isfinite(nv)) return residualOf(p, lambda);
    v /= nv;
  }
  const double scale = residualScale(p, lambda);
  return scale > 0.0 ? (M * v).norm() / scale : 0.0;
}

struct NewtonOutcome {
  cd lambda;
  bool converged = false;
  int steps = 0;
};

// Newton on log D with Maehly deflation of `found` and a multiplicity estimate from the contraction
// of successive steps (linear convergence at a cluster of m roots: ratio (m-1)/m), as in
// dde_roots.cpp.
NewtonOutcome newton(const Prepared& p, cd start, const std::vector<cd>& found, double tol,
                     int max_iter) {
  NewtonOutcome o;
  cd lam = start;
  double prev = std::numeric_limits<double>::infinity(), mult = 1.0;
  for (int it = 0; it < max_iter; ++it) {
    const Eval ev = evaluate(p, lam);
    ++o.steps;
    if (ev.singular) {  // exactly on a root
      o.converged = true;
      break;
    }
    if (!ev.ok) break;
    cd g = ev.logDeriv;
    for (const cd& r : found)
      if (lam != r) g -= 1.0 / (lam - r);
    if (g == cd(0.0) || !std::isfinite(std::abs(g))) break;
    cd step = mult / g;
    const double as = std::abs(step);
    if (it >= 2 && as > 0.2 * prev && as < prev && mult == 1.0) {
      const double m = std::round(1.0 / (1.0 - as / prev));
      if (m >= 2.0 && m <= 4.0) {
        mult = m;
        step *= mult;
      }
    }
    const double lim = 0.5 * (1.0 + std::abs(lam));  // keep wild steps in the region
    if (std::abs(step) > lim) step *= lim / std::abs(step);
    lam -= step;
    if (std::abs(step) <= tol * (1.0 + std::abs(lam))) {
      o.converged = true;
      break;
    }
    if (mult > 1.0 && std::abs(step) >= prev && prev < 1e-4 * (1.0 + std::abs(lam))) {
      o.converged = true;  // stagnation at the conditioning limit of a multiple root
      break;
    }
    prev = std::abs(step);
  }
  o.lambda = lam;
  return o;
}

// The eigenvalues of a collocation matrix (or of A0) without the Schur form (eigenvalues.h).
Eigen::VectorXcd spectrumOf(const Eigen::MatrixXd& m) {
  Eigen::VectorXcd ev;
  if (!eigenvaluesOnly(m, ev)) throw std::runtime_error("eigenvalue computation failed");
  return ev;
}

bool lessByRe(const cd& a, const cd& b) {
  if (a.real() != b.real()) return a.real() > b.real();
  return a.imag() > b.imag();
}

bool near(const std::vector<cd>& set, cd z, double rel) {
  for (const cd& s : set)
    if (std::abs(s - z) <= rel * (1.0 + std::abs(z))) return true;
  return false;
}

// The refined roots of one node count.
struct Level {
  std::vector<cd> found;     // accepted roots, conjugates included
  std::vector<double> res;   // residualBound of each entry of found
  std::vector<cd> rejected;  // estimates whose refinement failed
  int steps = 0;
  int size = 0;
};

// Newton from mu; the root is accepted (with its conjugate) when converged, its residual is small
// and it is new. Returns the root accepted, or NaN.
cd tryRoot(const Prepared& p, cd mu, const MultiDelayOptions& opt, Level& L) {
  const NewtonOutcome o = newton(p, mu, L.found, opt.tol, 60);
  L.steps += o.steps;
  cd lam = o.lambda;
  const double res = o.converged ? residualBound(p, lam) : 0.0;
  if (!o.converged || !(res <= opt.residual_tol) || near(L.found, lam, 1e-8)) {
    L.rejected.push_back(mu);
    return cd(std::nan(""), 0.0);
  }
  if (std::abs(lam.imag()) <= 1e-9 * (1.0 + std::abs(lam))) lam.imag(0.0);
  if (lam.imag() < 0.0) lam = std::conj(lam);
  L.found.push_back(lam);
  L.res.push_back(res);
  if (lam.imag() != 0.0) {
    L.found.push_back(std::conj(lam));
    L.res.push_back(res);
  }
  return lam;
}

// Real part of the count-th rightmost root of `found` (-inf when fewer).
double cutOf(std::vector<cd> found, int count) {
  if (static_cast<int>(found.size()) < count) return -std::numeric_limits<double>::infinity();
  std::sort(found.begin(), found.end(), lessByRe);
  return found[count - 1].real();
}

Level refineLevel(const Prepared& p, const Eigen::MatrixXd& colloc, const MultiDelayOptions& opt) {
  const Eigen::VectorXcd ev = spectrumOf(colloc);
  std::vector<cd> cand;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (ev[i].imag() >= 0.0 && std::isfinite(std::abs(ev[i]))) cand.push_back(ev[i]);
  std::sort(cand.begin(), cand.end(), lessByRe);
  Level L;
  L.size = static_cast<int>(colloc.rows());
  const int want = opt.count + 2;  // margin: refinement may reorder neighbours
  for (const cd& mu : cand) {
    // Enough roots, and every estimate left is clearly left of the count-th root.
    if (static_cast<int>(L.found.size()) >= want &&
        mu.real() < cutOf(L.found, opt.count) - 1e-6 * (1.0 + std::abs(mu)))
      break;
    const cd lam = tryRoot(p, mu, opt, L);
    // A complex estimate of a (near) double real root: its partner from the conjugate.
    if (mu.imag() > 0.0 && lam.imag() == 0.0) tryRoot(p, std::conj(mu), opt, L);
  }
  return L;
}

// The rightmost `count` of a are found in b and those of b in a.
bool sameRightmost(std::vector<cd> a, std::vector<cd> b, int count) {
  std::sort(a.begin(), a.end(), lessByRe);
  std::sort(b.begin(), b.end(), lessByRe);
  const std::size_t k = static_cast<std::size_t>(count);
  if (std::min(a.size(), k) != std::min(b.size(), k) || a.empty()) return false;
  for (std::size_t i = 0; i < std::min(a.size(), k); ++i)
    if (!near(b, a[i], kSameRoot) || !near(a, b[i], kSameRoot)) return false;
  return true;
}

// A rejected estimate of cur right of its count-th root that was rejected at prev too (did not
// move with N) and is no duplicate of a root.
bool persistentRejection(const Level& prev, const Level& cur, int count) {
  const double cut = cutOf(cur.found, count);
  for (const cd& mu : cur.rejected)
    if (mu.real() > cut && near(prev.rejected, mu, kPersist) && !near(cur.found, mu, kPersist))
      return true;
  return false;
}

MultiDelayResult assemble(const Prepared& p, const Level& prev, const Level& cur,
                          const std::vector<int>& N, bool converged, int steps, int count) {
  MultiDelayResult r;
  std::vector<std::pair<cd, double>> keep;  // the roots that survive the change of N, residuals
  for (std::size_t i = 0; i < cur.found.size(); ++i)
    if (near(prev.found, cur.found[i], 1e-8))
      keep.emplace_back(cur.found[i],
                        i < cur.res.size() ? cur.res[i] : residualBound(p, cur.found[i]));
  std::sort(keep.begin(), keep.end(),
            [](const auto& a, const auto& b) { return lessByRe(a.first, b.first); });
  for (const auto& z : keep)
    if (z.first.real() > 1e-9) ++r.unstable;
  if (static_cast<int>(keep.size()) > count) keep.resize(count);
  for (const auto& z : keep) {
    r.roots.push_back(z.first);
    r.residual = std::max(r.residual, z.second);
  }
  r.max_re = keep.empty() ? -std::numeric_limits<double>::infinity() : r.roots.front().real();
  for (const DelayBlock& b : p.blocks) {
    r.delays.push_back(b.tau);
    r.ranks.push_back(static_cast<int>(b.B.cols()));
  }
  r.nodes = N;
  r.nodes_used = N.empty() ? 0 : *std::max_element(N.begin(), N.end());
  r.size = cur.size;
  r.converged = converged && !keep.empty();
  r.rejected = static_cast<int>(cur.rejected.size());
  r.newton_steps = steps;
  return r;
}

void validateOptions(const MultiDelayOptions& o) {
  if (o.count < 1) fail("MultiDelayOptions.count must be >= 1");
  if (o.nodes < 0 || o.nodes > 2000) fail("MultiDelayOptions.nodes: 0 (adapt) or 1..2000");
  if (o.max_nodes < 2 || o.max_nodes > 2000) fail("MultiDelayOptions.max_nodes: 2..2000");
  if (!(o.tol > 0.0) || !std::isfinite(o.tol)) fail("MultiDelayOptions.tol must be > 0, finite");
  if (!(o.rank_tol >= 0.0 && o.rank_tol < 1.0)) fail("MultiDelayOptions.rank_tol: [0, 1)");
  if (!(o.residual_tol > 0.0) || !std::isfinite(o.residual_tol))
    fail("MultiDelayOptions.residual_tol must be > 0, finite");
}

MultiDelayResult noDelayRoots(const Prepared& p, const MultiDelayOptions& opt) {
  const Eigen::VectorXcd ev = spectrumOf(p.A0);
  Level L;
  L.found.assign(ev.data(), ev.data() + ev.size());
  L.size = static_cast<int>(ev.size());
  return assemble(p, L, L, {}, true, 0, opt.count);
}

using MatrixOf = std::function<Eigen::MatrixXd(const std::vector<int>&)>;

// Raises N (all entries together) until the convergence criterion of the header holds.
MultiDelayResult drive(const Prepared& p, const MultiDelayOptions& opt, std::vector<int> N,
                       const MatrixOf& matrixOf) {
  Level prev;
  bool havePrev = false;
  int steps = 0;
  for (;;) {
    Level cur = refineLevel(p, matrixOf(N), opt);
    steps += cur.steps;
    if (havePrev) {
      const bool conv = sameRightmost(prev.found, cur.found, opt.count) &&
                        !persistentRejection(prev, cur, opt.count);
      if (conv || opt.nodes > 0) return assemble(p, prev, cur, N, conv, steps, opt.count);
    }
    // The next node counts (a fixed N gets its one check level beyond max_nodes).
    std::vector<int> next = N;
    for (int& v : next) v = opt.nodes > 0 ? v + v / 4 + 2 : std::min(opt.max_nodes, v + v / 4 + 2);
    if (next == N)  // every N_k at max_nodes: no change of N is left, so not converged
      return assemble(p, havePrev ? prev : cur, cur, N, false, steps, opt.count);
    prev = std::move(cur);
    havePrev = true;
    N = std::move(next);
  }
}

}  // namespace

void validateDde(const MultiDelayDde& sys) {
  const Eigen::Index n = sys.A0.rows();
  if (n < 1 || sys.A0.cols() != n)
    fail("MultiDelayDde.A0 is " + shapeOf(sys.A0) + ", must be square n x n with n >= 1");
  if (!sys.A0.allFinite()) fail("MultiDelayDde.A0: the entries must be finite (no NaN or inf)");
  for (std::size_t i = 0; i < sys.terms.size(); ++i) validateTerm(sys.terms[i], i, n);
}

std::vector<DelayBlock> factorDelays(const MultiDelayDde& sys, double rank_tol) {
  validateDde(sys);
  if (!(rank_tol >= 0.0 && rank_tol < 1.0)) fail("factorDelays: rank_tol must be in [0, 1)");
  std::vector<std::size_t> order(sys.terms.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return sys.terms[a].tau < sys.terms[b].tau;
  });
  std::vector<DelayBlock> out;
  for (std::size_t i = 0; i < order.size();) {
    const DelayTerm& first = sys.terms[order[i]];
    std::size_t j = i + 1;
    Eigen::MatrixXd sum = first.A.size() > 0 ? first.A : Eigen::MatrixXd(first.B * first.C);
    for (; j < order.size() && sys.terms[order[j]].tau - first.tau <= kMergeRel * first.tau; ++j) {
      const DelayTerm& t = sys.terms[order[j]];
      sum += t.A.size() > 0 ? t.A : Eigen::MatrixXd(t.B * t.C);
    }
    DelayBlock b;
    b.tau = first.tau;
    if (j == i + 1 && first.B.size() > 0) {
      b.B = first.B;
      b.C = first.C;
      b.A = sum;
    } else {
      factorise(sum, rank_tol, b);
    }
    if (b.B.cols() > 0) out.push_back(b);
    i = j;
  }
  return out;
}

std::vector<int> chooseMultiNodes(const Eigen::MatrixXd& A0,
                                  const std::vector<DelayBlock>& blocks) {
  const Eigen::Index n = A0.rows();
  Eigen::Index R = 0;
  for (const DelayBlock& b : blocks) R += b.B.cols();
  Eigen::MatrixXd B(n, R), C(R, n);
  Eigen::Index c = 0;
  for (const DelayBlock& b : blocks) {
    B.middleCols(c, b.B.cols()) = b.B;
    C.middleRows(c, b.B.cols()) = b.C;
    c += b.B.cols();
  }
  // rho: the loop bandwidth from the Markov parameters C A0^{j-1} B (see dde_roots.cpp).
  double rho = 0.0;
  Eigen::MatrixXd V = B;
  for (Eigen::Index j = 1; j <= n && R > 0; ++j) {
    const double m = (C * V).norm();
    if (m > 0.0) rho = std::max(rho, std::pow(m, 1.0 / static_cast<double>(j)));
    if (j < n) V = A0 * V;
  }
  // The base scales with the delay (the same node density in theta as the longest delay's);
  // the resolution term 0.35 tau_k rho with the own delay.
  const double tmax = blocks.empty() ? 1.0 : blocks.back().tau;
  std::vector<int> N;
  for (const DelayBlock& b : blocks) {
    const int base = std::max(kMinNodes, static_cast<int>(std::ceil(kBaseNodes * b.tau / tmax)));
    const int k = base + static_cast<int>(std::ceil(kNodesPerTauRho * b.tau * rho));
    N.push_back(std::min(k, kChosenMaxNodes));
  }
  return N;
}

Eigen::MatrixXd lowRankCollocationMatrix(const Eigen::MatrixXd& A0,
                                         const std::vector<DelayBlock>& blocks,
                                         const std::vector<int>& nodes) {
  if (nodes.size() != blocks.size())
    fail("lowRankCollocationMatrix: one node count per delay block is required");
  const Eigen::Index n = A0.rows();
  Eigen::Index m = n;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (nodes[k] < 1) fail("lowRankCollocationMatrix: every node count must be >= 1");
    m += blocks[k].B.cols() * nodes[k];
  }
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m, m);
  M.topLeftCorner(n, n) = A0;
  Eigen::Index off = n;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const DelayBlock& b = blocks[k];
    const Eigen::Index r = b.B.cols();
    const int N = nodes[k];
    const Eigen::MatrixXd& Dx = chebyshevDifferentiation(N);
    const double f = 2.0 / b.tau;                // d/dtheta = (2 / tau) d/dx
    M.block(0, off + (N - 1) * r, n, r) += b.B;  // x' += B_k u_k(-tau_k)
    for (int i = 1; i <= N; ++i) {
      const Eigen::Index row = off + (i - 1) * r;
      M.block(row, 0, r, n) = (f * Dx(i, 0)) * b.C;  // u_k(0) = C_k x
      for (int j = 1; j <= N; ++j)
        M.block(row, off + (j - 1) * r, r, r).diagonal().setConstant(f * Dx(i, j));
    }
    off += r * N;
  }
  return M;
}

namespace {

// Barycentric Lagrange weights l_j(x) of the extremal Chebyshev nodes cos(j pi / N).
Eigen::VectorXd lagrangeAt(int N, double x) {
  const double pi = 3.14159265358979323846;
  Eigen::VectorXd l = Eigen::VectorXd::Zero(N + 1);
  double den = 0.0;
  for (int j = 0; j <= N; ++j) {
    const double xj = std::cos(pi * j / N);
    if (x == xj) {
      l.setZero();
      l[j] = 1.0;
      return l;
    }
    const double w = ((j == 0 || j == N) ? 0.5 : 1.0) * ((j % 2) ? -1.0 : 1.0);
    l[j] = w / (x - xj);
    den += l[j];
  }
  return l / den;
}

Eigen::MatrixXd fullMatrix(const Prepared& p, int N) {
  if (N < 1) fail("fullMultiCollocationMatrix: N must be >= 1");
  const Eigen::Index n = p.A0.rows();
  const double tmax = p.blocks.back().tau;
  const Eigen::MatrixXd& Dx = chebyshevDifferentiation(N);
  const double f = 2.0 / tmax;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n * (N + 1), n * (N + 1));
  M.topLeftCorner(n, n) = p.A0;
  for (const DelayBlock& b : p.blocks) {
    // theta = -tau_k is x = 1 - 2 tau_k / tau_max on [-1, 1].
    const double x = b.tau == tmax ? -1.0 : 1.0 - 2.0 * b.tau / tmax;
    const Eigen::VectorXd l = lagrangeAt(N, x);
    for (int j = 0; j <= N; ++j)
      if (l[j] != 0.0) M.block(0, n * j, n, n) += l[j] * b.A;
  }
  for (int i = 1; i <= N; ++i)
    for (int j = 0; j <= N; ++j) M.block(n * i, n * j, n, n).diagonal().setConstant(f * Dx(i, j));
  return M;
}

}  // namespace

Eigen::MatrixXd fullMultiCollocationMatrix(const MultiDelayDde& sys, int N) {
  const Prepared p = prepare(sys, 1e-12);
  if (p.blocks.empty()) fail("fullMultiCollocationMatrix: the system has no delayed term");
  return fullMatrix(p, N);
}

Eigen::MatrixXcd characteristicMatrix(const MultiDelayDde& sys, std::complex<double> lambda) {
  validateDde(sys);
  Eigen::MatrixXcd M = -sys.A0.cast<cd>();
  M.diagonal().array() += lambda;
  for (const DelayTerm& t : sys.terms) {
    const Eigen::MatrixXd A = t.A.size() > 0 ? t.A : Eigen::MatrixXd(t.B * t.C);
    M -= std::exp(-lambda * t.tau) * A.cast<cd>();
  }
  return M;
}

double relativeResidual(const MultiDelayDde& sys, std::complex<double> lambda) {
  return residualOf(prepare(sys, 1e-12), lambda);
}

MultiDelayResult rightmostRoots(const MultiDelayDde& sys, const MultiDelayOptions& opt) {
  validateOptions(opt);
  const Prepared p = prepare(sys, opt.rank_tol);
  if (p.blocks.empty()) return noDelayRoots(p, opt);
  std::vector<int> N = chooseMultiNodes(p.A0, p.blocks);
  const double tmax = p.blocks.back().tau;
  for (std::size_t k = 0; k < N.size(); ++k)
    N[k] = opt.nodes > 0 ? std::max(kMinNodes,
                                    static_cast<int>(std::ceil(opt.nodes * p.blocks[k].tau / tmax)))
                         : std::min(N[k], opt.max_nodes);
  if (opt.nodes > 0) N.back() = opt.nodes;
  return drive(p, opt, N, [&](const std::vector<int>& Nk) {
    return lowRankCollocationMatrix(p.A0, p.blocks, Nk);
  });
}

MultiDelayResult rightmostRootsFull(const MultiDelayDde& sys, const MultiDelayOptions& opt) {
  validateOptions(opt);
  const Prepared p = prepare(sys, opt.rank_tol);
  if (p.blocks.empty()) return noDelayRoots(p, opt);
  const std::vector<int> Nk = chooseMultiNodes(p.A0, p.blocks);
  const int N0 = opt.nodes > 0 ? opt.nodes : std::min(Nk.back(), opt.max_nodes);
  MultiDelayResult r =
      drive(p, opt, {N0}, [&](const std::vector<int>& N) { return fullMatrix(p, N[0]); });
  r.nodes.assign(p.blocks.size(), r.nodes_used);
  return r;
}

}  // namespace delay_stability
