// The one translation unit that instantiates Eigen's eigenvalue solvers (see eigenvalues.h).
#include "delay_stability/eigenvalues.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace delay_stability {
namespace {

// The solver of this thread for matrices of m's size.
template <typename Solver, typename Matrix>
bool solve(const Matrix& m, Eigen::VectorXcd& out) {
  thread_local std::map<Eigen::Index, Solver> solvers;
  Solver& es = solvers[m.rows()];
  es.compute(m, false);
  if (es.info() != Eigen::Success) return false;
  out = es.eigenvalues();
  return true;
}

// ---- Eigenvalues only: LAPACK's dgehd2 and dlahqr with WANTT = WANTZ = false ----
// A transcription of the reference LAPACK 3.11 routines dgehd2 (Householder reduction to
// Hessenberg form), dlahqr (double-shift QR of an upper Hessenberg matrix), dlarfg (Householder
// reflector), dlapy2 and dlanv2 (eigenvalues of a 2 x 2 block), restricted to what the
// eigenvalues need: each Francis step touches only the active block H(l:i, l:i), never the rest
// of the Schur form, and no transformation is accumulated. Indices are 0-based here; matrices
// are column major with leading dimension ld.

constexpr double kUlp = std::numeric_limits<double>::epsilon();  // dlamch('P') = eps * base / 2
constexpr double kSafMin = std::numeric_limits<double>::min();   // dlamch('S')

double signOf(double a, double b) { return b >= 0.0 ? std::abs(a) : -std::abs(a); }

// ||x||_2 of len entries with stride inc (dnrm2): the plain sum of squares, rescaled only when it
// may have under- or overflowed.
double norm2(const double* x, int len, int inc) {
  double ss = 0.0;
  for (int i = 0; i < len; ++i) ss += x[i * inc] * x[i * inc];
  if (ss > 1e-280 && ss < 1e280) return std::sqrt(ss);
  double amax = 0.0;
  for (int i = 0; i < len; ++i) amax = std::max(amax, std::abs(x[i * inc]));
  if (amax == 0.0 || !std::isfinite(amax)) return amax;
  ss = 0.0;
  for (int i = 0; i < len; ++i) ss += (x[i * inc] / amax) * (x[i * inc] / amax);
  return amax * std::sqrt(ss);
}

// dlapy2: sqrt(a^2 + b^2) without unnecessary over- or underflow.
double pythag(double a, double b) {
  const double x = std::abs(a), y = std::abs(b);
  const double w = std::max(x, y), z = std::min(x, y);
  if (z == 0.0) return w;
  const double q = z / w;
  return w * std::sqrt(1.0 + q * q);
}

// dlarfg: the reflector I - tau (1; v)(1; v)^T that maps (alpha; x) to (beta; 0). On return
// alpha = beta and x (len - 1 entries, stride inc) holds v; tau is returned.
double householder(int len, double& alpha, double* x, int inc) {
  if (len <= 1) return 0.0;
  double xnorm = norm2(x, len - 1, inc);
  if (xnorm == 0.0) return 0.0;
  double beta = -signOf(pythag(alpha, xnorm), alpha);
  const double safmin = kSafMin / (0.5 * kUlp);  // dlamch('S') / dlamch('E')
  int knt = 0;
  if (std::abs(beta) < safmin) {  // xnorm, beta may be inaccurate: scale x and recompute
    const double rsafmn = 1.0 / safmin;
    do {
      ++knt;
      for (int i = 0; i < len - 1; ++i) x[i * inc] *= rsafmn;
      beta *= rsafmn;
      alpha *= rsafmn;
    } while (std::abs(beta) < safmin && knt < 20);
    xnorm = norm2(x, len - 1, inc);
    beta = -signOf(pythag(alpha, xnorm), alpha);
  }
  const double tau = (beta - alpha) / beta;
  const double sc = 1.0 / (alpha - beta);
  for (int i = 0; i < len - 1; ++i) x[i * inc] *= sc;
  for (int j = 0; j < knt; ++j) beta *= safmin;
  alpha = beta;
  return tau;
}

// householder() for the 2- and 3-vectors of the QR sweep: the same reflector without the scaled
// norm when nothing can under- or overflow (the common case).
inline double householderSmall(int n, double* v) {
  const double ss = v[1] * v[1] + (n == 3 ? v[2] * v[2] : 0.0);
  const double t = v[0] * v[0] + ss;
  if (!(ss > 1e-280 && t < 1e280)) return householder(n, v[0], v + 1, 1);
  const double beta = -signOf(std::sqrt(t), v[0]);
  const double tau = (beta - v[0]) / beta;
  const double sc = 1.0 / (v[0] - beta);
  v[1] *= sc;
  if (n == 3) v[2] *= sc;
  v[0] = beta;
  return tau;
}

// dgehd2: reduces the n x n column-major a (leading dimension ld) to upper Hessenberg form by
// Householder similarities in place (the reflectors are not kept: entries below the subdiagonal
// are left as rubbish). w: workspace of 2 n entries.
void reduceToHessenberg(double* a, Eigen::Index ld, int n, double* w) {
  using Stride = Eigen::OuterStride<>;
  Eigen::Map<Eigen::MatrixXd, 0, Stride> A(a, n, n, Stride(ld));
  Eigen::Map<Eigen::VectorXd> work(w, 2 * n);
  for (int k = 0; k + 2 < n; ++k) {
    // The reflector of A(k+1:n, k): v = (1; A(k+2:n, k)).
    const int len = n - k - 1;
    const double tau = householder(len, A(k + 1, k), &A(k + 2, k), 1);
    if (tau == 0.0) continue;
    auto v = work.head(len);
    auto t = work.segment(len, n);
    v[0] = 1.0;
    v.tail(len - 1) = A.col(k).tail(len - 1);
    // From the right to A(0:n, k+1:n), then from the left to A(k+1:n, k+1:n).
    auto R = A.rightCols(len);
    t.noalias() = R * v;
    R.noalias() -= (tau * t) * v.transpose();
    auto L = A.bottomRightCorner(len, len);
    auto u = t.head(len);
    u.noalias() = L.transpose() * v;
    L.noalias() -= (tau * v) * u.transpose();
  }
}

// dlanv2 without the rotation: the eigenvalues of [[a, b], [c, d]] in standardised form.
void eigenvalues2x2(double a, double b, double c, double d, std::complex<double>& e1,
                    std::complex<double>& e2) {
  const double multpl = 4.0;
  const double eps = kUlp;
  const double safmn2 =
      std::pow(2.0, static_cast<int>(std::log(kSafMin / eps) / std::log(2.0) / 2.0));
  const double safmx2 = 1.0 / safmn2;
  if (c == 0.0) {
  } else if (b == 0.0) {  // swap rows and columns
    std::swap(a, d);
    b = -c;
    c = 0.0;
  } else if ((a - d) == 0.0 && signOf(1.0, b) != signOf(1.0, c)) {
  } else {
    double temp = a - d;
    double p = 0.5 * temp;
    const double bcmax = std::max(std::abs(b), std::abs(c));
    const double bcmis = std::min(std::abs(b), std::abs(c)) * signOf(1.0, b) * signOf(1.0, c);
    double scale = std::max(std::abs(p), bcmax);
    double z = (p / scale) * p + (bcmax / scale) * bcmis;
    if (z >= multpl * eps) {  // real eigenvalues
      z = p + signOf(std::sqrt(scale) * std::sqrt(z), p);
      a = d + z;
      d = d - (bcmax / z) * bcmis;
      b = b - c;
      c = 0.0;
    } else {  // complex, or real (almost) equal eigenvalues: make the diagonal equal
      int count = 0;
      double sigma = b + c;
      for (;;) {
        ++count;
        scale = std::max(std::abs(temp), std::abs(sigma));
        if (scale >= safmx2) {
          sigma *= safmn2;
          temp *= safmn2;
          if (count <= 20) continue;
        }
        if (scale <= safmn2) {
          sigma *= safmx2;
          temp *= safmx2;
          if (count <= 20) continue;
        }
        break;
      }
      p = 0.5 * temp;
      double tau = pythag(sigma, temp);
      const double cs = std::sqrt(0.5 * (1.0 + std::abs(sigma) / tau));
      const double sn = -(p / (tau * cs)) * signOf(1.0, sigma);
      const double aa = a * cs + b * sn, bb = -a * sn + b * cs;
      const double cc = c * cs + d * sn, dd = -c * sn + d * cs;
      a = aa * cs + cc * sn;
      b = bb * cs + dd * sn;
      c = -aa * sn + cc * cs;
      d = -bb * sn + dd * cs;
      temp = 0.5 * (a + d);
      a = temp;
      d = temp;
      if (c != 0.0) {
        if (b != 0.0) {
          if (signOf(1.0, b) == signOf(1.0, c)) {  // real eigenvalues
            const double sab = std::sqrt(std::abs(b)), sac = std::sqrt(std::abs(c));
            p = signOf(sab * sac, c);
            a = temp + p;
            d = temp - p;
            b = b - c;
            c = 0.0;
          }
        } else {
          b = -c;
          c = 0.0;
        }
      }
    }
  }
  double im = 0.0;
  if (c != 0.0) im = std::sqrt(std::abs(b)) * std::sqrt(std::abs(c));
  e1 = std::complex<double>(a, im);
  e2 = std::complex<double>(d, -im);
}

// The upper Hessenberg matrix of dlahqr, column major (0-based indices).
struct Hess {
  double* h;
  Eigen::Index ld;
  double& operator()(int i, int j) const { return h[i + j * ld]; }
};

// dlahqr's search for a single small subdiagonal element in rows l+1..i (Ahues & Tisseur's
// conservative deflation criterion): the row k where the active block starts (l if none).
int smallSubdiagonal(const Hess& H, int l, int i, int ilo, int ihi, double smlnum) {
  int k;
  for (k = i; k > l; --k) {
    if (std::abs(H(k, k - 1)) <= smlnum) break;
    double tst = std::abs(H(k - 1, k - 1)) + std::abs(H(k, k));
    if (tst == 0.0) {
      if (k - 2 >= ilo) tst += std::abs(H(k - 1, k - 2));
      if (k + 1 <= ihi) tst += std::abs(H(k + 1, k));
    }
    if (std::abs(H(k, k - 1)) <= kUlp * tst) {
      const double ab = std::max(std::abs(H(k, k - 1)), std::abs(H(k - 1, k)));
      const double ba = std::min(std::abs(H(k, k - 1)), std::abs(H(k - 1, k)));
      const double aa = std::max(std::abs(H(k, k)), std::abs(H(k - 1, k - 1) - H(k, k)));
      const double bb = std::min(std::abs(H(k, k)), std::abs(H(k - 1, k - 1) - H(k, k)));
      const double s = aa + ab;
      if (ba * (ab / s) <= std::max(smlnum, kUlp * (bb * (aa / s)))) break;
    }
  }
  return k;
}

// dlahqr's shifts of the active block l..i: rt = (rt1r, rt1i, rt2r, rt2i); exceptional shifts
// at every kexsh-th iteration without deflation.
void francisShifts(const Hess& H, int l, int i, int kdefl, double rt[4]) {
  const double dat1 = 0.75, dat2 = -0.4375;
  const int kexsh = 10;
  double h11, h12, h21, h22;
  if (kdefl % (2 * kexsh) == 0) {  // exceptional shift
    const double s = std::abs(H(i, i - 1)) + std::abs(H(i - 1, i - 2));
    h11 = dat1 * s + H(i, i);
    h12 = dat2 * s;
    h21 = s;
    h22 = h11;
  } else if (kdefl % kexsh == 0) {  // exceptional shift
    const double s = std::abs(H(l + 1, l)) + std::abs(H(l + 2, l + 1));
    h11 = dat1 * s + H(l, l);
    h12 = dat2 * s;
    h21 = s;
    h22 = h11;
  } else {  // Francis' double shift
    h11 = H(i - 1, i - 1);
    h21 = H(i, i - 1);
    h12 = H(i - 1, i);
    h22 = H(i, i);
  }
  const double s = std::abs(h11) + std::abs(h12) + std::abs(h21) + std::abs(h22);
  if (s == 0.0) {
    rt[0] = rt[1] = rt[2] = rt[3] = 0.0;
    return;
  }
  h11 /= s;
  h21 /= s;
  h12 /= s;
  h22 /= s;
  const double tr = (h11 + h22) / 2.0;
  const double det = (h11 - tr) * (h22 - tr) - h12 * h21;
  const double rtdisc = std::sqrt(std::abs(det));
  if (det >= 0.0) {  // complex conjugate shifts
    rt[0] = rt[2] = tr * s;
    rt[1] = rtdisc * s;
    rt[3] = -rt[1];
    return;
  }
  // Real shifts (use only one of them).
  const double r1 = tr + rtdisc, r2 = tr - rtdisc;
  rt[0] = rt[2] = (std::abs(r1 - h22) <= std::abs(r2 - h22) ? r1 : r2) * s;
  rt[1] = rt[3] = 0.0;
}

// dlahqr's search for two consecutive small subdiagonal elements: the row m where the
// double-shift sweep starts, and its first reflector vector v.
int sweepStart(const Hess& H, int l, int i, const double rt[4], double v[3]) {
  int m;
  for (m = i - 2; m >= l; --m) {
    double h21s = H(m + 1, m);
    double sc = std::abs(H(m, m) - rt[2]) + std::abs(rt[3]) + std::abs(h21s);
    h21s = H(m + 1, m) / sc;
    v[0] = h21s * H(m, m + 1) + (H(m, m) - rt[0]) * ((H(m, m) - rt[2]) / sc) - rt[1] * (rt[3] / sc);
    v[1] = h21s * (H(m, m) + H(m + 1, m + 1) - rt[0] - rt[2]);
    v[2] = h21s * H(m + 2, m + 1);
    sc = std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]);
    v[0] /= sc;
    v[1] /= sc;
    v[2] /= sc;
    if (m == l) break;
    const double h00 = std::abs(H(m, m - 1)) * (std::abs(v[1]) + std::abs(v[2]));
    const double h01 = kUlp * std::abs(v[0]) *
                       (std::abs(H(m - 1, m - 1)) + std::abs(H(m, m)) + std::abs(H(m + 1, m + 1)));
    if (h00 <= h01) break;
  }
  return m;
}

