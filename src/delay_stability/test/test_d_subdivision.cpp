// Tests of the D-subdivision (d_boundary.h) on loops whose boundaries are known in closed form:
// the double integrator x'' = u(t - tau) under u = -(k_p x + k_d x'), continuous with and
// without delay, and sampled (zero-order hold). Counts come from the quadratic formula or from
// the root engine (rightmostRoots), areas from the closed forms or from a quadrature of the
// closed-form Hopf curve. The car-trailer loop's boundaries are tested in trailer_control.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_stability/d_boundary.h"
#include "delay_stability/dde_roots.h"

using namespace delay_stability;
using cd = std::complex<double>;

namespace {

constexpr double kPi = 3.14159265358979323846;

// x'' = u(t - tau) (continuous) or its zero-order-hold map of period T (discrete), gains
// (x, y) = (k_p, k_d) of u = -(k_p x + k_d x').
AffineLoop doubleIntegrator(double tau, double T = 0.0) {
  AffineLoop L;
  L.A = Eigen::Matrix2d::Zero();
  L.b = Eigen::Vector2d(0.0, 1.0);
  if (T > 0.0) {
    L.A << 1.0, T, 0.0, 1.0;
    L.b = Eigen::Vector2d(0.5 * T * T, T);
    L.T_s = T;
  } else {
    L.A(0, 1) = 1.0;
    L.tau = tau;
  }
  L.k0 = Eigen::Vector2d::Zero();
  L.k1 = Eigen::Vector2d(-1.0, 0.0);
  L.k2 = Eigen::Vector2d(0.0, -1.0);
  return L;
}

// Roots of z^2 + a1 z + a0 (quadratic formula).
std::vector<cd> quadraticRoots(double a1, double a0) {
  const cd d = std::sqrt(cd(a1 * a1 - 4.0 * a0));
  return {0.5 * (-a1 + d), 0.5 * (-a1 - d)};
}

// Unstable roots of s^2 + k_d s + k_p (no delay): Re s >= 0.
int countContinuous(double kp, double kd) {
  int n = 0;
  for (const cd& s : quadraticRoots(kd, kp)) n += s.real() >= 0.0;
  return n;
}

// Multipliers outside the unit circle of the sampled loop: z^2 - (2 - k_p T^2/2 - k_d T) z
// + (1 - k_d T + k_p T^2/2) (trace and determinant of A - b k^T).
int countSampled(double kp, double kd, double T) {
  int n = 0;
  for (const cd& z :
       quadraticRoots(-(2.0 - 0.5 * kp * T * T - kd * T), 1.0 - kd * T + 0.5 * kp * T * T))
    n += std::abs(z) >= 1.0;
  return n;
}

// Unstable roots of s^2 + (k_d s + k_p) e^{-s tau} from the root engine.
int countDelayed(double kp, double kd, double tau) {
  RankOneDde s;
  s.A = Eigen::Matrix2d::Zero();
  s.A(0, 1) = 1.0;
  s.b = Eigen::Vector2d(0.0, 1.0);
  s.k = Eigen::Vector2d(-kp, -kd);
  s.tau = tau;
  RootOptions o;
  o.count = 1;
  return rightmostRoots(s, o).unstable;
}

double windowArea(const GainWindow& w) { return (w.x_hi - w.x_lo) * (w.y_hi - w.y_lo); }

double areaWith(const std::vector<Region>& regions, int unstable) {
  double a = 0.0;
  for (const Region& r : regions)
    if (r.unstable_roots == unstable) a += r.area;
  return a;
}

// Regions tile the window, each sample lies inside its region and has the region's count.
void expectPartition(const std::vector<Region>& regions, const GainWindow& w,
                     const std::function<int(double, double)>& count) {
  double total = 0.0;
  for (const Region& r : regions) {
    total += r.area;
    EXPECT_TRUE(insideRegion(r, r.sample)) << r.sample.transpose();
    EXPECT_EQ(count(r.sample[0], r.sample[1]), r.unstable_roots) << r.sample.transpose();
  }
  EXPECT_NEAR(total, windowArea(w), 1e-9 * windowArea(w));
}

}  // namespace

