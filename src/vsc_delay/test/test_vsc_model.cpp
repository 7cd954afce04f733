// Tyres, bicycle model, equilibria, closed forms and D-subdivision of paper 003. Expected values
// come from the paper's printed numbers, its closed forms re-derived here, or a second method.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <random>

#include "sim_core/param_file.h"
#include "vsc_delay/bicycle_model.h"
#include "vsc_delay/d_subdivision.h"
#include "vsc_delay/linear_analysis.h"
#include "vsc_delay/tyre.h"
#include "vsc_delay/vsc_params.h"

using namespace vsc_delay;
using cd = std::complex<double>;

namespace {
VscParams load(const std::string& name) {
  return VscParams::fromParams(sim_core::loadParamFile(std::string(CONFIG_DIR) + "/" + name));
}

// det(lambda I - A - B e^{-lambda tau}) with B = [0 0; kv -kr], evaluated as a 2x2 determinant.
cd detD(const Eigen::Matrix2d& A, double kv, double kr, double tau, cd lam) {
  Eigen::Matrix2cd B;
  B << 0.0, 0.0, kv, -kr;
  const Eigen::Matrix2cd M =
      lam * Eigen::Matrix2cd::Identity() - A.cast<cd>() - B * std::exp(-lam * tau);
  return M.determinant();
}

// Number of zeros of detD with Re lambda > -zeta by the argument principle on the half disc
// {Re lambda > -zeta, |lambda + zeta| < Rbig} (independent of Stepan's formula).
int argumentCount(const Eigen::Matrix2d& A, double kv, double kr, double tau, double zeta) {
  const double Rbig = 400.0;
  const int n = 400000;
  double total = 0.0;
  cd prev = detD(A, kv, kr, tau, cd(-zeta, -Rbig));
  auto step = [&](cd lam) {
    const cd d = detD(A, kv, kr, tau, lam);
    total += std::arg(d / prev);
    prev = d;
  };
  for (int i = 1; i <= n; ++i) step(cd(-zeta, -Rbig + 2.0 * Rbig * i / n));  // up the axis
  for (int i = 1; i <= n; ++i) {  // right half circle from +i R back to -i R
    const double th = M_PI / 2 - M_PI * i / n;
    step(cd(-zeta + Rbig * std::cos(th), Rbig * std::sin(th)));
  }
  // the contour is run clockwise (up the left edge, then right half circle downwards)
  return static_cast<int>(std::lround(-total / (2.0 * M_PI)));
}
}  // namespace

TEST(Params, PaperUndersteerAndOversteerMoments) {
  const VscParams us = load("vsc_understeer.yaml");
  const VscParams os = load("vsc_oversteer.yaml");
  EXPECT_NEAR(us.understeerMoment(), -4867.3, 0.05);  // eq. (28)
  EXPECT_NEAR(os.understeerMoment(), 114572.0, 0.5);  // eq. (29), digit restored
  EXPECT_FALSE(criticalSpeed(us).has_value());        // understeer: always stable
  ASSERT_TRUE(criticalSpeed(os).has_value());
  EXPECT_NEAR(*criticalSpeed(os), 21.13, 0.005);  // eq. (30)
  EXPECT_TRUE(us.has_tyre);
  EXPECT_NEAR(us.l(), 2.640, 1e-12);
}

TEST(Params, ErrorsNameTheKey) {
  auto text = [](const std::string& s) { return sim_core::parseParamYaml(s); };
  const std::string good =
      "m: 1475\nI_z: 2400\na: 1.206\nb: 1.434\nC_f: 1e5\nC_r: 1e5\n"
      "mu_f: 1\nmu_r: 1\n";
  EXPECT_NO_THROW(VscParams::fromParams(text(good)));
  try {
    VscParams::fromParams(
        text("I_z: 2400\na: 1.206\nb: 1.434\nC_f: 1e5\nC_r: 1e5\nmu_f: 1\nmu_r: 1\n"));
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "m");
  }
  try {
    VscParams::fromParams(text(good + "g: -9.81\n"));
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "g");
  }
  try {
    VscParams::fromParams(text(good + "tyre:\n  p_Cy1: 1.3\n"));
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "tyre/p_Dy1");
  }
  try {  // SAE-signed stiffness is rejected: the file must use ISO signs
    sim_core::ParamMap m =
        sim_core::loadParamFile(std::string(CONFIG_DIR) + "/vsc_understeer.yaml");
    m.numbers["tyre/p_Ky1"] = 25.7;
    VscParams::fromParams(m);
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "tyre/p_Ky1");
  }
  EXPECT_THROW(checkSpeed(0.0), sim_core::ParamError);
  EXPECT_THROW(checkSpeed(NAN), sim_core::ParamError);
  EXPECT_THROW(checkSteering(INFINITY), sim_core::ParamError);
}

