// Eigenvalues of dense matrices, Eigen's solvers compiled once (src/eigenvalues.cpp) for the
// whole suite: EigenSolver<MatrixXd> and ComplexEigenSolver<MatrixXcd> cost seconds of compile
// time in every translation unit that instantiates them. One solver per matrix size and thread
// is kept, so repeated solves of one size allocate nothing (re-sizing a solver's workspaces
// costs more than a small solve). The values are Eigen's, in Eigen's order, bit for bit.
#pragma once

#include <Eigen/Core>

namespace delay_stability {

// The eigenvalues of m into `out`; false (out unchanged) when Eigen's QR iteration did not
// converge.
bool eigenvalues(const Eigen::MatrixXd& m, Eigen::VectorXcd& out);
bool eigenvalues(const Eigen::MatrixXcd& m, Eigen::VectorXcd& out);

// The eigenvalues of the real square m only, without the Schur form: LAPACK's Householder
// reduction to Hessenberg form (dgehd2) and double-shift QR (dlahqr with WANTT = WANTZ = false),
// transcribed in src/eigenvalues.cpp. Each Francis step updates only the active diagonal block,
// not the whole Schur form as Eigen's RealSchur does: about half of the work of eigenvalues()
// below. The values agree with eigenvalues() to rounding, not bit for bit, and come in their own
// order (conjugate pairs adjacent, positive imaginary part first). False (out unchanged) when
// the QR iteration did not converge or m is not finite. Used by multi_delay_dde.h (both of its
// methods); eigenvalues() stays the solver of the vehicle tools (their outputs are Eigen's).
bool eigenvaluesOnly(const Eigen::MatrixXd& m, Eigen::VectorXcd& out);

// The eigenvalues of m; std::runtime_error when they could not be computed.
Eigen::VectorXcd eigenvaluesOf(const Eigen::MatrixXd& m);

}  // namespace delay_stability