// s^2 + (k_d s + k_p) e^{-i w tau} = 0 at s = i w: k_p = w^2 cos(w tau), k_d = w sin(w tau);
// at s = 0: k_p = 0.
TEST(DBoundary, DelayedDoubleIntegratorCurvesAreTheClosedForm) {
  const double tau = 0.5;
  const GainWindow w{-1.0, 3.0, -1.0, 5.0};
  const std::vector<BoundaryCurve> curves = traceBoundary(doubleIntegrator(tau), w);
  int hopf = 0, stat = 0;
  for (const BoundaryCurve& c : curves) {
    ASSERT_GE(c.points.size(), 2u);
    if (c.kind == CrossingKind::kStatic) {
      ++stat;
      EXPECT_EQ(c.crossing_roots, 1);
      for (const CurvePoint& p : c.points) EXPECT_NEAR(p.x, 0.0, 1e-12);
      continue;
    }
    ASSERT_EQ(c.kind, CrossingKind::kHopf);
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const CurvePoint& p = c.points[i];
      // Interior points are exact samples; the first and the last may be cut at the frame.
      if (i > 0 && i + 1 < c.points.size()) {
        ++hopf;
        EXPECT_NEAR(p.x, p.omega * p.omega * std::cos(p.omega * tau), 1e-8 * (1.0 + std::abs(p.x)));
        EXPECT_NEAR(p.y, p.omega * std::sin(p.omega * tau), 1e-8 * (1.0 + std::abs(p.y)));
      }
      EXPECT_GE(p.x, w.x_lo - 1e-9);
      EXPECT_LE(p.x, w.x_hi + 1e-9);
      EXPECT_GE(p.y, w.y_lo - 1e-9);
      EXPECT_LE(p.y, w.y_hi + 1e-9);
    }
  }
  EXPECT_EQ(stat, 1);
  EXPECT_GT(hopf, 50);
}

// Without delay the boundaries are the lines k_p = 0 and k_d = 0 (k_p > 0): the stable region
// is the quadrant k_p, k_d > 0, k_p < 0 has one unstable root, k_p > 0 > k_d two.
TEST(DBoundary, UndelayedDoubleIntegratorRegionsAreTheQuadrants) {
  const GainWindow w{-1.0, 4.0, -2.0, 3.0};
  const auto count = [](double x, double y) { return countContinuous(x, y); };
  const std::vector<Region> regions =
      assembleRegions(traceBoundary(doubleIntegrator(0.0), w), w, count);
  ASSERT_EQ(regions.size(), 3u);
  expectPartition(regions, w, count);
  EXPECT_NEAR(areaWith(regions, 0), 4.0 * 3.0, 1e-9);
  EXPECT_NEAR(areaWith(regions, 1), 1.0 * 5.0, 1e-9);
  EXPECT_NEAR(areaWith(regions, 2), 4.0 * 2.0, 1e-9);
  for (const Region& r : regions) EXPECT_TRUE(r.holes.empty());
}

// Each curve's unstable side: a step across it to that side adds its crossing roots.
TEST(DBoundary, CrossingDirectionAddsTheCrossingRoots) {
  const GainWindow w{-1.0, 4.0, -2.0, 3.0};
  const std::vector<BoundaryCurve> curves = traceBoundary(doubleIntegrator(0.0), w);
  ASSERT_EQ(curves.size(), 2u);
  for (const BoundaryCurve& c : curves) {
    ASSERT_NE(c.unstable_side, 0) << crossingKindName(c.kind);
    const CurvePoint &p = c.points.front(), &q = c.points.back();
    const Eigen::Vector2d mid(0.5 * (p.x + q.x), 0.5 * (p.y + q.y));
    const Eigen::Vector2d left = Eigen::Vector2d(-(q.y - p.y), q.x - p.x).normalized();
    const Eigen::Vector2d u = mid + 1e-3 * c.unstable_side * left;
    const Eigen::Vector2d s = mid - 1e-3 * c.unstable_side * left;
    EXPECT_EQ(countContinuous(u[0], u[1]) - countContinuous(s[0], s[1]), c.crossing_roots)
        << crossingKindName(c.kind);
  }
}

// With delay the stable region is bounded by k_p = 0 and the Hopf arc w tau in [0, pi/2]
// (from (0, 0) to (0, pi / (2 tau)), k_d increasing): area = int k_p dk_d along the arc
// (Simpson's rule). The traced polyline deviates from the arc by at most flatness x the window
// size, so the area by at most that times the arc's length.
TEST(DBoundary, DelayedStableAreaIsTheHopfArcArea) {
  const double tau = 1.0;
  const GainWindow w{-0.5, 1.0, -0.5, 2.0};
  const auto count = [&](double x, double y) { return countDelayed(x, y, tau); };
  const std::vector<Region> regions =
      assembleRegions(traceBoundary(doubleIntegrator(tau), w), w, count);
  expectPartition(regions, w, count);
  const int n = 2000;  // even
  const double h = 0.5 * kPi / tau / n;
  double area = 0.0, length = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double om = i * h, c = std::cos(om * tau), s = std::sin(om * tau);
    const double dkp = 2.0 * om * c - om * om * tau * s, dkd = s + om * tau * c;  // d/dw
    const double wgt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    area += wgt * om * om * c * dkd;
    length += wgt * std::hypot(dkp, dkd);
  }
  area *= h / 3.0;
  length *= h / 3.0;
  const double tol = BoundaryOptions().flatness * std::max(w.x_hi - w.x_lo, w.y_hi - w.y_lo);
  EXPECT_NEAR(areaWith(regions, 0), area, tol * length);
  // The arc's apex k_d = pi / (2 tau) bounds the stable region.
  for (const Region& r : regions) {
    if (r.unstable_roots != 0) continue;
    for (const Eigen::Vector2d& v : r.vertices) EXPECT_LE(v[1], 0.5 * kPi / tau + 1e-6);
  }
}