TEST(Tyre, Pac2002StiffnessAndSignConvention) {
  const VscParams p = load("vsc_understeer.yaml");
  // eq. (4), per axle
  const double Fzf = 1.434 / 2.640 * 1475.0 * 9.81, Fzr = 1.206 / 2.640 * 1475.0 * 9.81;
  EXPECT_NEAR(p.frontLoad(), Fzf, 1e-9);
  EXPECT_NEAR(p.rearLoad(), Fzr, 1e-9);
  const Pac2002Tyre tf(p.tyre, Fzf, 0.9);
  // (A.4)-(A.5) with Table 2 and gamma = 0.04
  const double Ky0 = -25.738824 * 4500.0 * std::sin(2.0 * std::atan(Fzf / (3.27049 * 4500.0)));
  const double Ky = Ky0 * (1.0 + 0.005365 * 0.04);
  EXPECT_NEAR(tf.Ky(), Ky, 1e-6 * std::abs(Ky));
  EXPECT_LT(tf.Ky(), 0.0);  // ISO
  // paper-notes: |K_y| can never reach the table's C_f = 121778 with F_z0 = 4500
  EXPECT_LT(std::abs(tf.Ky()), 25.738824 * 4500.0 * (1.0 + 0.005365 * 0.04) + 1e-6);
  EXPECT_LT(std::abs(tf.Ky()), 121778.0);
  // paper axes: positive slip angle -> positive force, slope |K_y|
  const double h = 1e-7;
  EXPECT_NEAR((tf.force(h) - tf.force(-h)) / (2 * h), -tf.Ky(), 1e-4 * std::abs(Ky));
  EXPECT_NEAR(tf.slope(0.0), -tf.Ky(), 1e-9 * std::abs(Ky));
  for (double al : {-0.3, -0.05, 0.02, 0.1, 0.5}) {
    EXPECT_DOUBLE_EQ(tf.force(al), tf.forceIso(-al));
    EXPECT_GT(tf.force(al) * al, 0.0);
    EXPECT_LE(std::abs(tf.force(al)), tf.Dy() + 1e-9);
    EXPECT_NEAR((tf.force(al + h) - tf.force(al - h)) / (2 * h), tf.slope(al), 1e-5 * std::abs(Ky));
  }
  // peak: D_y = mu F_z with mu of (A.2) and lambda_muy = 0.9
  const double dfz = (Fzf - 4500.0) / 4500.0;
  const double mu = (0.900306 + 0.16748 * dfz) * (1.0 + 0.431849 * 0.04 * 0.04) * 0.9;
  EXPECT_NEAR(tf.Dy(), mu * Fzf, 1e-9 * Fzf);
  double fmax = 0.0;
  for (double al = 0.0; al < 1.5; al += 1e-4) fmax = std::max(fmax, tf.force(al));
  EXPECT_NEAR(fmax, tf.Dy(), 1e-6 * tf.Dy());  // sin reaches 1 for C_y > 1
  // lambda_muy changes the peak, not the stiffness
  const Pac2002Tyre t1(p.tyre, Fzf, 1.0);
  EXPECT_NEAR(t1.Ky(), tf.Ky(), 1e-9 * std::abs(Ky));
  EXPECT_NEAR(t1.Dy() * 0.9, tf.Dy(), 1e-9 * tf.Dy());
}

