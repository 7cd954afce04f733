// Tests of the nonlinear car-trailer model and its linearisation, with expectations derived
// independently of the code under test: numerical Jacobians, equilibria, symmetry, and the
// paper's statements on the open-loop spectrum.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>

#include "trailer_model/car_trailer_model.h"
#include "trailer_model/car_trailer_simulator.h"

using namespace trailer_model;

namespace {

// Numerical Jacobian of the nonlinear right-hand side in the linear coordinates of eq. (18),
// about straight motion (x = 0, delta = 0). Central differences.
void numericalJacobian(const CarTrailerModel& m, double V, LinearMatrix& A, LinearState& b) {
  const double h = 1e-7;
  for (int j = 0; j < kLinearSize; ++j) {
    LinearState e = LinearState::Zero();
    e[j] = h;
    const LinearState fp = toLinearState(m.derivative(fromLinearState(e), 0.0, V));
    const LinearState fm = toLinearState(m.derivative(fromLinearState(-e), 0.0, V));
    A.col(j) = (fp - fm) / (2 * h);
  }
  const LinearState fp = toLinearState(m.derivative(State::Zero(), h, V));
  const LinearState fm = toLinearState(m.derivative(State::Zero(), -h, V));
  b = (fp - fm) / (2 * h);
}

struct Case {
  const char* name;
  CarTrailerParams p;
  double V;
};

std::vector<Case> cases() {
  return {{"table1_reverse", CarTrailerParams::table1(), -1.0},
          {"table1_reverse_fast", CarTrailerParams::table1(), -3.0},
          {"table1_forward", CarTrailerParams::table1(), 10.0},
          {"table2_reverse", CarTrailerParams::table2(), -0.3},
          {"table2_forward", CarTrailerParams::table2(), 0.3}};
}

Eigen::VectorXcd eigenvalues(const LinearMatrix& A) {
  Eigen::EigenSolver<LinearMatrix> es(A, false);
  return es.eigenvalues();
}

}  // namespace

TEST(CarTrailerModel, AnalyticLinearisationEqualsNumericalJacobian) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const CarTrailerModel m(c.p);
    const Linearisation lin = m.linearise(c.V);
    LinearMatrix A_num;
    LinearState b_num;
    numericalJacobian(m, c.V, A_num, b_num);
    const double scale = A_num.cwiseAbs().maxCoeff();
    for (int i = 0; i < kLinearSize; ++i) {
      for (int j = 0; j < kLinearSize; ++j) {
        EXPECT_NEAR(lin.A(i, j), A_num(i, j), 1e-6 * scale) << "A(" << i << "," << j << ")";
      }
      EXPECT_NEAR(lin.b[i], b_num[i], 1e-6 * b_num.cwiseAbs().maxCoeff()) << "b(" << i << ")";
    }
  }
}

TEST(CarTrailerModel, PaperClosedLoopFormEqualsRankOneForm) {
  // eq. (19): M^-1 (D + B K) must equal A + b k^T with k = -[0,0,0,P_Y,P_psi1,P_psi2].
  const CarTrailerModel m(CarTrailerParams::table1());
  const Linearisation lin = m.linearise(-1.0, -0.6566, 6.182, 10.0);
  const LinearMatrix paper = lin.M.inverse() * (lin.D + lin.B * lin.K);
  const LinearMatrix rank_one = lin.A + lin.b * feedbackRow(-0.6566, 6.182, 10.0).transpose();
  EXPECT_LT((paper - rank_one).cwiseAbs().maxCoeff(), 1e-9 * paper.cwiseAbs().maxCoeff());
}

TEST(CarTrailerModel, StraightMotionIsAnEquilibrium) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const CarTrailerModel m(c.p);
    const State dx = m.derivative(State::Zero(), 0.0, c.V);
    EXPECT_DOUBLE_EQ(dx[kX], c.V);  // X' = V cos(psi1)
    for (int i = 1; i < kStateSize; ++i) EXPECT_EQ(dx[i], 0.0) << i;
    const TyreForces f = m.tyreForces(State::Zero(), 0.0, c.V);
    EXPECT_EQ(f.F_F, 0.0);
    EXPECT_EQ(f.F_R, 0.0);
    EXPECT_EQ(f.F_T, 0.0);
  }
}

