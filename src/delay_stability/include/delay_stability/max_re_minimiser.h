// Minimisation of the rightmost real part of a spectrum over two parameters (a non-smooth
// min-max): coarse grid, Nelder-Mead with restarts, then a refinement by the structure of the
// active roots (a triple real root of an affine characteristic function, or a tie of root groups).
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace delay_stability {

// A point of a two-parameter minimisation and its value.
struct Vertex {
  double x, y, f;
};

// Nelder-Mead (standard coefficients) on f from (x0, y0) with initial steps hx, hy; stops when
// the simplex spans at most tol_x by tol_y or after max_evals evaluations of f (counted into
// evals). Returns the best vertex.
Vertex nelderMead(const std::function<double(double, double)>& f, double x0, double y0, double hx,
                  double hy, double tol_x, double tol_y, int max_evals, int& evals);

struct Box2 {
  double x_lo, x_hi, y_lo, y_hi;
};

struct OptimumResult {
  double x = 0.0, y = 0.0;  // minimiser
  double f = 0.0;           // minimum value (the triple root s when refinement found one)
  double f_engine = std::numeric_limits<double>::quiet_NaN();  // f(x, y) as computed
  int evaluations = 0;
  std::string refinement;  // what the final refinement did ("nelder-mead", "tie-2", ...)
  std::vector<std::complex<double>> active;  // roots within 1e-6 of max_re at the optimum
  double triple_root = std::numeric_limits<double>::quiet_NaN();  // s of D = D' = D'' = 0
};

struct OptimiseOptions {
  int grid = 17;         // coarse multi-start grid per axis
  int starts = 5;        // best grid points started from
  double tol = 1e-10;    // Nelder-Mead size tolerance relative to the box
  int max_evals = 6000;  // per start
};

// The cost and, optionally, what the refinement uses.
struct MaxReProblem {
  std::function<double(double, double)> f;  // rightmost real part at (x, y); +inf if undefined
  // Rightmost roots at (x, y) (for the tie-following refinement).
  std::function<std::vector<std::complex<double>>(double, double)> roots;
  // D(lambda; x, y), which must be affine in (x, y) (true for the gains of a rank-one loop:
  // D = det(lambda I - A) - e^{-lambda tau} k^T adj(lambda I - A) b is linear in k). Used to
  // solve for a triple real root (multiplicity-induced dominancy) exactly.
  std::function<std::complex<double>(double, double, std::complex<double>)> characteristic;
};

// Minimises f over the box: coarse grid, Nelder-Mead with restarts from the best grid minima,
// then a refinement by the structure of the active roots at the Nelder-Mead point (a triple
// real root, or a tie of two or three root groups); a refined point is kept only if f is
// lower there. The result may leave the box slightly when the optimum lies outside.
OptimumResult minimiseMaxRe(const MaxReProblem& problem, const Box2& box,
                            const OptimiseOptions& opt = {});

// Triple real root of an affine D(lambda; x, y) near s0: solves D = D' = D'' = 0 for (s, x, y)
// (derivatives by Cauchy integrals). Returns false if it does not converge.
bool tripleRealRoot(
    const std::function<std::complex<double>(double, double, std::complex<double>)>& D, double s0,
    double& s, double& x, double& y);

}  // namespace delay_stability