TEST(Model, JacobianMatchesFiniteDifferences) {
  for (TyreKind kind : {TyreKind::kLinear, TyreKind::kPac2002}) {
    const BicycleModel model(load("vsc_oversteer.yaml"), kind);
    for (const Eigen::Vector2d& x :
         {Eigen::Vector2d(-0.4, 0.3), Eigen::Vector2d(1.0, -0.2), Eigen::Vector2d(-2.0, 0.7)}) {
      const double delta = 0.15, u = 15.0;
      const Eigen::Matrix2d J = model.jacobian(x, delta, u);
      for (int j = 0; j < 2; ++j) {
        const double h = 1e-6;
        Eigen::Vector2d xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        const Eigen::Vector2d d = (model.rhs(xp, delta, u) - model.rhs(xm, delta, u)) / (2 * h);
        EXPECT_NEAR(J(0, j), d[0], 1e-5 * (1.0 + std::abs(d[0])));
        EXPECT_NEAR(J(1, j), d[1], 1e-5 * (1.0 + std::abs(d[1])));
      }
    }
  }
}

TEST(Model, LinearMatrixIsTheJacobianOfEquation1) {
  // (13) must be the Jacobian of (1)-(2) with linear tyres at v = r = delta = 0
  const VscParams p = load("vsc_understeer.yaml");
  const BicycleModel model(p, TyreKind::kLinear);
  for (double u : {10.0, 35.0}) {
    const Eigen::Matrix2d J = model.jacobian(Eigen::Vector2d::Zero(), 0.0, u);
    const PlantMatrix M = linearMatrix(p, u);
    EXPECT_LT((J - M.A).norm(), 1e-12 * M.A.norm());
    // b0 < 0 always (section 4)
    EXPECT_LT(M.b0(), 0.0);
    // c0 of (15)
    const double s = p.understeerMoment(), l = p.l();
    const double c0 = p.C_f * p.C_r * l * l / (p.I_z * p.m * u * u) *
                      (1.0 - p.m * u * u * s / (p.C_f * p.C_r * l * l));
    EXPECT_NEAR(M.c0(), c0, 1e-10 * std::abs(c0));
  }
  // (9) at the steady state (11): A x0 + [C_f delta / m, C_f a delta / I_z] = 0
  const double u = 20.0, delta = 0.01;
  const Eigen::Vector2d x0 = linearEquilibrium(p, u, delta);
  const Eigen::Vector2d res =
      linearMatrix(p, u).A * x0 + Eigen::Vector2d(p.C_f * delta / p.m, p.C_f * p.a * delta / p.I_z);
  EXPECT_LT(res.norm(), 1e-10);
}

TEST(Model, CriticalDelayOfTheOversteerVehicle) {
  const VscParams os = load("vsc_oversteer.yaml");
  const PlantMatrix M = linearMatrix(os, 35.0);
  EXPECT_LT(M.c0(), 0.0);  // u = 35 > u_cr
  const auto tcr = criticalDelay(M.b0(), M.c0());
  ASSERT_TRUE(tcr.has_value());
  EXPECT_NEAR(*tcr, 0.691, 0.0005);  // eq. (33) / Fig. 3
  // (33) is where the tangent condition (32) holds with equality: the D-curve leaves the
  // static line with the same slope. Check that with finite differences of (25)-(26).
  const double w = 1e-4;
  const Eigen::Vector2d k1 = dCurvePoint(M, *tcr, w), k2 = dCurvePoint(M, *tcr, 2 * w);
  const double slope_curve = (k2[1] - k1[1]) / (k2[0] - k1[0]);
  EXPECT_NEAR(slope_curve, -M.a12() / M.a11(), 1e-3 * std::abs(M.a12() / M.a11()));
  EXPECT_FALSE(criticalDelay(linearMatrix(load("vsc_understeer.yaml"), 35.0).b0(),
                             linearMatrix(load("vsc_understeer.yaml"), 35.0).c0())
                   .has_value());
}

TEST(Model, EquilibriaOfTheLinearTyreModelMatchEquation11) {
  const VscParams p = load("vsc_understeer.yaml");
  const BicycleModel model(p, TyreKind::kLinear);
  const double u = 20.0, delta = 1e-3;
  const EquilibriumFinder finder(model, delta, u);
  const auto eqs = finder.find();
  ASSERT_GE(eqs.size(), 1u);
  const Equilibrium e = principalEquilibrium(eqs);
  const Eigen::Vector2d x0 = linearEquilibrium(p, u, delta);
  EXPECT_NEAR(e.v, x0[0], 1e-3 * std::abs(x0[0]) + 1e-9);
  EXPECT_NEAR(e.r, x0[1], 1e-3 * std::abs(x0[1]));
  EXPECT_EQ(e.type.rfind("stable", 0), 0u);
}