// dlahqr's double-shift QR sweep over rows and columns m..i of the active block l..i: only that
// block is updated (WANTT false: i1 = l, i2 = i).
void francisSweep(const Hess& H, int l, int m, int i, double v[3]) {
  const int i1 = l, i2 = i;
  for (int k = m; k <= i - 1; ++k) {
    const int nr = std::min(3, i - k + 1);
    if (k > m)
      for (int q = 0; q < nr; ++q) v[q] = H(k + q, k - 1);
    const double t1 = householderSmall(nr, v);
    if (k > m) {
      H(k, k - 1) = v[0];
      H(k + 1, k - 1) = 0.0;
      if (k < i - 1) H(k + 2, k - 1) = 0.0;
    } else if (m > l) {
      // Instead of H(k, k-1) = -H(k, k-1), to avoid a bug when v(2) and v(3) underflow.
      H(k, k - 1) *= (1.0 - t1);
    }
    const double v2 = v[1], t2 = t1 * v2;
    double* c0 = &H(0, k);
    double* c1 = &H(0, k + 1);
    if (nr == 3) {
      const double v3 = v[2], t3 = t1 * v3;
      for (int j = k; j <= i2; ++j) {
        const double sum = H(k, j) + v2 * H(k + 1, j) + v3 * H(k + 2, j);
        H(k, j) -= sum * t1;
        H(k + 1, j) -= sum * t2;
        H(k + 2, j) -= sum * t3;
      }
      double* c2 = &H(0, k + 2);
      for (int j = i1, jmax = std::min(k + 3, i); j <= jmax; ++j) {
        const double sum = c0[j] + v2 * c1[j] + v3 * c2[j];
        c0[j] -= sum * t1;
        c1[j] -= sum * t2;
        c2[j] -= sum * t3;
      }
    } else if (nr == 2) {
      for (int j = k; j <= i2; ++j) {
        const double sum = H(k, j) + v2 * H(k + 1, j);
        H(k, j) -= sum * t1;
        H(k + 1, j) -= sum * t2;
      }
      for (int j = i1; j <= i; ++j) {
        const double sum = c0[j] + v2 * c1[j];
        c0[j] -= sum * t1;
        c1[j] -= sum * t2;
      }
    }
  }
}

