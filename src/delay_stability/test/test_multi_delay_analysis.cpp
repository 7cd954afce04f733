// Tests of the generic analyses (multi_delay_analysis.h). Expectations are derived
// independently of the code under test, for x' = a x + b x(t - tau):
//   Hopf curve at fixed tau:  a = w cot(w tau), b = -w / sin(w tau);  static line a + b = 0;
//   delay margin:  tau* = arccos(-a / b) / sqrt(b^2 - a^2)  (|b| > |a|, a + b < 0);
//   rightmost root:  a + W_0(b tau e^{-a tau}) / tau  (Lambert W of dde_checks.h);
// and, for x' = -x(t - tau1) - x(t - tau2), the crossing condition worked out by hand.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_stability/dde_checks.h"
#include "delay_stability/multi_delay_analysis.h"

using namespace delay_stability;
using cd = std::complex<double>;

namespace {

// tau* of the closed form (0 unstable at tau = 0, inf no crossing).
double closedMargin(double a, double b) {
  if (a + b >= 0.0) return 0.0;
  if (std::abs(b) <= std::abs(a)) return INFINITY;
  return std::acos(-a / b) / std::sqrt(b * b - a * a);
}

template <class F>
double bisect(F g, double lo, double hi) {
  double glo = g(lo);
  for (int i = 0; i < 200 && hi - lo > 1e-15 * (1.0 + hi); ++i) {
    const double m = 0.5 * (lo + hi);
    const double gm = g(m);
    if ((gm < 0.0) == (glo < 0.0)) {
      lo = m;
      glo = gm;
    } else {
      hi = m;
    }
  }
  return 0.5 * (lo + hi);
}

std::string where(const CurvePoint& p) {
  std::ostringstream s;
  s << "omega " << p.omega << " x " << p.x << " y " << p.y;
  return s.str();
}

// Segments p-q and a-b cross (proper or touching).
bool crosses(double px, double py, double qx, double qy, const CurvePoint& a, const CurvePoint& b) {
  const auto orient = [](double ax, double ay, double bx, double by, double cx, double cy) {
    const double v = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    return (v > 0.0) - (v < 0.0);
  };
  const int o1 = orient(px, py, qx, qy, a.x, a.y), o2 = orient(px, py, qx, qy, b.x, b.y);
  const int o3 = orient(a.x, a.y, b.x, b.y, px, py), o4 = orient(a.x, a.y, b.x, b.y, qx, qy);
  return o1 != o2 && o3 != o4;
}

// Completeness against the chart: wherever two neighbouring chart cells differ in unstable
// roots, some traced curve crosses the segment between them. Returns the edges checked.
int expectChartAgrees(const DdeFamily& f, const GainWindow& w,
                      const std::vector<BoundaryCurve>& curves, int n) {
  // cells strictly inside the window (the curves end on its edges)
  const double ex = 1e-3 * (w.x_hi - w.x_lo), ey = 1e-3 * (w.y_hi - w.y_lo);
  const GridAxis ax{w.x_lo + ex, w.x_hi - ex, n}, ay{w.y_lo + ey, w.y_hi - ey, n};
  FamilyChartOptions o;
  o.threads = 2;
  const auto cells = familyChart(f, ax, ay, o);
  int checked = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int d = 0; d < 2; ++d) {
        const int i2 = i + (d == 0), j2 = j + (d == 1);
        if (i2 >= n || j2 >= n) continue;
        const FamilyChartCell &p = cells[i * n + j], &q = cells[i2 * n + j2];
        if (p.unstable_roots == q.unstable_roots) continue;
        ++checked;
        bool hit = false;
        for (const BoundaryCurve& c : curves)
          for (std::size_t k = 1; k < c.points.size() && !hit; ++k)
            hit = crosses(p.x, p.y, q.x, q.y, c.points[k - 1], c.points[k]);
        EXPECT_TRUE(hit) << "no traced curve between (" << p.x << ", " << p.y << ") with "
                         << p.unstable_roots << " and (" << q.x << ", " << q.y << ") with "
                         << q.unstable_roots << " unstable roots";
      }
  return checked;
}

