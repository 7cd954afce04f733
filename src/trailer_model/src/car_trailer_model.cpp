#include "trailer_model/car_trailer_model.h"

#include <Eigen/LU>
#include <cmath>

namespace trailer_model {

double sgn(double v) { return (v > 0.0) - (v < 0.0); }

LinearState toLinearState(const State& x) {
  LinearState l;
  l << x[kSigma1], x[kSigma2], x[kSigma3], x[kY], x[kPsi1], x[kPsi2];
  return l;
}

State fromLinearState(const LinearState& xl, double X) {
  State x;
  x << X, xl[kLY], xl[kLPsi1], xl[kLPsi2], xl[kLSigma1], xl[kLSigma2], xl[kLSigma3];
  return x;
}

CarTrailerModel::CarTrailerModel(const CarTrailerParams& p) : p_(p), L_(p.l_2 + p.l_c) {
  validate(p_);
}

namespace {

// The hot path (RK4 calls derivative() four times a step) is written once here, in this
// translation unit's own linkage, so that the compiler inlines it: the public members below
// are exported from a shared library and would otherwise be called through the PLT and never
// inlined. sin/cos of psi2 are computed once for the tyre forces and the mass matrix.
inline double sgnFast(double v) { return (v > 0.0) - (v < 0.0); }

inline TyreForces tyreForcesTrig(const CarTrailerParams& p, double L, const State& x, double delta,
                                 double V, double c2, double sn2) {
  const double s1 = x[kSigma1], s2 = x[kSigma2], s3 = x[kSigma3], psi2 = x[kPsi2];
  const double sV = sgnFast(V);
  TyreForces f;
  f.alpha_F = (std::atan((s1 + p.e_f * s2) / V) - delta) * sV;
  f.alpha_R = std::atan((s1 - p.e_r * s2) / V) * sV;
  // Trailer axle: longitudinal speed of its centre V + (l_2 + l_c) sigma3 sin(psi2), eq. (14).
  const double vT = V + L * s3 * sn2;
  const double sT = sgnFast(vT);
  f.alpha_T = sT == 0.0 ? 0.0 : sT * (std::atan((s1 - p.b * s2 - L * s3 * c2) / vT) - psi2);
  f.F_F = -p.C_F * f.alpha_F;
  f.F_R = -p.C_R * f.alpha_R;
  f.F_T = -p.C_T * f.alpha_T;
  return f;
}

}  // namespace

TyreForces CarTrailerModel::tyreForces(const State& x, double delta, double V) const {
  const double psi2 = x[kPsi2];
  return tyreForcesTrig(p_, L_, x, delta, V, std::cos(psi2), std::sin(psi2));
}

State CarTrailerModel::derivative(const State& x, double delta, double V) const {
  return derivative(x, delta, std::cos(delta), V);
}

State CarTrailerModel::derivative(const State& x, double delta, double cos_delta, double V) const {
  const double psi1 = x[kPsi1], psi2 = x[kPsi2];
  const double s1 = x[kSigma1], s2 = x[kSigma2], s3 = x[kSigma3];
  const double m1 = p_.m1, m2 = p_.m2, b = p_.b, lc = p_.l_c;
  const double c2 = std::cos(psi2), sn2 = std::sin(psi2);
  const double c1 = std::cos(psi1), sn1 = std::sin(psi1);
  const TyreForces f = tyreForcesTrig(p_, L_, x, delta, V, c2, sn2);
  const double cd = cos_delta;

  // Eq. (12), first three rows, as M(psi2) sigma' = r.
  const double r1 = f.F_F * cd + f.F_R + f.F_T * c2 - (m1 + m2) * V * s2 - m2 * lc * s3 * s3 * sn2;
  const double r2 = f.F_F * p_.e_f * cd - f.F_R * p_.e_r - f.F_T * b * c2 + m2 * b * V * s2 +
                    m2 * b * s3 * s3 * lc * sn2;
  const double r3 = -f.F_T * L_ + m2 * lc * (V * s2 * c2 + s1 * s2 * sn2 - s2 * s2 * b * sn2);

  // Symmetric mass matrix, solved in closed form (adjugate).
  const double a11 = m1 + m2, a12 = -m2 * b, a13 = -m2 * lc * c2;
  const double a22 = p_.J1 + m2 * b * b, a23 = m2 * b * lc * c2;
  const double a33 = p_.J2 + m2 * lc * lc;
  const double c11 = a22 * a33 - a23 * a23;
  const double c12 = a13 * a23 - a12 * a33;
  const double c13 = a12 * a23 - a13 * a22;
  const double c22 = a11 * a33 - a13 * a13;
  const double c23 = a12 * a13 - a11 * a23;
  const double c33 = a11 * a22 - a12 * a12;
  const double inv_det = 1.0 / (a11 * c11 + a12 * c12 + a13 * c13);

  State dx;
  dx[kX] = V * c1 - s1 * sn1;
  dx[kY] = V * sn1 + s1 * c1;
  dx[kPsi1] = s2;
  dx[kPsi2] = s3 - s2;
  dx[kSigma1] = (c11 * r1 + c12 * r2 + c13 * r3) * inv_det;
  dx[kSigma2] = (c12 * r1 + c22 * r2 + c23 * r3) * inv_det;
  dx[kSigma3] = (c13 * r1 + c23 * r2 + c33 * r3) * inv_det;
  return dx;
}

Linearisation CarTrailerModel::linearise(double V, double P_Y, double P_psi1, double P_psi2) const {
  checkSpeed(V);
  const CarTrailerParams& p = p_;
  const double s = sgn(V), m12 = p.m1 + p.m2;
  Linearisation lin;
  lin.M.setIdentity();
  lin.M.topLeftCorner<3, 3>() << m12, -p.m2 * p.b, -p.m2 * p.l_c,  //
      -p.m2 * p.b, p.J1 + p.m2 * p.b * p.b, p.m2 * p.b * p.l_c,    //
      -p.m2 * p.l_c, p.m2 * p.b * p.l_c, p.J2 + p.m2 * p.l_c * p.l_c;

  const double d11 = (-p.C_F - p.C_R - p.C_T) / V * s;
  const double d12 = ((-p.C_F * p.e_f + p.C_R * p.e_r + p.C_T * p.b) * s - m12 * V * V) / V;
  const double d13 = p.C_T * L_ / V * s;
  const double d21 = (-p.C_F * p.e_f + p.C_R * p.e_r + p.C_T * p.b) / V * s;
  const double d22 = ((-p.C_F * p.e_f * p.e_f - p.C_R * p.e_r * p.e_r - p.C_T * p.b * p.b) * s +
                      V * V * p.m2 * p.b) /
                     V;
  const double d23 = -p.C_T * L_ * p.b / V * s;
  const double d31 = p.C_T * L_ / V * s;
  const double d32 = (-p.C_T * L_ * p.b * s + V * V * p.m2 * p.l_c) / V;
  const double d33 = -p.C_T * L_ * L_ / V * s;  // C_aT of the text is C_T
  lin.D << d11, d12, d13, 0, 0, p.C_T * s,      //
      d21, d22, d23, 0, 0, -p.C_T * p.b * s,    //
      d31, d32, d33, 0, 0, -p.C_T * L_ * s,     //
      1, 0, 0, 0, V, 0,                         //
      0, 1, 0, 0, 0, 0,                         //
      0, -1, 1, 0, 0, 0;

  lin.b_raw << p.C_F * s, p.C_F * p.e_f * s, 0, 0, 0, 0;
  lin.B.setZero();
  for (int c = 3; c < 6; ++c) lin.B.col(c) = lin.b_raw;
  lin.K.setZero();
  lin.K(3, 3) = -P_Y;
  lin.K(4, 4) = -P_psi1;
  lin.K(5, 5) = -P_psi2;

  const Eigen::PartialPivLU<LinearMatrix> lu(lin.M);
  lin.A = lu.solve(lin.D);
  lin.b = lu.solve(lin.b_raw);
  return lin;
}

LinearState feedbackRow(double P_Y, double P_psi1, double P_psi2) {
  LinearState k;
  k << 0, 0, 0, -P_Y, -P_psi1, -P_psi2;
  return k;
}

}  // namespace trailer_model