TEST(CarTrailerModel, MirrorSymmetry) {
  // Reflecting the road about the x axis flips Y, every angle, lateral speed, rate and delta.
  const CarTrailerModel m(CarTrailerParams::table1());
  State x;
  x << 3.0, 0.4, 0.1, -0.3, 0.05, -0.02, 0.07;
  State mx = -x;
  mx[kX] = x[kX];
  for (double V : {-1.5, 2.0}) {
    const State d = m.derivative(x, 0.05, V);
    const State md = m.derivative(mx, -0.05, V);
    EXPECT_NEAR(md[kX], d[kX], 1e-12);
    for (int i = 1; i < kStateSize; ++i) EXPECT_NEAR(md[i], -d[i], 1e-12) << i;
  }
}

TEST(CarTrailerModel, SteeringLeftTurnsLeftGoingForward) {
  const CarTrailerModel m(CarTrailerParams::table1());
  const State d = m.derivative(State::Zero(), 0.05, 10.0);
  EXPECT_GT(d[kSigma2], 0.0);  // positive yaw acceleration: REP 103, delta > 0 to the left
}

TEST(CarTrailerModel, ReversingHasExactlyOnePositiveRealRootForwardNone) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const CarTrailerModel m(c.p);
    const Eigen::VectorXcd ev = eigenvalues(m.linearise(c.V).A);
    int positive = 0, zero = 0;
    for (int i = 0; i < ev.size(); ++i) {
      if (std::abs(ev[i]) < 1e-6) {  // a double (Jordan) zero splits by ~sqrt(eps)
        ++zero;
      } else if (ev[i].real() > 0) {
        ++positive;
        EXPECT_LT(std::abs(ev[i].imag()), 1e-12) << "the unstable root is real";
      }
    }
    EXPECT_EQ(zero, 2) << "Y and psi1 give two zero roots";
    EXPECT_EQ(positive, c.V < 0 ? 1 : 0);
  }
}

TEST(CarTrailerModel, SmallPerturbationGrowsAtTheRightmostEigenvalue) {
  // Open-loop reversing: the perturbation grows like exp(lambda t) with the positive real root.
  for (const Case& c : cases()) {
    if (c.V > 0) continue;
    SCOPED_TRACE(c.name);
    const CarTrailerModel m(c.p);
    const Eigen::VectorXcd ev = eigenvalues(m.linearise(c.V).A);
    double lambda = -1e300;
    for (int i = 0; i < ev.size(); ++i) lambda = std::max(lambda, ev[i].real());
    SimulatorSettings s;
    s.V = c.V;
    s.dt = std::min(1e-3, 0.01 / lambda);
    s.jackknife_limit = 1.0;
    CarTrailerSimulator sim(c.p, s);
    State x0 = State::Zero();
    x0[kPsi2] = 1e-9;
    sim.reset(x0, 0.0);
    // Let the fast modes die out, then measure the growth of the hitch angle.
    const double t1 = 6.0 / lambda, t2 = 12.0 / lambda;
    while (sim.time() < t1) sim.step(0.0);
    const double a1 = std::abs(sim.state()[kPsi2]), T1 = sim.time();
    while (sim.time() < t2) sim.step(0.0);
    const double a2 = std::abs(sim.state()[kPsi2]), T2 = sim.time();
    const double rate = std::log(a2 / a1) / (T2 - T1);
    EXPECT_NEAR(rate, lambda, 0.02 * lambda);
    EXPECT_LT(a2, 0.01) << "still in the linear range";
  }
}

