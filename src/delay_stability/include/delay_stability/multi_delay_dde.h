// Rightmost characteristic roots of linear systems with several discrete delays:
//
//   x'(t) = A_0 x(t) + sum_k A_k x(t - tau_k),   A_k = B_k C_k  (n x r_k times r_k x n)
//   characteristic matrix  M(lambda) = lambda I - A_0 - sum_k e^{-lambda tau_k} A_k
//   characteristic function D(lambda) = det M(lambda)
//
// Method (the rank-one idea of dde_roots.h in general): Chebyshev collocation of the
// infinitesimal generator (Breda, Maset, Vermiglio) on the histories of the delayed signals
// u_k = C_k x only, each on its own interval [-tau_k, 0] with its own N_k + 1 extremal Chebyshev
// nodes; x itself is not collocated. The eigenproblem has size n + sum_k r_k N_k instead of the
// textbook n (N + 1) (fullMultiCollocationMatrix, the reference). Equal delays are merged (their
// A_k summed); A_k is factorised by a truncated SVD unless B_k, C_k are given.
//
// Each collocation estimate is refined by Newton on log D: the step is 1 / (D'/D) with
// D'/D = tr(M^{-1} M'), M' = I + sum_k tau_k e^{-lambda tau_k} A_k, from one LU with partial
// pivoting of M (never D itself, so no over- or underflow of the determinant), with Maehly
// deflation of the roots already found and a multiplicity estimate at clusters.
//
// Spurious-root rule: a refined root is accepted only when Newton converged (step below
// tol (1 + |lambda|)) and its relative residual is <= residual_tol; it is reported only when it
// is also found at the next node count (it survives a change of N). The residual tested is an
// upper bound of relativeResidual from one LU instead of an SVD: ||M v|| / ||v|| >= sigma_min(M)
// for any v, with v from two steps of inverse iteration, so at a root (sigma_min at rounding
// level, far below the next singular value) it equals relativeResidual to rounding, and the test
// never accepts what the SVD test rejects.
//
// The collocation eigenvalues come from eigenvaluesOnly (eigenvalues.h: Hessenberg QR without
// the Schur form), in both methods.
// Collocation estimates that fail are counted in `rejected`.
//
// Convergence criterion: the node counts are raised together, N_k -> N_k + N_k / 4 + 2, until the
// rightmost `count` accepted roots at two successive node counts agree to
// 1e-10 (1 + |lambda|) each, and no rejected estimate right of them persists between the two
// (a failed estimate that does not move with N could be a root Newton cannot reach). When every
// N_k is at max_nodes before that, the result is not converged.
//
// Contract (implemented in src/multi_delay_dde.cpp, tested in test/test_multi_delay_dde.cpp).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <limits>
#include <vector>