// Points 1e-3 either side of a traced Hopf curve differ by 2 unstable roots in the chart, the
// more unstable one on the curve's unstable_side.
void expectSidesDiffer(const DdeFamily& f, const BoundaryCurve& c) {
  ASSERT_NE(c.unstable_side, 0);
  for (std::size_t i = 1; i + 1 < c.points.size(); i += c.points.size() / 5) {
    const CurvePoint& p = c.points[i];
    const double tx = c.points[i + 1].x - c.points[i - 1].x,
                 ty = c.points[i + 1].y - c.points[i - 1].y, tn = std::hypot(tx, ty);
    const double nx = -ty / tn * 1e-3, ny = tx / tn * 1e-3;
    const auto cells =
        familyChart(f, GridAxis{p.x - nx, p.x + nx, 2}, GridAxis{p.y - ny, p.y + ny, 2});
    const int right = cells[0].unstable_roots, left = cells[3].unstable_roots;
    EXPECT_EQ(std::abs(left - right), 2) << where(p);
    EXPECT_EQ(left > right, c.unstable_side > 0) << where(p);
  }
}

}  // namespace

// ------------------------------------------------------------------ chart

TEST(FamilyChart, CellsMatchLambertW) {
  const double tau = 1.0;
  const DdeFamily f = [&](double a, double b) { return checks::scalarMultiDelay(a, b, tau); };
  const GridAxis ax{-2.0, 1.0, 5}, ay{-3.0, 2.0, 4};
  FamilyChartOptions o;
  o.threads = 2;
  long last_done = 0, last_total = 0;
  o.progress = [&](long d, long t) {  // serialised, not necessarily in order
    last_done = std::max(last_done, d);
    last_total = t;
  };
  const auto cells = familyChart(f, ax, ay, o);
  ASSERT_EQ(cells.size(), 20u);
  EXPECT_EQ(last_done, 20);
  EXPECT_EQ(last_total, 20);
  for (int i = 0; i < ax.n; ++i)
    for (int j = 0; j < ay.n; ++j) {
      const FamilyChartCell& c = cells[i * ay.n + j];  // x outermost
      const double a = ax.at(i), b = ay.at(j);
      EXPECT_EQ(c.x, a);
      EXPECT_EQ(c.y, b);
      const cd lam = a + checks::lambertW(b * tau * std::exp(-a * tau), 0) / tau;
      EXPECT_NEAR(c.max_re, lam.real(), 1e-9 * (1.0 + std::abs(lam))) << a << " " << b;
      EXPECT_NEAR(c.omega, std::abs(lam.imag()), 1e-9 * (1.0 + std::abs(lam))) << a << " " << b;
      EXPECT_GE(c.omega, 0.0);
      // unstable count of the scalar equation: 0 when stable (closed-form margin > tau), else
      // 1 (real root: a + b > 0) or the pairs past the Hopf crossings at tau_k = tau* + 2 pi k/w
      const double m = closedMargin(a, b);
      if (a + b == 0.0) {
        // lambda = 0 is a root: marginal, neither count is asserted
      } else if (m > tau) {
        EXPECT_EQ(c.unstable_roots, 0) << a << " " << b;
      } else if (m < tau) {
        EXPECT_GE(c.unstable_roots, 1) << a << " " << b;
      }
      EXPECT_TRUE(c.converged);
    }
}

TEST(FamilyChart, WritesTheCsvHeaderAndRows) {
  const DdeFamily f = [](double a, double b) { return checks::scalarMultiDelay(a, b, 1.0); };
  const auto cells = familyChart(f, GridAxis{-1.0, 0.0, 2}, GridAxis{-0.5, -0.5, 1});
  const std::string path = testing::TempDir() + "family_chart.csv";
  writeFamilyChartCsv(path, cells, "kappa", "beta");
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "kappa,beta,max_re,unstable_roots,omega");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 2);
}