TEST(CarTrailerModel, ClosedLoopPerturbationDecaysAtTheRightmostEigenvalue) {
  const CarTrailerParams p = CarTrailerParams::table1();
  const double V = -1.0, PY = -0.6566, Ppsi1 = 6.182, Ppsi2 = 10.0;
  const CarTrailerModel m(p);
  const Linearisation lin = m.linearise(V);
  const LinearState k = feedbackRow(PY, Ppsi1, Ppsi2);
  const LinearMatrix Acl = lin.A + lin.b * k.transpose();
  Eigen::EigenSolver<LinearMatrix> es(Acl);
  int best = 0;
  for (int i = 1; i < kLinearSize; ++i) {
    if (es.eigenvalues()[i].real() > es.eigenvalues()[best].real()) best = i;
  }
  const std::complex<double> lambda = es.eigenvalues()[best];
  const double re = lambda.real();
  ASSERT_LT(re, 0.0) << "the paper's most stable point is stable";
  // Start on the rightmost mode, so its decay is what the simulation shows.
  LinearState v = es.eigenvectors().col(best).real();
  if (v.norm() < 1e-6) v = es.eigenvectors().col(best).imag();
  SimulatorSettings s;
  s.V = V;
  s.dt = 1e-3;
  CarTrailerSimulator sim(p, s);
  sim.reset(fromLinearState(1e-4 * v / v.cwiseAbs().maxCoeff()), 0.0);
  auto window_peak = [&](double t_end) {
    double peak = 0;
    while (sim.time() < t_end) {
      const double delta = k.dot(toLinearState(sim.state()));
      sim.step(delta);
      peak = std::max(peak, toLinearState(sim.state()).cwiseAbs().maxCoeff());
    }
    return peak;
  };
  // Peaks over one period T of the mode (or 1 s for a real root), early and n T later: the
  // response of one mode satisfies x(t + T) = exp(re T) x(t), so the peaks' ratio is exact.
  const double period = std::abs(lambda.imag()) > 1e-6 ? 2 * M_PI / std::abs(lambda.imag()) : 1.0;
  const double p1 = window_peak(period);
  const double t_late = std::ceil(2.0 / (std::abs(re) * period)) * period;
  window_peak(t_late);
  const double p2 = window_peak(t_late + period);
  const double rate = std::log(p2 / p1) / t_late;
  EXPECT_NEAR(rate, re, 0.02 * std::abs(re));
}

TEST(CarTrailerParams, InvalidParametersNameTheKey) {
  CarTrailerParams p = CarTrailerParams::table1();
  p.m1 = -1.0;
  try {
    CarTrailerModel m(p);
    FAIL() << "negative mass accepted";
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "m1");
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("(0, inf)"), std::string::npos);
  }
  p = CarTrailerParams::table1();
  p.C_T = std::nan("");
  EXPECT_THROW(validate(p), sim_core::ParamError);
  sim_core::ParamMap map = toParamMap(CarTrailerParams::table1());
  map.numbers.erase("l_2");
  try {
    carTrailerParamsFromMap(map);
    FAIL() << "missing key accepted";
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "l_2");
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
  }
}

TEST(CarTrailerParams, ZeroSpeedIsAClearError) {
  const CarTrailerModel m(CarTrailerParams::table1());
  try {
    m.linearise(0.0);
    FAIL() << "V = 0 accepted";
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "V");
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos);
  }
  SimulatorSettings s;
  s.V = 0.0;
  EXPECT_THROW(CarTrailerSimulator(CarTrailerParams::table1(), s), sim_core::ParamError);
  s.V = -1.0;
  s.dt = -1e-3;
  EXPECT_THROW(CarTrailerSimulator(CarTrailerParams::table1(), s), sim_core::ParamError);
}

TEST(CarTrailerSimulator, JackknifeEventIsRaisedOnce) {
  SimulatorSettings s;
  s.V = -1.0;
  s.jackknife_limit = 0.5;
  CarTrailerSimulator sim(CarTrailerParams::table1(), s);
  State x0 = State::Zero();
  x0[kPsi2] = 0.05;
  sim.reset(x0, 2.0);
  int events = 0;
  while (sim.time() < 60.0 && events == 0) events += sim.step(0.0);
  EXPECT_EQ(events, 1);
  EXPECT_TRUE(sim.jackknifed());
  EXPECT_GT(std::abs(sim.state()[kPsi2]), 0.5);
  EXPECT_FALSE(sim.step(0.0)) << "raised once";
  EXPECT_NEAR(sim.time(), 2.0 + sim.steps() * 1e-3, 1e-12) << "time passed in, advanced by dt";
}

TEST(CarTrailerSimulator, SteeringIsClamped) {
  SimulatorSettings s;
  s.steering_limit = 0.3;
  CarTrailerSimulator sim(CarTrailerParams::table1(), s);
  sim.reset(State::Zero(), 0.0);
  sim.step(2.0);
  EXPECT_DOUBLE_EQ(sim.appliedSteering(), 0.3);
  sim.step(-2.0);
  EXPECT_DOUBLE_EQ(sim.appliedSteering(), -0.3);
}