TEST(Model, AllEquilibriaOfThePac2002Model) {
  // Understeer, u = 15 m/s, delta = 0.2 (Fig. 5): one stable equilibrium and nothing else (the
  // saddles of Fig. 9 appear only with the controller). Oversteer, u = 15 m/s: with this tyre data
  // the stable branch ends in a saddle-node near delta = 0.082 (README), so delta = 0.07 is used:
  // a stable state between two saddles, the structure of the uncontrolled oversteer vehicle.
  struct Case {
    const char* file;
    double delta;
    int n, saddles;
  };
  for (const Case c :
       {Case{"vsc_understeer.yaml", 0.2, 1, 0}, Case{"vsc_oversteer.yaml", 0.07, 3, 2}}) {
    const BicycleModel model(load(c.file), TyreKind::kPac2002);
    const double u = 15.0, delta = c.delta;
    const auto eqs = EquilibriumFinder(model, delta, u).find();
    ASSERT_EQ(static_cast<int>(eqs.size()), c.n) << c.file;
    int stable = 0, saddles = 0;
    for (const auto& e : eqs) {
      const Eigen::Vector2d f = model.rhs({e.v, e.r}, delta, u);
      EXPECT_LT(std::abs(f[0]), 1e-8);
      EXPECT_LT(std::abs(f[1]), 1e-8);
      EXPECT_EQ(e.type, classifyEquilibrium(model.jacobian({e.v, e.r}, delta, u)));
      stable += e.type.rfind("stable", 0) == 0;
      saddles += e.type == "saddle";
    }
    EXPECT_EQ(stable, 1) << c.file;
    EXPECT_EQ(saddles, c.saddles) << c.file;
    const Equilibrium e0 = principalEquilibrium(eqs);
    EXPECT_EQ(e0.type.rfind("stable", 0), 0u);
    // the desired state turns with the steering, below the friction limit r < mu g / u
    EXPECT_GT(e0.r, 0.0);
    EXPECT_LT(e0.r, 1.1 * 9.81 / u);
    // it is unaffected by the controller (eq. 7 vanishes there)
    const auto eqc = EquilibriumFinder(model, delta, u).find(0.3, 2.0, e0.v, e0.r);
    bool found = false;
    for (const auto& e : eqc)
      found = found || (std::abs(e.v - e0.v) < 1e-8 && std::abs(e.r - e0.r) < 1e-8);
    EXPECT_TRUE(found) << c.file;
  }
}

TEST(Model, EquilibriaAreSymmetricWithoutCamber) {
  VscParams p = load("vsc_oversteer.yaml");
  p.tyre.gamma = 0.0;  // odd tyre characteristic: no camber and no sgn(alpha) term in (A.3)
  p.tyre.p_Ey3 = 0.0;
  const BicycleModel model(p, TyreKind::kPac2002);
  const auto eqs = EquilibriumFinder(model, 0.0, 25.0).find();
  ASSERT_GE(eqs.size(), 1u);
  for (const auto& e : eqs) {
    bool mirrored = false;
    for (const auto& f : eqs)
      mirrored = mirrored || (std::abs(e.v + f.v) < 1e-7 && std::abs(e.r + f.r) < 1e-7);
    EXPECT_TRUE(mirrored) << e.v << " " << e.r;
  }
}

TEST(Model, EquilibriumTypes) {
  Eigen::Matrix2d J;
  J << -1, 0, 0, -2;
  EXPECT_EQ(classifyEquilibrium(J), "stable node");
  J << -1, 5, -5, -1;
  EXPECT_EQ(classifyEquilibrium(J), "stable spiral");
  J << 1, 0, 0, -2;
  EXPECT_EQ(classifyEquilibrium(J), "saddle");
  J << 1, 5, -5, 1;
  EXPECT_EQ(classifyEquilibrium(J), "unstable spiral");
  J << 1, 0, 0, 2;
  EXPECT_EQ(classifyEquilibrium(J), "unstable node");
}

