// Tests of the exact stability boundaries (trailer_boundary.h on d_boundary.h) and the delay
// margins (delay_margin.h) of the car-trailer loop (the generic D-subdivision on closed-form
// loops: delay_stability's test_d_subdivision.cpp), and of the boundary, delay-margin and
// margin-chart commands. Expectations come from elsewhere: the root engine's own characteristic
// determinant and spectra (closedLoop, sampledMap, rightmostRoots), grid charts, bisection on
// the spectral abscissa, the optimum documented in doc/stability.md.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "delay_stability/delay_margin.h"
#include "sim_core/json.h"
#include "sim_core/param_file.h"
#include "sim_testing/cli_run.h"
#include "trailer_control/trailer_boundary.h"
#include "trailer_control/trailer_stability_cli.h"
#include "trailer_model/car_trailer_params.h"

using namespace trailer_control;
using cd = std::complex<double>;

namespace {

const std::string kFull = std::string(VEHICLE_CONFIG_DIR) + "/car_trailer_full.yaml";
const std::string kRig = std::string(VEHICLE_CONFIG_DIR) + "/rig_1to10.yaml";
const delay_stability::GainWindow kFullWindow{-3.0, 0.5, -5.0, 30.0};
const delay_stability::GainWindow kRigWindow{-15.0, 1.0, -3.0, 25.0};

TrailerStability vehicle(const std::string& file, double V) {
  return TrailerStability(trailer_model::carTrailerParamsFromMap(sim_core::loadParamFile(file)), V);
}

// Scaled residual of det(z I - F) (the engine's map, no feedback term).
double mapResidual(const Eigen::MatrixXd& F, cd z) {
  delay_stability::RankOneDde s;
  s.A = F;
  s.b = Eigen::VectorXd::Zero(F.rows());
  s.k = Eigen::VectorXd::Zero(F.rows());
  return scaledResidual(s, z);
}

// Does the segment p-q meet the closed box (grown by 1e-9 of its size for rounding)?
bool segmentMeetsBox(double px, double py, double qx, double qy, double x0, double x1, double y0,
                     double y1) {
  const double gx = 1e-9 * (x1 - x0), gy = 1e-9 * (y1 - y0);
  double t0, t1;
  return delay_stability::clipSegmentToBox(Eigen::Vector2d(px, py), Eigen::Vector2d(qx, qy),
                                           Eigen::Vector2d(x0 - gx, y0 - gy),
                                           Eigen::Vector2d(x1 + gx, y1 + gy), t0, t1);
}

double stableArea(const TrailerBoundary& b) {
  double a = 0.0;
  for (const delay_stability::Region& r : b.regions)
    if (r.unstable_roots == 0) a += r.area;
  return a;
}

using sim_testing::CliRun;
CliRun cli(std::vector<std::string> args) {
  return sim_testing::runCli(runTrailerStability, "trailer_stability", std::move(args));
}

// Smallest tau with a root in Re >= 0: scan in steps, then bisection (independent of the
// crossing-frequency method).
double bisectionMargin(const delay_stability::RankOneDde& sys0, double tau_max, double step) {
  auto unstable = [&](double t) {
    delay_stability::RankOneDde s = sys0;
    s.tau = t;
    delay_stability::RootOptions ro;
    ro.count = 2;
    return rightmostRoots(s, ro).max_re >= 0.0;
  };
  if (unstable(0.0)) return 0.0;
  double lo = 0.0;
  for (double t = step; t <= tau_max; t += step) {
    if (unstable(t)) {
      double hi = t;
      for (int i = 0; i < 60 && hi - lo > 1e-10; ++i) {
        const double mid = 0.5 * (lo + hi);
        (unstable(mid) ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = t;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

// Every traced point is a crossing of the engine's own characteristic function: continuous
// points make det(i w I - A - e^{-i w tau} b k^T) vanish for the closed loop the root engine
// builds (filter as a measurement state, lag as an input state), sampled points make
// det(e^{i theta} I - F) vanish for the engine's exact sample-and-hold map.
TEST(DBoundary, PointsAreRootsOfTheEngineCharacteristicFunction) {
  const TrailerStability m = vehicle(kFull, -1.0);
  const double P2 = 10.0;
  std::vector<LoopOptions> cases(5);
  cases[1].tau = 0.1;
  cases[2].tau = 0.1;
  cases[2].T_f = 0.05;
  cases[2].T_a = 0.05;
  cases[3].T_s = 0.05;
  cases[4].T_s = 0.05;
  cases[4].tau = 0.08;
  cases[4].T_f = 0.05;
  cases[4].T_a = 0.03;
  for (const LoopOptions& o : cases) {
    const TrailerBoundary b = trailerBoundary(m, P2, o, kFullWindow, false);
    int checked[3] = {0, 0, 0};
    for (const delay_stability::BoundaryCurve& c : b.curves) {
      // Interior points are exact samples (the first and last may be clipped at the frame).
      for (std::size_t i = 1; i + 1 < c.points.size(); i += 7) {
        const delay_stability::CurvePoint& p = c.points[i];
        const delay_stability::RankOneDde sys = m.closedLoop({p.x, p.y, P2}, o);
        double res;
        if (o.T_s > 0.0) {
          const cd z = std::polar(1.0, p.omega * o.T_s);
          res = mapResidual(sampledMap(sys, o.T_s), z);
        } else {
          res = scaledResidual(sys, cd(0.0, p.omega));
        }
        EXPECT_LT(res, 1e-10) << crossingKindName(c.kind) << " omega " << p.omega << " at " << p.x
                              << ", " << p.y << " tau " << o.tau << " T_s " << o.T_s;
        ++checked[static_cast<int>(c.kind)];
      }
      if (c.kind == delay_stability::CrossingKind::kStatic) {
        for (const delay_stability::CurvePoint& p : c.points) {
          const delay_stability::RankOneDde sys = m.closedLoop({p.x, p.y, P2}, o);
          const double res = o.T_s > 0.0 ? mapResidual(sampledMap(sys, o.T_s), cd(1.0))
                                         : scaledResidual(sys, cd(0.0));
          EXPECT_LT(res, 1e-12);
          ++checked[0];
        }
      }
    }
    EXPECT_GT(checked[0], 0);
    EXPECT_GT(checked[o.T_s > 0.0 ? 2 : 1], 10);
  }
}

// The boundary polyline crosses every grid cell whose corners differ in stability.
TEST(DBoundary, AgreesWithTheGridChart) {
  struct Case {
    std::string file;
    double V;
    delay_stability::GainWindow w;
    LoopOptions o;
  };
  std::vector<Case> cases = {{kFull, -1.0, kFullWindow, {}},
                             {kFull, -2.0, kFullWindow, {0.1, 0.0, 0.0, 0.0}},
                             {kFull, -1.0, kFullWindow, {0.0, 0.05, 0.05, 0.0}},
                             {kRig, -0.3, kRigWindow, {0.03, 0.05, 0.0, 0.02}}};
  for (const Case& cs : cases) {
    const TrailerStability m = vehicle(cs.file, cs.V);
    const TrailerBoundary b = trailerBoundary(m, 10.0, cs.o, cs.w, false);
    const int n = 36;
    delay_stability::GridAxis gx{cs.w.x_lo, cs.w.x_hi, n}, gy{cs.w.y_lo, cs.w.y_hi, n};
    const std::vector<ChartPoint> pts = stabilityChart(m, 10.0, gx, gy, cs.o);
    auto st = [&](int i, int j) {
      const ChartPoint& p = pts[i * n + j];
      return p.unstable == 0 && p.max_re < 0.0;
    };
    int mixed = 0;
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j + 1 < n; ++j) {
        const int s = st(i, j) + st(i + 1, j) + st(i, j + 1) + st(i + 1, j + 1);
        if (s == 0 || s == 4) continue;
        ++mixed;
        const double x0 = gx.at(i), x1 = gx.at(i + 1), y0 = gy.at(j), y1 = gy.at(j + 1);
        bool hit = false;
        for (const delay_stability::BoundaryCurve& c : b.curves)
          for (std::size_t k = 1; k < c.points.size() && !hit; ++k)
            hit = segmentMeetsBox(c.points[k - 1].x, c.points[k - 1].y, c.points[k].x,
                                  c.points[k].y, x0, x1, y0, y1);
        EXPECT_TRUE(hit) << "cell [" << x0 << ", " << x1 << "] x [" << y0 << ", " << y1 << "]";
      }
    EXPECT_GT(mixed, 10);
  }
}

// Region counts confirmed by the engine at random points inside each region; the regions tile
// the window.
TEST(DBoundary, RegionsCarryTheEngineCount) {
  const TrailerStability m = vehicle(kFull, -1.0);
  for (const LoopOptions& o :
       {LoopOptions{}, LoopOptions{0.1, 0.0, 0.0, 0.0}, LoopOptions{0.04, 0.02, 0.05, 0.0}}) {
    const TrailerBoundary b = trailerBoundary(m, 10.0, o, kFullWindow);
    double total = 0.0;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(kFullWindow.x_lo, kFullWindow.x_hi),
        uy(kFullWindow.y_lo, kFullWindow.y_hi);
    for (const delay_stability::Region& r : b.regions) {
      total += r.area;
      EXPECT_TRUE(insideRegion(r, r.sample));
      int tested = 0;
      for (int k = 0; k < 4000 && tested < 6; ++k) {
        const Eigen::Vector2d q(ux(rng), uy(rng));
        if (!insideRegion(r, q)) continue;
        ++tested;
        EXPECT_EQ(m.spectrum({q[0], q[1], 10.0}, o, 1).unstable, r.unstable_roots)
            << "at " << q.transpose();
      }
    }
    EXPECT_NEAR(total, 3.5 * 35.0, 1e-6);
    EXPECT_GT(stableArea(b), 1.0);
  }
}

// Crossing direction: stepping off a curve to its unstable side adds the crossing roots (2 for a
// Hopf or sampled pair, 1 for the static line), by the engine's count on both sides.
TEST(DBoundary, CrossingDirectionMatchesTheEngineCount) {
  const TrailerStability m = vehicle(kFull, -1.0);
  int checked = 0;
  for (const LoopOptions& o :
       {LoopOptions{}, LoopOptions{0.1, 0.0, 0.0, 0.0}, LoopOptions{0.0, 0.0, 0.05, 0.0}}) {
    const TrailerBoundary b = trailerBoundary(m, 10.0, o, kFullWindow, false);
    for (const delay_stability::BoundaryCurve& c : b.curves) {
      if (c.unstable_side == 0) continue;
      for (std::size_t i = 1; i + 2 < c.points.size();
           i += std::max<std::size_t>(1, c.points.size() / 5)) {
        const delay_stability::CurvePoint &p = c.points[i], &q = c.points[i + 1];
        // Normal in window-scaled coordinates, left of the direction of travel.
        const double W = 3.5, H = 35.0;
        const Eigen::Vector2d d((q.x - p.x) / W, (q.y - p.y) / H);
        if (d.norm() < 1e-9) continue;
        const Eigen::Vector2d nl = Eigen::Vector2d(-d[1], d[0]).normalized() * 2e-4;
        const double mx = 0.5 * (p.x + q.x), my = 0.5 * (p.y + q.y);
        // Not next to the static line P_Y = 0 (the step would cross it as well).
        if (c.kind != delay_stability::CrossingKind::kStatic && std::abs(mx) < 1e-3 * W) continue;
        const double s = c.unstable_side;
        const int nu = m.spectrum({mx + s * nl[0] * W, my + s * nl[1] * H, 10.0}, o, 1).unstable;
        const int ns = m.spectrum({mx - s * nl[0] * W, my - s * nl[1] * H, 10.0}, o, 1).unstable;
        EXPECT_EQ(nu - ns, c.crossing_roots)
            << crossingKindName(c.kind) << " at " << mx << ", " << my << " tau " << o.tau;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10);
}

// The static line P_Y = 0 (a zero root: Y is not fed back otherwise) bounds the stable region.
TEST(DBoundary, StaticLineBoundsTheStableRegion) {
  const TrailerStability m = vehicle(kFull, -1.0);
  for (double tau : {0.0, 0.1}) {
    const TrailerBoundary b = trailerBoundary(m, 10.0, {tau, 0.0, 0.0, 0.0}, kFullWindow);
    int statics = 0;
    for (const delay_stability::BoundaryCurve& c : b.curves)
      if (c.kind == delay_stability::CrossingKind::kStatic) {
        ++statics;
        for (const delay_stability::CurvePoint& p : c.points) EXPECT_NEAR(p.x, 0.0, 1e-12);
      }
    EXPECT_EQ(statics, 1);
    int stable = 0;
    for (const delay_stability::Region& r : b.regions) {
      if (r.unstable_roots != 0) continue;
      ++stable;
      double ylo = 1e9, yhi = -1e9;
      for (const auto& v : r.vertices) {
        EXPECT_LE(v[0], 1e-9);
        if (std::abs(v[0]) < 1e-9) {
          ylo = std::min(ylo, v[1]);
          yhi = std::max(yhi, v[1]);
        }
      }
      EXPECT_GT(yhi - ylo, 1.0);  // a stretch of P_Y = 0 is an edge of the region
    }
    EXPECT_EQ(stable, 1);
  }
}

// Faster reversing, smaller stable domain (paper 000, Fig. 3).
TEST(DBoundary, StableAreaShrinksWithReversingSpeed) {
  double prev = std::numeric_limits<double>::infinity();
  for (double V : {-1.0, -2.0, -3.0}) {
    const TrailerBoundary b = trailerBoundary(vehicle(kFull, V), 10.0, {}, kFullWindow);
    const double a = stableArea(b);
    EXPECT_GT(a, 0.5);
    EXPECT_LT(a, prev * 0.95) << "V = " << V;
    prev = a;
  }
}

// The optima of doc/stability.md lie inside their stable regions.
TEST(DBoundary, DocumentedOptimaLieInside) {
  const TrailerStability m = vehicle(kFull, -1.0);
  struct Opt {
    double tau, x, y;
  };
  for (const Opt& o :
       {Opt{0.0, -0.599639, 6.076744}, Opt{0.1, -0.666591, 6.393773}, Opt{0.0, -0.6566, 6.182}}) {
    const TrailerBoundary b = trailerBoundary(m, 10.0, {o.tau, 0.0, 0.0, 0.0}, kFullWindow);
    int in = 0;
    for (const delay_stability::Region& r : b.regions)
      if (insideRegion(r, Eigen::Vector2d(o.x, o.y))) {
        ++in;
        EXPECT_EQ(r.unstable_roots, 0);
      }
    EXPECT_EQ(in, 1);
  }
}

// The singular configurations of the generic tracer are tested in delay_stability
// (test_d_subdivision.cpp); here the car-trailer entry point passes a bad window on as an error.
TEST(DBoundary, EmptyWindowIsAnError) {
  const TrailerStability m = vehicle(kFull, -1.0);
  EXPECT_THROW(trailerBoundary(m, 10.0, {}, {0.0, 0.0, -5.0, 30.0}), std::invalid_argument);
  EXPECT_THROW(trailerBoundary(m, 10.0, {}, {0.0, 1.0, 3.0, std::nan("")}), std::invalid_argument);
}

// The actuator lag is one exact extra state: a root of the lagged loop makes the plain 6-state
// determinant with the lagged loop gain e^{-lambda tau} / (1 + lambda T_a) vanish.
TEST(ActuatorLag, RootsSolveTheLaggedCharacteristicEquation) {
  const TrailerStability m = vehicle(kFull, -1.0);
  LoopOptions o;
  o.tau = 0.1;
  o.T_a = 0.08;
  const TrailerGains g{-0.6, 6.0, 10.0};
  const delay_stability::Spectrum s = m.spectrum(g, o, 6);
  ASSERT_EQ(s.roots.size(), 6u);
  const Eigen::VectorXd k = trailer_model::feedbackRow(g.P_Y, g.P_psi1, g.P_psi2);
  const auto& lin = m.linearisation();
  for (const cd& l : s.roots) {
    Eigen::MatrixXcd M = -lin.A.cast<cd>();
    const cd gain = std::exp(-l * o.tau) / (1.0 + l * o.T_a);
    for (int i = 0; i < 6; ++i) M(i, i) += l;
    M -= gain * lin.b.cast<cd>() * k.transpose().cast<cd>();
    double scale = 1.0;
    for (int i = 0; i < 6; ++i) scale *= M.row(i).norm();
    EXPECT_LT(std::abs(M.determinant()) / scale, 1e-9) << l;
  }
  // A slower actuator moves the rightmost root right here (less phase margin).
  LoopOptions o2 = o;
  o2.T_a = 0.3;
  EXPECT_GT(m.maxRe(g, o2), m.maxRe(g, o));
}

// Crossing-frequency margins equal bisection on the spectral abscissa (reverse and forward,
// filter and lag).
TEST(DelayMargin, EqualsBisectionOnTheSpectralAbscissa) {
  struct Case {
    double V;
    TrailerGains g;
    LoopOptions o;
  };
  const std::vector<Case> cases = {{-1.0, {-0.6, 6.08, 10.0}, {}},
                                   {-1.0, {-0.3, 3.0, 10.0}, {}},
                                   {-1.0, {-1.2, 8.0, 10.0}, {0.0, 0.05, 0.0, 0.0}},
                                   {-1.0, {-0.6, 6.0, 10.0}, {0.0, 0.05, 0.0, 0.05}},
                                   {-2.0, {-0.4, 5.0, 20.0}, {}},
                                   {1.0, {0.3, 1.0, 1.0}, {}},
                                   {2.0, {0.2, 0.5, 0.0}, {0.0, 0.0, 0.0, 0.05}}};
  int finite = 0;
  for (const Case& c : cases) {
    const TrailerStability m = vehicle(kFull, c.V);
    const delay_stability::DelayMarginResult r = trailerDelayMargin(m, c.g, c.o);
    delay_stability::RankOneDde sys = m.closedLoop(c.g, c.o);
    const double ref = bisectionMargin(sys, 4.0, 0.004);
    if (std::isinf(ref)) {
      EXPECT_TRUE(std::isinf(r.tau_margin) || r.tau_margin > 4.0) << r.tau_margin;
      continue;
    }
    ++finite;
    EXPECT_NEAR(r.tau_margin, ref, 1e-6)
        << "V " << c.V << " gains " << c.g.P_Y << ", " << c.g.P_psi1 << ", " << c.g.P_psi2;
    EXPECT_EQ(r.method, "crossing");
    if (r.tau_margin > 0.0) {
      // A root sits on the imaginary axis at the reported frequency.
      sys.tau = r.tau_margin;
      EXPECT_LT(scaledResidual(sys, cd(0.0, r.omega)), 1e-9);
    }
  }
  EXPECT_GE(finite, 5);
}

TEST(DelayMargin, UnstableWithoutDelayIsZero) {
  const TrailerStability m = vehicle(kFull, -1.0);
  const delay_stability::DelayMarginResult r = trailerDelayMargin(m, {0.1, 3.0, 10.0}, {});
  EXPECT_EQ(r.tau_margin, 0.0);
  EXPECT_TRUE(std::isnan(r.omega));
  EXPECT_GT(r.max_re_0, 0.0);
}

// A loop whose gain stays below 1 at every frequency is stable for every delay: x' = -x + 0.5
// u(t - tau), u = x (|G| = 0.5 / |1 + i w| < 1).
TEST(DelayMargin, SmallLoopGainIsStableForEveryDelay) {
  delay_stability::RankOneDde s;
  s.A = Eigen::MatrixXd::Constant(1, 1, -1.0);
  s.b = Eigen::VectorXd::Constant(1, 0.5);
  s.k = Eigen::VectorXd::Constant(1, 1.0);
  const delay_stability::DelayMarginResult r = delayMargin(s);
  EXPECT_TRUE(std::isinf(r.tau_margin));
  EXPECT_TRUE(r.crossing_omegas.empty());
  // x' = -x - 2 u(t - tau): |G| = 2 / |1 + i w| = 1 at w = sqrt(3), arg G = pi - atan(w):
  // tau = (pi - atan(sqrt 3)) / sqrt 3 = (2 pi / 3) / sqrt 3 (closed form).
  s.b[0] = -2.0;
  const delay_stability::DelayMarginResult q = delayMargin(s);
  EXPECT_NEAR(q.omega, std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(q.tau_margin, 2.0 * M_PI / 3.0 / std::sqrt(3.0), 1e-12);
}

// Margin map against the single-point margin and the delayed charts.
TEST(MarginMap, ConsistentWithChartsAndThePointMargin) {
  const TrailerStability m = vehicle(kFull, -1.0);
  const int n = 24;
  delay_stability::GridAxis gx{-2.5, 0.2, n}, gy{-2.0, 12.0, n};
  std::vector<double> xs, ys;
  for (int i = 0; i < n; ++i) xs.push_back(gx.at(i));
  for (int j = 0; j < n; ++j) ys.push_back(gy.at(j));
  const delay_stability::MarginMap map(trailerAffineLoop(m, 10.0, {}));
  const std::vector<delay_stability::MarginPoint> mp = map.grid(xs, ys, 2);
  const double taus[] = {0.0, 0.1, 0.2, 0.3};
  std::vector<std::vector<ChartPoint>> charts;
  for (double t : taus) charts.push_back(stabilityChart(m, 10.0, gx, gy, {t, 0.0, 0.0, 0.0}));
  int checked = 0;
  for (int k = 0; k < n * n; ++k) {
    const double tm = mp[k].tau_margin;
    bool allStable = true;
    for (std::size_t c = 0; c < charts.size(); ++c) {
      const ChartPoint& p = charts[c][k];
      const bool st = p.unstable == 0 && p.max_re < 0.0;
      allStable = allStable && st;
      if (tm > 0.0 && std::abs(tm - taus[c]) < 1e-6) continue;  // on the boundary
      if (tm > taus[c]) {
        EXPECT_TRUE(st) << "margin " << tm << " > tau " << taus[c];
      }
      if (allStable) {
        EXPECT_GT(tm, taus[c]) << "stable at every tau' <= " << taus[c];
      }
    }
    if (k % 37 == 0) {
      const delay_stability::DelayMarginResult r =
          trailerDelayMargin(m, {mp[k].x, mp[k].y, 10.0}, {});
      if (std::isfinite(r.tau_margin))
        EXPECT_NEAR(tm, r.tau_margin, 1e-7 * (1.0 + r.tau_margin));
      else
        EXPECT_TRUE(std::isinf(tm));
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
}

// "Delay helps": a small delay makes the decay faster where the map says so (engine), and the
// optimum over the gains improves with tau = 0.05 s (doc/stability.md: -0.4637 -> -0.4876).
TEST(MarginMap, DelayHelpsWhereMarked) {
  const TrailerStability m = vehicle(kFull, -1.0);
  const delay_stability::MarginMap map(trailerAffineLoop(m, 10.0, {}));
  int helps = 0, checked = 0;
  for (double x = -2.0; x < 0.0; x += 0.17)
    for (double y = 0.5; y < 10.0; y += 0.71) {
      const delay_stability::MarginPoint p = map.at(x, y);
      if (!(p.tau_margin > 0.01)) continue;
      const double m0 = m.maxRe({x, y, 10.0}, {});
      const double m1 = m.maxRe({x, y, 10.0}, {1e-3, 0.0, 0.0, 0.0});
      EXPECT_NEAR(p.max_re_0, m0, 1e-8 * (1.0 + std::abs(m0)));
      if (std::abs(m1 - m0) < 1e-9) continue;  // too flat to tell
      EXPECT_EQ(p.delay_helps, m1 < m0) << x << ", " << y << ": " << m0 << " -> " << m1;
      helps += p.delay_helps;
      ++checked;
    }
  EXPECT_GT(checked, 50);
  EXPECT_GT(helps, 5);
  const delay_stability::OptimumResult o0 = optimiseGains(m, 10.0, {}, defaultGainBox());
  const delay_stability::OptimumResult o1 =
      optimiseGains(m, 10.0, {0.05, 0.0, 0.0, 0.0}, defaultGainBox());
  EXPECT_LT(o1.f, o0.f - 0.02);
}

TEST(BoundaryCli, CsvJsonAndErrors) {
  const std::string out = "/tmp/trailer_boundary_test_b.csv";
  CliRun r = cli({"boundary", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "-3:0.5",
                  "--ppsi1", "-5:30", "--delay", "0.1", "--lag", "0.02", "--out", out, "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const sim_core::json::Json j = sim_core::json::parse(r.out);
  ASSERT_TRUE(j["curves"].is_array());
  EXPECT_FALSE(j["curves"].empty());
  const auto& p0 = j["points"].at(0);
  EXPECT_EQ(p0["curve"], 0);
  EXPECT_EQ(p0["kind"], "static");
  EXPECT_EQ(p0["omega"].get<double>(), 0.0);
  EXPECT_TRUE(p0["x"].is_number());
  std::size_t points = 0;
  for (const auto& c : j["curves"]) points += c["points"].get<std::size_t>();
  EXPECT_EQ(j["point_count"].get<std::size_t>(), points);
  EXPECT_EQ(j["points"].size(), points);
  ASSERT_FALSE(j["regions"].empty());
  EXPECT_TRUE(j["regions"][0]["vertices"].at(0).is_array());
  int stable_regions = 0;
  for (const auto& g : j["regions"]) stable_regions += g["unstable_roots"] == 0;
  EXPECT_GT(stable_regions, 0);
  EXPECT_EQ(j["lag"].get<double>(), 0.02);
  EXPECT_EQ(j["window"]["PY"], sim_core::json::Json::array({-3.0, 0.5}));
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "curve,kind,omega,PY,Ppsi1");
  int hopf = 0, stat = 0;
  while (std::getline(f, line)) {
    hopf += line.find(",hopf,") != std::string::npos;
    stat += line.find(",static,") != std::string::npos;
  }
  EXPECT_GT(hopf, 50);
  EXPECT_EQ(stat, 2);
  r = cli({"boundary", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "-3:0.5",
           "--ppsi1", "-5:30", "--sample", "0.05", "--out", out});
  ASSERT_EQ(r.rc, 0) << r.err;
  f = std::ifstream(out);
  std::stringstream all;
  all << f.rdbuf();
  EXPECT_NE(all.str().find(",sampled,"), std::string::npos);

  r = cli({"boundary", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "0:-3",
           "--ppsi1", "-5:30", "--out", out});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--py"), std::string::npos);
  EXPECT_NE(r.err.find("empty"), std::string::npos);
  r = cli({"boundary", "--params", kFull, "--speed", "-1", "--ppsi2", "nan", "--py", "-3:0",
           "--ppsi1", "-5:30", "--out", out});
  EXPECT_EQ(r.rc, 2);
  r = cli({"boundary", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "-3:0",
           "--ppsi1", "-5:30", "--lag", "-1", "--out", out});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("lag"), std::string::npos);
  r = cli({"boundary", "--help"});
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("boundary"), std::string::npos);
}

TEST(BoundaryCli, DelayMarginAndMarginChart) {
  CliRun r = cli(
      {"delay-margin", "--params", kFull, "--speed", "-1", "--gains", "-0.6,6.08,10", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  sim_core::json::Json j = sim_core::json::parse(r.out);
  EXPECT_EQ(j["method"], "crossing");
  const TrailerStability m = vehicle(kFull, -1.0);
  const double ref = bisectionMargin(m.closedLoop({-0.6, 6.08, 10.0}, {}), 2.0, 0.004);
  ASSERT_TRUE(j["tau_margin"].is_number());
  EXPECT_NEAR(j["tau_margin"].get<double>(), ref, 1e-6);
  r = cli({"delay-margin", "--params", kFull, "--speed", "-1", "--gains", "0.1,3,10", "--json"});
  ASSERT_EQ(r.rc, 0);
  j = sim_core::json::parse(r.out);
  EXPECT_EQ(j["tau_margin"].get<double>(), 0.0);  // unstable without delay
  EXPECT_TRUE(j["omega"].is_null());
  r = cli({"delay-margin", "--params", kFull, "--speed", "-1", "--gains", "0.1,3", "--json"});
  EXPECT_EQ(r.rc, 2);
  r = cli({"delay-margin", "--params", kFull, "--speed", "-1", "--gains", "0.1,3,10", "--delay",
           "0.1"});
  EXPECT_EQ(r.rc, 2);  // the margin is the delay: no --delay

  const std::string out = "/tmp/trailer_boundary_test_m.csv";
  r = cli({"margin-chart", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "-2:0:11",
           "--ppsi1", "0:10:11", "--levels", "0.05,0.1", "--out", out, "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  j = sim_core::json::parse(r.out);
  EXPECT_EQ(j["points"], 121);
  EXPECT_TRUE(j["delay_helps"]["points"].is_number_integer());
  ASSERT_EQ(j["levels"].size(), 2u);
  EXPECT_EQ(j["levels"][1]["tau"].get<double>(), 0.1);
  EXPECT_LE(j["levels"][1]["points_above"], j["levels"][0]["points_above"]);
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "PY,Ppsi1,tau_margin,omega,delay_helps");
  int rows = 0, zero = 0;
  while (std::getline(f, line)) {
    ++rows;
    zero += line.find(",0,nan,0") != std::string::npos;
  }
  EXPECT_EQ(rows, 121);
  EXPECT_GT(zero, 0);
  r = cli({"margin-chart", "--params", kFull, "--speed", "-1", "--ppsi2", "10", "--py", "-2:0:11",
           "--ppsi1", "0:10:11", "--levels", "0.05,-1", "--out", out});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--levels"), std::string::npos);
}

// chart --png writes and draws the exact boundary of its window.
TEST(BoundaryCli, ChartPngDrawsTheExactBoundary) {
  const std::string out = "/tmp/trailer_boundary_test_c.csv",
                    png = "/tmp/trailer_boundary_test_c.png";
  std::remove(png.c_str());
  const CliRun r =
      cli({"chart", "--params", kRig, "--speed", "-0.3", "--ppsi2", "10", "--py", "-15:1:21",
           "--ppsi1", "-3:25:21", "--delay", "0.03", "--out", out, "--png", png, "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(sim_core::json::parse(r.out)["boundary"], "/tmp/trailer_boundary_test_c_boundary.csv");
  EXPECT_TRUE(std::ifstream(png).good());
  std::ifstream reg("/tmp/trailer_boundary_test_c_regions.csv");
  std::string line;
  std::getline(reg, line);
  EXPECT_EQ(line, "region,unstable_roots,ring,PY,Ppsi1");
  bool stable = false;
  while (std::getline(reg, line)) {
    std::stringstream ss(line);
    std::string region, roots;
    std::getline(ss, region, ',');
    std::getline(ss, roots, ',');
    stable = stable || roots == "0";
  }
  EXPECT_TRUE(stable);
}
