// The rig test gains (config/rig_gains.yaml) sit in the middle of the stable region of the linear
// model (Table 2, V = -0.3, P_psi2 = 10), found here from the eigenvalues of M^-1 (D + B K) by
// bisection along each gain axis.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "sim_core/param_file.h"
#include "trailer_model/car_trailer_model.h"

using namespace trailer_model;

namespace {
double maxRe(const CarTrailerModel& m, double V, double PY, double P1, double P2) {
  const Linearisation L = m.linearise(V);
  const LinearMatrix A = L.A + L.b * feedbackRow(PY, P1, P2).transpose();
  return Eigen::EigenSolver<LinearMatrix>(A).eigenvalues().real().maxCoeff();
}

// Boundary between a stable point a and an unstable point b, by bisection.
template <class F>
double boundary(F stable, double a, double b) {
  for (int i = 0; i < 60; ++i) {
    const double m = 0.5 * (a + b);
    (stable(m) ? a : b) = m;
  }
  return 0.5 * (a + b);
}
}  // namespace

TEST(RigGains, MiddleOfTheStableRegion) {
  const sim_core::ParamMap g = sim_core::loadParamFile(GAINS_FILE);
  const double PY = g.numbers.at("P_Y"), P1 = g.numbers.at("P_psi1"), P2 = g.numbers.at("P_psi2");
  const double V = g.numbers.at("V");
  EXPECT_EQ(V, -0.3);
  EXPECT_EQ(P2, 10.0);
  const CarTrailerModel m(CarTrailerParams::table2());
  // Uncontrolled reversing is unstable (a positive real root), so the gains do something.
  EXPECT_GT(maxRe(m, V, 0, 0, 0), 0.0);
  const double re = maxRe(m, V, PY, P1, P2);
  EXPECT_LT(re, -0.5) << "rightmost root " << re;  // decay time constant < 2 s

  const auto stableY = [&](double y) { return maxRe(m, V, y, P1, P2) < 0.0; };
  const auto stable1 = [&](double p) { return maxRe(m, V, PY, p, P2) < 0.0; };
  // P_Y = 0 is the static boundary (zero root); the other end lies far out.
  ASSERT_FALSE(stableY(1e-3));
  ASSERT_FALSE(stableY(-200.0));
  const double y_hi = boundary(stableY, PY, 1e-3), y_lo = boundary(stableY, PY, -200.0);
  EXPECT_NEAR(y_hi, 0.0, 1e-6);
  ASSERT_FALSE(stable1(-50.0));
  ASSERT_FALSE(stable1(200.0));
  const double p_lo = boundary(stable1, P1, -50.0), p_hi = boundary(stable1, P1, 200.0);
  const double fy = (PY - y_lo) / (y_hi - y_lo), f1 = (P1 - p_lo) / (p_hi - p_lo);
  EXPECT_GT(fy, 0.25) << "P_Y range " << y_lo << " .. " << y_hi;
  EXPECT_LT(fy, 0.75) << "P_Y range " << y_lo << " .. " << y_hi;
  EXPECT_GT(f1, 0.25) << "P_psi1 range " << p_lo << " .. " << p_hi;
  EXPECT_LT(f1, 0.75) << "P_psi1 range " << p_lo << " .. " << p_hi;
}