TEST(DSubdivision, CurvesAreZerosOfTheCharacteristicFunction) {
  const PlantMatrix M = linearMatrix(load("vsc_understeer.yaml"), 35.0);
  const double a11 = M.a11(), a12 = M.a12(), a22 = M.A(1, 1), b0 = M.b0(), c0 = M.c0();
  for (double tau : {0.1, 0.2, 0.5}) {
    for (double zeta : {0.0, 1.0, 3.0}) {
      for (double w : {0.3, 2.0, 7.5, 20.0}) {
        const Eigen::Vector2d k = dCurvePoint(M, tau, w, zeta);
        const cd D = detD(M.A, k[0], k[1], tau, cd(-zeta, w));
        EXPECT_LT(std::abs(D), 1e-9 * (w * w + std::abs(c0) + 1.0));
        if (zeta == 0.0) {  // the printed (25)-(26)
          const double kv = ((c0 - w * w - a11 * b0) * w * std::cos(w * tau) +
                             (a22 * w * w + a11 * c0) * std::sin(w * tau)) /
                            (a12 * w);
          const double kr =
              ((w * w - c0) * std::sin(w * tau) + (a11 + a22) * w * std::cos(w * tau)) / w;
          EXPECT_NEAR(k[0], kv, 1e-9 * (1.0 + std::abs(kv)));
          EXPECT_NEAR(k[1], kr, 1e-9 * (1.0 + std::abs(kr)));
        }
      }
      const StaticLine s = staticLine(M, tau, zeta);
      for (const auto& k : s.sample(-2.0, 2.0, -5.0, 5.0, 5)) {
        EXPECT_LT(std::abs(detD(M.A, k[0], k[1], tau, cd(-zeta, 0.0))),
                  1e-9 * (1.0 + std::abs(c0)));
      }
    }
  }
  // (24): a11 k_r + a12 k_v = c0
  const StaticLine s0 = staticLine(M, 0.3, 0.0);
  EXPECT_DOUBLE_EQ(s0.n_v, a12);
  EXPECT_DOUBLE_EQ(s0.n_r, a11);
  EXPECT_NEAR(s0.rhs, c0, 1e-12 * std::abs(c0));
}

TEST(DSubdivision, RAndSAreRealAndImaginaryParts) {
  const PlantMatrix M = linearMatrix(load("vsc_oversteer.yaml"), 35.0);
  const double kv = 0.3, kr = 4.0, tau = 0.2;
  for (double w : {0.5, 3.0, 11.0}) {
    // (22)-(23)
    const double q = M.a11() * kr + M.a12() * kv;
    const double R = -w * w - q * std::cos(w * tau) + kr * w * std::sin(w * tau) + M.c0();
    const double S = -M.b0() * w + q * std::sin(w * tau) + kr * w * std::cos(w * tau);
    EXPECT_NEAR(funcR(M, kv, kr, tau, w), R, 1e-9 * (1 + std::abs(R)));
    EXPECT_NEAR(funcS(M, kv, kr, tau, w), S, 1e-9 * (1 + std::abs(S)));
  }
}