// dlahqr (WANTT = WANTZ = false) on the upper Hessenberg h (n x n, entries below the
// subdiagonal ignored). False when the iteration did not converge.
bool hessenbergEigenvalues(double* h, Eigen::Index ld, int n, std::complex<double>* w) {
  const Hess H{h, ld};
  if (n == 0) return true;
  if (n == 1) {
    w[0] = H(0, 0);
    return true;
  }
  for (int j = 0; j < n; ++j)  // clear out the trash
    for (int i = j + 2; i < n; ++i) H(i, j) = 0.0;
  const int ilo = 0, ihi = n - 1;
  const double smlnum = kSafMin * (static_cast<double>(ihi - ilo + 1) / kUlp);
  const int itmax = 30 * std::max(10, ihi - ilo + 1);
  int kdefl = 0;
  for (int i = ihi; i >= ilo;) {
    int l = ilo;
    bool split = false;
    for (int its = 0; its <= itmax; ++its) {
      l = smallSubdiagonal(H, l, i, ilo, ihi, smlnum);
      if (l > ilo) H(l, l - 1) = 0.0;  // H(l, l-1) is negligible
      if (l >= i - 1) {                // a block of order 1 or 2 has split off
        split = true;
        break;
      }
      ++kdefl;
      double rt[4], v[3];
      francisShifts(H, l, i, kdefl, rt);
      const int m = sweepStart(H, l, i, rt, v);
      francisSweep(H, l, m, i, v);
    }
    if (!split) return false;  // no convergence in itmax iterations
    if (l == i)                // one eigenvalue has converged
      w[i] = H(i, i);
    else  // a pair (l == i - 1)
      eigenvalues2x2(H(i - 1, i - 1), H(i - 1, i), H(i, i - 1), H(i, i), w[i - 1], w[i]);
    kdefl = 0;
    i = l - 1;
  }
  return true;
}

}  // namespace