namespace delay_stability {

// One delayed term A x(t - tau). Give either A (n x n), or B (n x r) and C (r x n) with A = B C,
// not both.
struct DelayTerm {
  double tau = 0.0;   // delay [s], > 0
  Eigen::MatrixXd A;  // n x n, or empty when B and C are given
  Eigen::MatrixXd B;  // n x r (optional factor)
  Eigen::MatrixXd C;  // r x n (optional factor)
};

struct MultiDelayDde {
  Eigen::MatrixXd A0;            // n x n, undelayed part
  std::vector<DelayTerm> terms;  // any number (none: the eigenvalues of A0)
};

struct MultiDelayOptions {
  int count = 6;               // how many rightmost roots to return
  int nodes = 0;               // N of the longest delay, max(4, ceil(nodes tau_k / tau_max)) of
                               // the others, then one check level; 0 chooses and adapts
  int max_nodes = 200;         // adaptive limit of every N_k
  double tol = 1e-10;          // Newton tolerance on |lambda| change (relative to 1 + |lambda|)
  double rank_tol = 1e-12;     // numerical rank: singular values > rank_tol * sigma_max(A_k)
  double residual_tol = 1e-9;  // largest residual (bound of relativeResidual) of an accepted root
};

// A merged delay with its factorisation (after factorDelays).
struct DelayBlock {
  double tau = 0.0;   // [s]
  Eigen::MatrixXd A;  // n x n, B C
  Eigen::MatrixXd B;  // n x r
  Eigen::MatrixXd C;  // r x n (orthonormal rows when found by SVD)
};

struct MultiDelayResult {
  std::vector<std::complex<double>> roots;  // sorted by real part, largest first
  double max_re = 0.0;                      // real part of the rightmost root
  int nodes_used = 0;                       // largest N_k of the collocation that was used
  std::vector<double> delays;               // the distinct delays [s] (merged), ascending
  std::vector<int> nodes;                   // N_k per entry of `delays`
  std::vector<int> ranks;                   // r_k used per entry of `delays`
  int size = 0;                             // eigenproblem size n + sum r_k N_k (full: n(N+1))
  double residual = 0.0;   // largest residual bound (>= relativeResidual, equal to rounding at a
                           // root) of the returned roots
  bool converged = false;  // convergence criterion met
  int unstable = 0;        // accepted roots with Re > 1e-9
  int rejected = 0;        // collocation estimates rejected at the last node count
  int newton_steps = 0;    // total Newton steps spent (diagnostics)
};

// Validates, merges delays equal to 1e-14 relative, and factorises each (given factors are kept
// for a single term; merged or unfactorised terms by SVD with opt.rank_tol). Terms of rank 0 are
// dropped. Ascending in tau. Throws std::invalid_argument naming what is wrong.
std::vector<DelayBlock> factorDelays(const MultiDelayDde& sys, double rank_tol = 1e-12);

// Rightmost roots by the low-rank collocation. Throws std::invalid_argument on bad input.
MultiDelayResult rightmostRoots(const MultiDelayDde& sys,
                                const MultiDelayOptions& opt = MultiDelayOptions());

// The textbook method end to end (reference): eigenvalues of fullMultiCollocationMatrix with N
// chosen and raised the same way (N of the longest delay), the same Newton refinement,
// spurious-root rule and convergence criterion.
MultiDelayResult rightmostRootsFull(const MultiDelayDde& sys,
                                    const MultiDelayOptions& opt = MultiDelayOptions());

// The (n + sum r_k N_k) square collocation matrix: state [x; u_1(theta^1_1..N_1); ...], nodes
// theta^k_j = tau_k / 2 (cos(j pi / N_k) - 1) (theta^k_0 = 0 carries u_k = C_k x, theta^k_N =
// -tau_k is the delayed value). nodes.size() == blocks.size(), each >= 1.
Eigen::MatrixXd lowRankCollocationMatrix(const Eigen::MatrixXd& A0,
                                         const std::vector<DelayBlock>& blocks,
                                         const std::vector<int>& nodes);

// The textbook n (N + 1) collocation of the whole state on [-tau_max, 0] (N + 1 Chebyshev nodes);
// x(-tau_k) by barycentric Lagrange interpolation of the nodal values.
Eigen::MatrixXd fullMultiCollocationMatrix(const MultiDelayDde& sys, int N);

// M(lambda) = lambda I - A_0 - sum_k e^{-lambda tau_k} A_k (validates sys).
Eigen::MatrixXcd characteristicMatrix(const MultiDelayDde& sys, std::complex<double> lambda);

// Relative residual (backward error) of lambda as a root:
//   sigma_min(M(lambda)) / (|lambda| + ||A_0||_F + sum_k |e^{-lambda tau_k}| ||A_k||_F),
// 0 exactly at a root; the relative perturbation of the coefficients that makes lambda a root.
double relativeResidual(const MultiDelayDde& sys, std::complex<double> lambda);

// Chosen node counts N_k (per entry of blocks, ascending tau):
//   N_k = max(4, ceil(8 tau_k / tau_max)) + ceil(0.35 tau_k rho), at most 160,
// rho = max_j ||C A_0^{j-1} B||_F^{1/j} (j <= n) of the stacked factors: the loop bandwidth from
// the Markov parameters. The base 8 of the longest delay is scaled down for the shorter ones (the
// same node density in theta); for one delay this is dde_roots.h's chooseNodes.
std::vector<int> chooseMultiNodes(const Eigen::MatrixXd& A0, const std::vector<DelayBlock>& blocks);

// Throws std::invalid_argument naming what is wrong (shapes, tau <= 0, non-finite entries).
void validateDde(const MultiDelayDde& sys);

}  // namespace delay_stability