TEST(FamilyChart, RejectsBadAxesAndNamesThePoint) {
  const DdeFamily f = [](double a, double b) { return checks::scalarMultiDelay(a, b, 1.0); };
  try {
    familyChart(f, GridAxis{0.0, 1.0, 0}, GridAxis{0.0, 1.0, 2});
    ADD_FAILURE() << "n = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("chart axis x"), std::string::npos) << e.what();
  }
  const DdeFamily bad = [](double a, double b) {
    return checks::scalarMultiDelay(a, b, b < 0.5 ? 1.0 : -1.0);
  };
  try {
    familyChart(bad, GridAxis{0.0, 1.0, 2}, GridAxis{0.0, 1.0, 2});
    ADD_FAILURE() << "negative delay accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("y = 1"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------ boundary

TEST(FamilyBoundary, ScalarHopfCurveAndStaticLineInTheGainPlane) {
  const double tau = 1.0;
  const DdeFamily f = [&](double a, double b) { return checks::scalarMultiDelay(a, b, tau); };
  const GainWindow w{-2.0, 2.0, -3.0, 3.0};
  FamilyBoundaryOptions o;
  o.scan = 12;
  FamilyBoundaryStats st;
  const auto curves = familyBoundary(f, w, o, &st);
  int hopf = 0, stat = 0;
  bool hits_edge = false;
  for (const BoundaryCurve& c : curves) {
    ASSERT_GE(c.points.size(), 2u);
    for (const CurvePoint& p : c.points) {
      EXPECT_GE(p.x, w.x_lo);
      EXPECT_LE(p.x, w.x_hi);
      EXPECT_GE(p.y, w.y_lo);
      EXPECT_LE(p.y, w.y_hi);
      if (c.kind == CrossingKind::kStatic) {
        EXPECT_EQ(p.omega, 0.0);
        EXPECT_NEAR(p.x + p.y, 0.0, 1e-10) << where(p);
      } else {
        ASSERT_GT(p.omega, 0.0) << where(p);
        EXPECT_LE(relativeResidual(f(p.x, p.y), cd(0.0, p.omega)), 1e-13) << where(p);
        const double wt = p.omega * tau;
        EXPECT_NEAR(p.x, p.omega * std::cos(wt) / std::sin(wt), 1e-9 * (1.0 + std::abs(p.x)))
            << where(p);
        EXPECT_NEAR(p.y, -p.omega / std::sin(wt), 1e-9 * (1.0 + std::abs(p.y))) << where(p);
      }
    }
    if (c.kind == CrossingKind::kHopf) {
      ++hopf;
      EXPECT_EQ(c.crossing_roots, 2);
      // the window's only Hopf branch (0 < w tau < pi) leaves it at b = -3 exactly
      for (const CurvePoint& p : {c.points.front(), c.points.back()})
        hits_edge = hits_edge || std::abs(p.y + 3.0) < 1e-12;
      // it runs from near (1/tau, -1/tau) (w -> 0) to w tau ~ 2.28
      double wmin = 1e9, wmax = 0.0;
      for (const CurvePoint& p : c.points) {
        wmin = std::min(wmin, p.omega);
        wmax = std::max(wmax, p.omega);
      }
      EXPECT_LT(wmin, 0.1);
      const double wedge = bisect([](double x) { return x / std::sin(x) - 3.0; }, 1.0, 3.0);
      EXPECT_NEAR(wmax, wedge, 1e-9);
      expectSidesDiffer(f, c);
    } else {
      ++stat;
      EXPECT_EQ(c.crossing_roots, 1);
      const CurvePoint& p = c.points[c.points.size() / 2];
      const auto cells =
          familyChart(f, GridAxis{p.x - 1e-3, p.x + 1e-3, 2}, GridAxis{p.y - 1e-3, p.y + 1e-3, 2});
      EXPECT_EQ(std::abs(cells[0].unstable_roots - cells[3].unstable_roots), 1) << where(p);
    }
  }
  EXPECT_EQ(hopf, 1);
  EXPECT_GE(stat, 1);
  EXPECT_TRUE(hits_edge);
  EXPECT_GT(st.seeds_hopf, 0);
  EXPECT_GT(st.seeds_static, 0);
  // the static line covers the window's diagonal from (2, -2) to (-2, 2)
  double lo = 1e9, hi = -1e9;
  for (const BoundaryCurve& c : curves)
    if (c.kind == CrossingKind::kStatic)
      for (const CurvePoint& p : c.points) {
        lo = std::min(lo, p.x);
        hi = std::max(hi, p.x);
      }
  EXPECT_NEAR(lo, -2.0, 1e-12);
  EXPECT_NEAR(hi, 2.0, 1e-12);
}

// a = x^2 + y^2 - 1.5 (not affine), b = -2, tau = 1: the Hopf curve is the circle
// x^2 + y^2 = 1.5 + w cot w with w / sin w = 2; the static line a + b = 0 is the circle of
// radius sqrt(3.5), whose arcs cut the window's corners.
TEST(FamilyBoundary, ClosedCurveFromTheSeedScan) {
  const DdeFamily f = [](double x, double y) {
    return checks::scalarMultiDelay(x * x + y * y - 1.5, -2.0, 1.0);
  };
  const GainWindow w{-1.5, 1.5, -1.5, 1.5};
  FamilyBoundaryOptions o;
  o.scan = 8;
  const auto curves = familyBoundary(f, w, o);
  const double wh = bisect([](double x) { return x / std::sin(x) - 2.0; }, 0.5, 3.0);
  const double r2 = 1.5 + wh / std::tan(wh);
  int hopf = 0, arcs = 0;
  for (const BoundaryCurve& c : curves) {
    if (c.kind == CrossingKind::kStatic) {
      ++arcs;
      for (const CurvePoint& p : c.points) EXPECT_NEAR(p.x * p.x + p.y * p.y, 3.5, 1e-9);
      continue;
    }
    ++hopf;
    std::vector<double> ang;
    for (const CurvePoint& p : c.points) {
      EXPECT_NEAR(p.omega, wh, 1e-9);
      EXPECT_NEAR(p.x * p.x + p.y * p.y, r2, 1e-9);
      ang.push_back(std::atan2(p.y, p.x));
    }
    // closed: ends where it started, and goes all the way round
    EXPECT_NEAR(c.points.front().x, c.points.back().x, 1e-12);
    EXPECT_NEAR(c.points.front().y, c.points.back().y, 1e-12);
    std::sort(ang.begin(), ang.end());
    double gap = ang.front() + 2.0 * M_PI - ang.back();
    for (std::size_t i = 1; i < ang.size(); ++i) gap = std::max(gap, ang[i] - ang[i - 1]);
    EXPECT_LT(gap, 0.3);
  }
  EXPECT_EQ(hopf, 1);
  EXPECT_EQ(arcs, 4);
  EXPECT_GT(expectChartAgrees(f, w, curves, 16), 10);
}

// (a, tau) plane, b = -2: Hopf points at w = sqrt(b^2 - a^2), w tau = arccos(-a / b) + 2 pi k.
// With a 2 x 2 scan the k = 1 branch (a cap below tau = 4.5) is not seen by the scan (the count
// is 2 at both upper corners); it is found as the copy tau + 2 pi / w of the k = 0 branch.
TEST(FamilyBoundary, DelayAxisCopies) {
  const double b = -2.0;
  const DdeFamily f = [&](double a, double tau) { return checks::scalarMultiDelay(a, b, tau); };
  const GainWindow w{-1.5, 1.5, 0.05, 4.5};
  for (bool copies : {false, true}) {
    FamilyBoundaryOptions o;
    o.scan = 2;
    o.y_is_delay = copies;
    FamilyBoundaryStats st;
    const auto curves = familyBoundary(f, w, o, &st);
    std::set<int> ks;
    for (const BoundaryCurve& c : curves) {
      ASSERT_EQ(c.kind, CrossingKind::kHopf);  // a + b = 0 is outside the window
      for (const CurvePoint& p : c.points) {
        const double wc = std::sqrt(b * b - p.x * p.x);
        EXPECT_NEAR(p.omega, wc, 1e-9) << where(p);
        const double k = (p.omega * p.y - std::acos(-p.x / b)) / (2.0 * M_PI);
        EXPECT_NEAR(k, std::round(k), 1e-9) << where(p);
        ks.insert(static_cast<int>(std::round(k)));
      }
    }
    EXPECT_EQ(ks.count(0), 1u);
    EXPECT_EQ(ks.count(1), copies ? 1u : 0u);
    EXPECT_EQ(st.copies, copies ? 1 : 0);
  }
}

// Two delays on the axes: x' = -x(t - tau1) - x(t - tau2). At lambda = i w,
// e^{-i w tau1} + e^{-i w tau2} = -i w: the real parts give w tau2 = pi -+ w tau1 (mod 2 pi); only
// w tau2 = pi - w tau1 leaves sin(w tau1) + sin(w tau2) = 2 sin(w tau1) = w. So every Hopf point
// has w = 2 sin(w tau1) = 2 sin(w tau2) and w (tau1 + tau2) = pi (mod 2 pi); there is no static
// branch (D(0) = 2).
TEST(FamilyBoundary, TwoDelayAxes) {
  const DdeFamily f = [](double t1, double t2) {
    MultiDelayDde s;
    s.A0 = Eigen::MatrixXd::Zero(1, 1);
    DelayTerm a, b;
    a.tau = t1;
    a.A = Eigen::MatrixXd::Constant(1, 1, -1.0);
    b.tau = t2;
    b.A = Eigen::MatrixXd::Constant(1, 1, -1.0);
    s.terms = {a, b};
    return s;
  };
  const GainWindow w{0.1, 6.0, 0.1, 6.0};
  FamilyBoundaryOptions o;
  o.scan = 10;
  o.x_is_delay = o.y_is_delay = true;
  const auto curves = familyBoundary(f, w, o);
  ASSERT_GE(curves.size(), 2u);
  long n = 0;
  for (const BoundaryCurve& c : curves) {
    EXPECT_EQ(c.kind, CrossingKind::kHopf);
    for (const CurvePoint& p : c.points) {
      ++n;
      EXPECT_NEAR(p.omega, 2.0 * std::sin(p.omega * p.x), 1e-9) << where(p);
      EXPECT_NEAR(p.omega, 2.0 * std::sin(p.omega * p.y), 1e-9) << where(p);
      const double k = (p.omega * (p.x + p.y) - M_PI) / (2.0 * M_PI);
      EXPECT_NEAR(k, std::round(k), 1e-9) << where(p);
    }
  }
  EXPECT_GT(n, 50);
  EXPECT_GT(expectChartAgrees(f, w, curves, 20), 10);
}

// A 2-state system, the parameters inside the delayed matrix and the undelayed one:
// x1' = x2, x2' = -c x2 - k x1(t - tau), D = lambda^2 + c lambda + k e^{-lambda tau}. At i w:
// k cos(w tau) = w^2, k sin(w tau) = c w, so k = w^2 / cos(w tau), c = w tan(w tau); static:
// k = 0.
TEST(FamilyBoundary, TwoStateClosedForm) {
  const double tau = 0.5;
  const DdeFamily f = [&](double k, double c) {
    MultiDelayDde s;
    s.A0 = (Eigen::MatrixXd(2, 2) << 0.0, 1.0, 0.0, -c).finished();
    DelayTerm t;
    t.tau = tau;
    t.B = (Eigen::MatrixXd(2, 1) << 0.0, -k).finished();
    t.C = (Eigen::MatrixXd(1, 2) << 1.0, 0.0).finished();
    s.terms = {t};
    return s;
  };
  const GainWindow w{-1.0, 3.0, 0.1, 3.0};
  FamilyBoundaryOptions o;
  o.scan = 10;
  const auto curves = familyBoundary(f, w, o);
  int hopf = 0, stat = 0;
  for (const BoundaryCurve& c : curves) {
    for (const CurvePoint& p : c.points) {
      if (c.kind == CrossingKind::kStatic) {
        EXPECT_NEAR(p.x, 0.0, 1e-12) << where(p);
        continue;
      }
      const double wt = p.omega * tau;
      EXPECT_NEAR(p.x, p.omega * p.omega / std::cos(wt), 1e-9 * (1.0 + p.x)) << where(p);
      EXPECT_NEAR(p.y, p.omega * std::tan(wt), 1e-9 * (1.0 + p.y)) << where(p);
    }
    (c.kind == CrossingKind::kStatic ? stat : hopf) += 1;
    if (c.kind == CrossingKind::kHopf) expectSidesDiffer(f, c);
  }
  EXPECT_EQ(hopf, 1);
  EXPECT_EQ(stat, 1);
  EXPECT_GT(expectChartAgrees(f, w, curves, 16), 10);
}

TEST(FamilyBoundary, RejectsBadInput) {
  const DdeFamily f = [](double a, double b) { return checks::scalarMultiDelay(a, b, 1.0); };
  const auto msg = [&](const GainWindow& w, const FamilyBoundaryOptions& o) {
    try {
      familyBoundary(f, w, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg({1.0, 1.0, 0.0, 1.0}, {}).find("empty gain window"), std::string::npos);
  FamilyBoundaryOptions o;
  o.scan = 1;
  EXPECT_NE(msg({0.0, 1.0, 0.0, 1.0}, o).find("scan = 1"), std::string::npos);
  const DdeFamily bad = [](double a, double) { return checks::scalarMultiDelay(a, 1.0, -1.0); };
  try {
    familyBoundary(bad, {0.0, 1.0, 0.0, 1.0});
    ADD_FAILURE() << "negative delay accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at x = 0"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------ delay margin

TEST(FamilyDelayMargin, ScalarClosedForm) {
  for (const auto& ab : std::vector<std::pair<double, double>>{
           {-1.0, -2.0}, {0.5, -1.0}, {0.0, -1.0}, {-0.3, -5.0}, {2.0, -4.0}, {-1.0, 1.5}}) {
    const double a = ab.first, b = ab.second;
    const FamilyMarginResult r = familyDelayMargin(checks::scalarMultiDelay(a, b, 7.0), {0});
    const double want = closedMargin(a, b);
    EXPECT_NEAR(r.tau_margin, want, 1e-10 * (1.0 + want)) << a << " " << b;
    if (a + b < 0.0) {
      EXPECT_EQ(r.method, "crossing") << a << " " << b;
      EXPECT_NEAR(r.omega, std::sqrt(b * b - a * a), 1e-10) << a << " " << b;
      ASSERT_EQ(r.crossings.size(), 1u);
      // the root lambda_0 = a + b moves by d lambda / d tau = -b lambda_0 at tau = 0
      EXPECT_EQ(r.delay_helps, -b * (a + b) < 0.0) << a << " " << b;
    } else {
      EXPECT_EQ(r.method, "unstable at tau = 0");
      EXPECT_EQ(r.tau_margin, 0.0);
    }
  }
  const FamilyMarginResult inf = familyDelayMargin(checks::scalarMultiDelay(-2.0, 1.0, 1.0), {0});
  EXPECT_TRUE(std::isinf(inf.tau_margin));
  EXPECT_EQ(inf.method, "no crossing (stable for every tau)");
  EXPECT_TRUE(inf.crossings.empty());
  EXPECT_NEAR(inf.max_re_0, -1.0, 1e-12);
  EXPECT_FALSE(inf.delay_helps);  // -b (a + b) = 1 > 0: the root moves right
  const auto j = familyMarginJson(inf);
  EXPECT_TRUE(j["tau_margin"].is_null());
  EXPECT_EQ(j["method"], "no crossing (stable for every tau)");
  EXPECT_EQ(j["stable_without_delay"], true);
  const auto k =
      familyMarginJson(familyDelayMargin(checks::scalarMultiDelay(-1.0, -2.0, 1.0), {0}));
  EXPECT_NEAR(k["tau_margin"].get<double>(), closedMargin(-1.0, -2.0), 1e-10);
  ASSERT_EQ(k["crossings"].size(), 1u);
  EXPECT_NEAR(k["crossings"][0]["omega"].get<double>(), std::sqrt(3.0), 1e-10);
}

// Two decoupled states in one delayed term: two crossing frequencies, the margin is the smaller
// tau; a third, fixed delay in a stable decoupled state does not change it.
TEST(FamilyDelayMargin, SeveralCrossingsAndAFixedDelay) {
  MultiDelayDde s;
  s.A0 = Eigen::Vector3d(-1.0, -1.0, -1.0).asDiagonal();
  DelayTerm t;
  t.tau = 1.0;
  t.A = Eigen::Vector3d(-2.0, -3.0, 0.0).asDiagonal();
  DelayTerm fixed;
  fixed.tau = 0.4;
  fixed.A = Eigen::Vector3d(0.0, 0.0, -0.5).asDiagonal();
  s.terms = {fixed, t};
  const FamilyMarginResult r = familyDelayMargin(s, {1});
  ASSERT_EQ(r.crossings.size(), 2u);
  EXPECT_NEAR(r.crossings[0].tau, closedMargin(-1.0, -3.0), 1e-10);
  EXPECT_NEAR(r.crossings[0].omega, std::sqrt(8.0), 1e-10);
  EXPECT_NEAR(r.crossings[1].tau, closedMargin(-1.0, -2.0), 1e-10);
  EXPECT_NEAR(r.crossings[1].omega, std::sqrt(3.0), 1e-10);
  EXPECT_NEAR(r.tau_margin, closedMargin(-1.0, -3.0), 1e-10);
  EXPECT_EQ(r.method, "crossing");
}

// x' = -x(t - tau1) - x(t - tau2), tau2 fixed. At lambda = i w: e^{-i w tau1} = -i w - e^{-i w
// tau2}; |.| = 1 gives 1 + w^2 - 2 w sin(w tau2) = 1, i.e. w = 2 sin(w tau2). For tau2 = 0.5 no
// w > 0 solves it (sin u < u): stable for every tau1. For tau2 = 2 one w in (1, 1.5) does, and
// tau1 = (-arg(-i w - e^{-2 i w}) mod 2 pi) / w. At tau1 = 0, x' = -x - x(t - tau2) is stable.
TEST(FamilyDelayMargin, TwoDelaysWorkedByHand) {
  const auto sys = [](double tau2) {
    MultiDelayDde s;
    s.A0 = Eigen::MatrixXd::Zero(1, 1);
    DelayTerm t1, t2;
    t1.tau = 3.0;  // ignored (varied)
    t1.A = Eigen::MatrixXd::Constant(1, 1, -1.0);
    t2.tau = tau2;
    t2.A = Eigen::MatrixXd::Constant(1, 1, -1.0);
    s.terms = {t1, t2};
    return s;
  };
  const FamilyMarginResult none = familyDelayMargin(sys(0.5), {0});
  EXPECT_TRUE(std::isinf(none.tau_margin)) << none.tau_margin;
  EXPECT_TRUE(none.max_re_0 < 0.0);
  const double wc = bisect([](double x) { return x - 2.0 * std::sin(2.0 * x); }, 1.0, 1.5);
  double th = -std::arg(cd(0.0, -wc) - std::exp(cd(0.0, -2.0 * wc)));
  if (th <= 0.0) th += 2.0 * M_PI;
  const FamilyMarginResult r = familyDelayMargin(sys(2.0), {0});
  EXPECT_NEAR(r.omega, wc, 1e-10);
  EXPECT_NEAR(r.tau_margin, th / wc, 1e-10);
  EXPECT_EQ(r.method, "crossing");
}

TEST(FamilyDelayMargin, RejectsBadTermIndices) {
  const MultiDelayDde s = checks::scalarMultiDelay(-1.0, -2.0, 1.0);
  const auto msg = [&](const std::vector<int>& terms) {
    try {
      familyDelayMargin(s, terms);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg({}).find("no term index"), std::string::npos);
  EXPECT_NE(msg({1}).find("term index 1 out of range"), std::string::npos) << msg({1});
  EXPECT_NE(msg({-1}).find("out of range"), std::string::npos);
  EXPECT_NE(msg({0, 0}).find("given twice"), std::string::npos);
}

TEST(FamilyMarginChart, GridMatchesClosedForm) {
  const DdeFamily f = [](double a, double b) { return checks::scalarMultiDelay(a, b, 1.0); };
  const GridAxis ax{-2.0, 1.0, 4}, ay{-4.0, 1.0, 3};
  FamilyMarginChartOptions o;
  o.threads = 2;
  long calls = 0;
  o.progress = [&](long, long) { ++calls; };
  const auto pts = familyMarginChart(f, {0}, ax, ay, o);
  ASSERT_EQ(pts.size(), 12u);
  EXPECT_EQ(calls, 4);
  for (int i = 0; i < ax.n; ++i)
    for (int j = 0; j < ay.n; ++j) {
      const MarginPoint& p = pts[i * ay.n + j];
      EXPECT_EQ(p.x, ax.at(i));
      EXPECT_EQ(p.y, ay.at(j));
      const double want = closedMargin(p.x, p.y);
      if (std::isinf(want)) {
        EXPECT_TRUE(std::isinf(p.tau_margin)) << p.x << " " << p.y;
      } else {
        EXPECT_NEAR(p.tau_margin, want, 1e-10 * (1.0 + want)) << p.x << " " << p.y;
      }
      EXPECT_NEAR(p.max_re_0, p.x + p.y, 1e-10);
    }
  EXPECT_THROW(familyMarginChart(f, {2}, ax, ay, o), std::invalid_argument);
}