bool eigenvaluesOnly(const Eigen::MatrixXd& m, Eigen::VectorXcd& out) {
  if (m.rows() != m.cols())
    throw std::invalid_argument("eigenvaluesOnly: the matrix must be square");
  if (!m.allFinite()) return false;
  const Eigen::Index n = m.rows();
  Eigen::VectorXcd w(n);
  thread_local Eigen::MatrixXd h;
  thread_local Eigen::VectorXd work;
  h = m;
  work.resize(2 * n);
  reduceToHessenberg(h.data(), h.outerStride(), static_cast<int>(n), work.data());
  if (!hessenbergEigenvalues(h.data(), h.outerStride(), static_cast<int>(n), w.data()))
    return false;
  out = w;
  return true;
}

bool eigenvalues(const Eigen::MatrixXd& m, Eigen::VectorXcd& out) {
  return solve<Eigen::EigenSolver<Eigen::MatrixXd>>(m, out);
}

bool eigenvalues(const Eigen::MatrixXcd& m, Eigen::VectorXcd& out) {
  return solve<Eigen::ComplexEigenSolver<Eigen::MatrixXcd>>(m, out);
}

Eigen::VectorXcd eigenvaluesOf(const Eigen::MatrixXd& m) {
  Eigen::VectorXcd ev;
  if (!eigenvalues(m, ev)) throw std::runtime_error("eigenvalue computation failed");
  return ev;
}

}  // namespace delay_stability