TEST(DSubdivision, StepanCountWithoutDelayCountsEigenvalues) {
  const PlantMatrix M = linearMatrix(load("vsc_oversteer.yaml"), 35.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dkv(-3.0, 3.0), dkr(-20.0, 20.0);
  for (int i = 0; i < 200; ++i) {
    const double kv = dkv(rng), kr = dkr(rng);
    Eigen::Matrix2d AB = M.A;
    AB(1, 0) += kv;
    AB(1, 1) -= kr;
    const Eigen::Vector2cd ev = AB.eigenvalues();
    const int expected = (ev[0].real() > 0) + (ev[1].real() > 0);
    EXPECT_EQ(stepanCount(M, kv, kr, 0.0), expected) << kv << " " << kr;
  }
}

TEST(DSubdivision, StepanCountEqualsTheArgumentPrinciple) {
  // second, independent count: winding number of det(lambda I - A - B e^{-lambda tau})
  const PlantMatrix M = linearMatrix(load("vsc_oversteer.yaml"), 35.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> dkv(-2.0, 2.0), dkr(-15.0, 15.0);
  int nonzero = 0;
  for (int i = 0; i < 12; ++i) {
    const double kv = dkv(rng), kr = dkr(rng);
    for (double tau : {0.1, 0.3}) {
      for (double zeta : {0.0, 1.5}) {
        const int N = stepanCount(M, kv, kr, tau, zeta);
        EXPECT_EQ(N, argumentCount(M.A, kv, kr, tau, zeta)) << kv << " " << kr << " " << tau;
        nonzero += N > 0;
      }
    }
  }
  EXPECT_GT(nonzero, 0);
}

TEST(DecayRate, TripleRootOfEquation41) {
  const PlantMatrix M = linearMatrix(load("vsc_understeer.yaml"), 35.0);
  const auto ts = tauStar(M.b0(), M.c0());
  ASSERT_TRUE(ts.has_value());
  for (double f : {0.2, 0.5, 0.9}) {
    const double tau = f * *ts;
    const auto z = zetaMaxTripleRoot(M.b0(), M.c0(), tau);
    ASSERT_TRUE(z.has_value());
    EXPECT_GT(*z, 0.0);
    const Eigen::Vector2d k = tripleRootGains(M, tau, *z);
    // D, D', D'' vanish at lambda = -zeta (finite differences of the determinant)
    const double h = 1e-3;
    auto D = [&](double x) { return detD(M.A, k[0], k[1], tau, cd(x, 0.0)).real(); };
    const double l0 = -*z;
    const double d0 = D(l0), d1 = (D(l0 + h) - D(l0 - h)) / (2 * h),
                 d2 = (D(l0 + h) - 2 * d0 + D(l0 - h)) / (h * h);
    const double sc = 1.0 + std::abs(M.c0()) + *z * *z;
    EXPECT_LT(std::abs(d0), 1e-10 * sc);
    EXPECT_LT(std::abs(d1), 1e-5 * sc);
    EXPECT_LT(std::abs(d2), 1e-3 * sc);
    // and D''' does not vanish (exactly triple)
    cd dd1, dd2;
    characteristic21(M, k[0], k[1], tau, cd(l0, 0.0), &dd1, &dd2);
    EXPECT_LT(std::abs(dd1), 1e-8 * sc);
    EXPECT_LT(std::abs(dd2), 1e-8 * sc);
  }
  EXPECT_FALSE(zetaMaxTripleRoot(M.b0(), M.c0(), 1.01 * *ts).has_value());
}

TEST(DecayRate, PaperNumbersOfFigs5To7AreConsistentWithEquations41And42) {
  // The paper's Jacobians are not printed, but tau_star (Fig. 7) and zeta_max at tau = 0.1 s
  // (Figs. 5(a), 6(a)) fix b0 and c0 through (42) and (41); the other printed values must follow.
  struct Case {
    double tau_star, z01, z02, z03;
  };
  for (const Case c : {Case{0.3169, 7.934, 5.869, 6.502}, Case{1.1373, 6.977, 4.103, 3.184}}) {
    const double K = 16.0 / (c.tau_star * c.tau_star);  // 8 c0 - 2 b0^2, eq. (42)
    auto c0of = [&](double b0) { return (K + 2.0 * b0 * b0) / 8.0; };
    double lo = -30.0, hi = -1e-3;  // zeta(0.1) decreases with b0 on this bracket
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (*zetaMaxTripleRoot(mid, c0of(mid), 0.1) > c.z01)
        lo = mid;
      else
        hi = mid;
    }
    const double b0 = 0.5 * (lo + hi), c0 = c0of(b0);
    EXPECT_NEAR(*tauStar(b0, c0), c.tau_star, 1e-9);
    EXPECT_NEAR(*zetaMaxTripleRoot(b0, c0, 0.2), c.z02, 2e-3);
    EXPECT_NEAR(*zetaMaxTripleRoot(b0, c0, 0.3), c.z03, 2e-3);
  }
  // tau_bar of the understeer case (Fig. 7: 0.224 s)
  const double K = 16.0 / (0.3169 * 0.3169);
  double lo = -30.0, hi = -1e-3;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (*zetaMaxTripleRoot(mid, (K + 2 * mid * mid) / 8, 0.1) > 7.934)
      lo = mid;
    else
      hi = mid;
  }
  const double b0 = 0.5 * (lo + hi);
  // tauBar() lives with the optimiser; here the minimum of (41) by a plain scan
  double best = 1e9, tbest = 0;
  for (double t = 0.01; t < 0.3169; t += 1e-5) {
    const double z = *zetaMaxTripleRoot(b0, (K + 2 * b0 * b0) / 8, t);
    if (z < best) best = z, tbest = t;
  }
  EXPECT_NEAR(tbest, 0.224, 1e-3);
}