// Sampled double integrator (Jury): stable for k_p > 0 and k_p T / 2 < k_d < 2 / T, a triangle
// of area 4 / T^3 bounded by the lines z = 1 (k_p = 0), z = -1 (k_d = 2 / T) and |z| = 1
// (det = 1: k_d = k_p T / 2).
TEST(DBoundary, SampledDoubleIntegratorStableTriangle) {
  const double T = 0.1;
  const GainWindow w{-50.0, 450.0, -5.0, 25.0};
  const auto count = [&](double x, double y) { return countSampled(x, y, T); };
  const std::vector<BoundaryCurve> curves = traceBoundary(doubleIntegrator(0.0, T), w);
  int sampled_line = 0;
  for (const BoundaryCurve& c : curves)
    if (c.kind == CrossingKind::kSampled && c.crossing_roots == 1) {
      ++sampled_line;
      for (const CurvePoint& p : c.points) EXPECT_NEAR(p.y, 2.0 / T, 1e-9);
    }
  EXPECT_EQ(sampled_line, 1);
  const std::vector<Region> regions = assembleRegions(curves, w, count);
  expectPartition(regions, w, count);
  EXPECT_NEAR(areaWith(regions, 0), 4.0 / (T * T * T), 1e-6 * 4.0 / (T * T * T));
}

TEST(DBoundary, EmptyWindowAndSingularConfigurationAreErrors) {
  const AffineLoop good = doubleIntegrator(0.2);
  EXPECT_THROW(traceBoundary(good, {0.0, 0.0, -5.0, 30.0}), std::invalid_argument);
  EXPECT_THROW(traceBoundary(good, {0.0, 1.0, 3.0, std::nan("")}), std::invalid_argument);
  EXPECT_THROW(assembleRegions({}, {1.0, 0.0, 0.0, 1.0}, [](double, double) { return 0; }),
               std::invalid_argument);
  const GainWindow w{-1.0, 3.0, -1.0, 5.0};
  auto message = [&](const AffineLoop& L) {
    try {
      traceBoundary(L, w);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  AffineLoop L = good;
  L.k2 = 2.0 * L.k1;  // the two gains in a fixed combination
  EXPECT_NE(message(L).find("fixed combination"), std::string::npos) << message(L);
  L = good;
  L.k1.setZero();
  L.k2.setZero();
  EXPECT_NE(message(L).find("do not enter"), std::string::npos) << message(L);
  // x3' = 0 beside the double integrator, out of the input's reach: lambda = 0 is a root of
  // D = lambda (lambda^2 + (k_d lambda + k_p) e^{-lambda tau}) for every gain.
  L = good;
  L.A = Eigen::Matrix3d::Zero();
  L.A(0, 1) = 1.0;
  L.b = Eigen::Vector3d(0.0, 1.0, 0.0);
  L.k0 = Eigen::Vector3d::Zero();
  L.k1 = Eigen::Vector3d(-1.0, 0.0, 0.0);
  L.k2 = Eigen::Vector3d(0.0, -1.0, 0.0);
  EXPECT_NE(message(L).find("lambda = 0 is a root for every gain"), std::string::npos)
      << message(L);
  L = good;
  L.b = Eigen::Vector3d::Ones();
  EXPECT_THROW(traceBoundary(L, w), std::invalid_argument);
}

TEST(Polygon, AreaInsideAndClip) {
  const std::vector<Eigen::Vector2d> sq = {{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  EXPECT_DOUBLE_EQ(polygonArea(sq), 2.0);
  EXPECT_DOUBLE_EQ(polygonArea({sq.rbegin(), sq.rend()}), -2.0);
  EXPECT_TRUE(insidePolygon(sq, {1.0, 0.5}));
  EXPECT_FALSE(insidePolygon(sq, {2.5, 0.5}));
  Region r;
  r.vertices = sq;
  r.holes = {{{0.5, 0.25}, {0.5, 0.75}, {1.0, 0.75}, {1.0, 0.25}}};
  EXPECT_FALSE(insideRegion(r, {0.75, 0.5}));
  EXPECT_TRUE(insideRegion(r, {1.5, 0.5}));
  // (-1, -1) -> (3, 3) enters [0, 2] x [0, 1] at t = 1/4 and leaves at y = 1: t = 1/2.
  double t0, t1;
  ASSERT_TRUE(clipSegmentToBox({-1, -1}, {3, 3}, {0, 0}, {2, 1}, t0, t1));
  EXPECT_DOUBLE_EQ(t0, 0.25);
  EXPECT_DOUBLE_EQ(t1, 0.5);
  EXPECT_FALSE(clipSegmentToBox({3, 0}, {3, 1}, {0, 0}, {2, 1}, t0, t1));
  ASSERT_TRUE(clipSegmentToBox({0.5, 0.5}, {1.0, 0.5}, {0, 0}, {2, 1}, t0, t1));
  EXPECT_EQ(t0, 0.0);
  EXPECT_EQ(t1, 1.0);
}
