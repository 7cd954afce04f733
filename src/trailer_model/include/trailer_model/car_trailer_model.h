// Nonlinear single-track car-trailer model of paper 000, eqs. (1)-(14), and its linearisation
// about straight motion (Appendix: M, D, B; state order of eq. 18).
//
// Conventions (ISO 8855 / REP 103): x forward, y left, z up; angles positive counter-clockwise
// seen from above; delta > 0 steers to the left. V is the signed longitudinal speed of the car:
// V < 0 is reversing. The model is singular at V = 0 (CarTrailerModel rejects it).
#pragma once

#include <Eigen/Core>

#include "trailer_model/car_trailer_params.h"

namespace trailer_model {

// Full nonlinear state, the order of the plant's state message.
enum StateIndex : int { kX = 0, kY, kPsi1, kPsi2, kSigma1, kSigma2, kSigma3, kStateSize };
using State = Eigen::Matrix<double, kStateSize, 1>;

// Linearised state of eq. (18): x = [sigma1, sigma2, sigma3, Y, psi1, psi2].
enum LinearIndex : int { kLSigma1 = 0, kLSigma2, kLSigma3, kLY, kLPsi1, kLPsi2, kLinearSize };
using LinearState = Eigen::Matrix<double, kLinearSize, 1>;
using LinearMatrix = Eigen::Matrix<double, kLinearSize, kLinearSize>;

LinearState toLinearState(const State& x);
// X (and anything not in eq. 18) is taken from `X` [m].
State fromLinearState(const LinearState& xl, double X = 0.0);

double sgn(double v);  // -1, 0 or +1

// Lateral tyre forces of eq. (13) and side-slip angles of eq. (14).
struct TyreForces {
  double alpha_F, alpha_R, alpha_T;  // side-slip angles [rad]
  double F_F, F_R, F_T;              // lateral forces, wheel frames [N]
};

// Matrices of the linearisation about straight motion at speed V (Appendix of paper 000).
struct Linearisation {
  LinearMatrix M;  // mass matrix
  LinearMatrix D;  // stiffness/damping matrix
  LinearMatrix B;  // input matrix as printed (columns 4-6 carry C_F, C_F e_f), times sgn V
  LinearMatrix K;  // gain matrix as printed (diag(0,0,0,-P_Y,-P_psi1,-P_psi2))
  LinearMatrix A;  // A = M^-1 D
  LinearState b;   // steering input vector: x' = A x + b delta, b = M^-1 [C_F, C_F e_f, 0..] sgnV
  LinearState b_raw;  // [C_F, C_F e_f, 0, 0, 0, 0] sgn V (before M^-1)
};

class CarTrailerModel {
 public:
  // Validates p (ParamError naming the key).
  explicit CarTrailerModel(const CarTrailerParams& p);

  const CarTrailerParams& params() const { return p_; }

  // Tyre side-slip angles and forces, eqs. (13)-(14) exactly as printed, every sgn included.
  TyreForces tyreForces(const State& x, double delta, double V) const;

  // Right-hand side of eq. (12): dx/dt for steering angle delta [rad] and speed V [m/s].
  // V must be non-zero (not checked here: this is the integrator's hot path).
  State derivative(const State& x, double delta, double V) const;
  // The same with cos_delta = std::cos(delta) given (an integrator holds delta over a step and
  // computes it once; the result is bit for bit that of the overload above).
  State derivative(const State& x, double delta, double cos_delta, double V) const;

  // Linearisation about straight motion; P = (P_Y, P_psi1, P_psi2) only fills K.
  // Throws ParamError when V is zero or not finite.
  Linearisation linearise(double V, double P_Y = 0.0, double P_psi1 = 0.0,
                          double P_psi2 = 0.0) const;

 private:
  CarTrailerParams p_;
  double L_;  // l_2 + l_c, hitch to trailer axle [m]
};

// Feedback row of eq. (15) in the state of eq. (18): delta = k^T x with
// k = -[0, 0, 0, P_Y, P_psi1, P_psi2].
LinearState feedbackRow(double P_Y, double P_psi1, double P_psi2);

}  // namespace trailer_model
