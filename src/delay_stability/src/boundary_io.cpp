// Boundary, region and margin-map files. See include/delay_stability/boundary_io.h.
#include "delay_stability/boundary_io.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace delay_stability {

namespace {

std::string csvNum(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[40];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

std::ofstream openFile(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  return f;
}

void closeFile(std::ofstream& f, const std::string& path) {
  f.close();
  if (!f) throw std::runtime_error("writing '" + path + "' failed");
}

using sim_core::json::Json;
using sim_core::json::number;

Json ring(const std::vector<Eigen::Vector2d>& r) {
  Json a = Json::array();
  for (const auto& v : r) a.push_back(Json::array({number(v[0]), number(v[1])}));
  return a;
}

}  // namespace

void writeBoundaryCsv(const std::string& path, const std::vector<BoundaryCurve>& curves,
                      const std::string& x, const std::string& y) {
  std::ofstream f = openFile(path);
  f << "curve,kind,omega," << x << "," << y << "\n";
  for (std::size_t c = 0; c < curves.size(); ++c)
    for (const CurvePoint& p : curves[c].points)
      f << c << "," << crossingKindName(curves[c].kind) << "," << csvNum(p.omega) << ","
        << csvNum(p.x) << "," << csvNum(p.y) << "\n";
  closeFile(f, path);
}

void writeRegionsCsv(const std::string& path, const std::vector<Region>& regions,
                     const std::string& x, const std::string& y) {
  std::ofstream f = openFile(path);
  f << "region,unstable_roots,ring," << x << "," << y << "\n";
  for (std::size_t r = 0; r < regions.size(); ++r) {
    auto put = [&](const std::vector<Eigen::Vector2d>& ring, int k) {
      for (const auto& v : ring)
        f << r << "," << regions[r].unstable_roots << "," << k << "," << csvNum(v[0]) << ","
          << csvNum(v[1]) << "\n";
    };
    put(regions[r].vertices, 0);
    for (std::size_t h = 0; h < regions[r].holes.size(); ++h)
      put(regions[r].holes[h], static_cast<int>(h) + 1);
  }
  closeFile(f, path);
}

void writeMarginCsv(const std::string& path, const std::vector<MarginPoint>& pts,
                    const std::string& x, const std::string& y) {
  std::ofstream f = openFile(path);
  f << x << "," << y << ",tau_margin,omega,delay_helps\n";
  for (const MarginPoint& p : pts)
    f << csvNum(p.x) << "," << csvNum(p.y) << "," << csvNum(p.tau_margin) << "," << csvNum(p.omega)
      << "," << (p.delay_helps ? 1 : 0) << "\n";
  closeFile(f, path);
}

Json boundaryJson(const std::vector<BoundaryCurve>& curves, const std::vector<Region>& regions) {
  Json cs = Json::array(), points = Json::array(), rs = Json::array();
  long n = 0;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const BoundaryCurve& k = curves[c];
    n += static_cast<long>(k.points.size());
    const char* side = k.unstable_side > 0 ? "left" : (k.unstable_side < 0 ? "right" : "mixed");
    cs.push_back(Json{{"id", c},
                      {"kind", crossingKindName(k.kind)},
                      {"points", k.points.size()},
                      {"omega_first", number(k.points.front().omega)},
                      {"omega_last", number(k.points.back().omega)},
                      {"crossing_roots", k.crossing_roots},
                      {"unstable_side", side}});
    for (const CurvePoint& p : k.points)
      points.push_back(Json{{"curve", c},
                            {"kind", crossingKindName(k.kind)},
                            {"omega", number(p.omega)},
                            {"x", number(p.x)},
                            {"y", number(p.y)}});
  }
  for (const Region& g : regions) {
    Json holes = Json::array();
    for (const auto& h : g.holes) holes.push_back(ring(h));
    rs.push_back(Json{{"vertices", ring(g.vertices)},
                      {"holes", holes},
                      {"area", number(g.area)},
                      {"unstable_roots", g.unstable_roots},
                      {"sample", Json::array({number(g.sample[0]), number(g.sample[1])})}});
  }
  return Json{{"curves", cs}, {"point_count", n}, {"points", points}, {"regions", rs}};
}

Json marginJson(const std::vector<MarginPoint>& pts, const std::vector<double>& levels) {
  long stable0 = 0, every = 0, helps = 0;
  double hx0 = INFINITY, hx1 = -INFINITY, hy0 = INFINITY, hy1 = -INFINITY;
  double best = INFINITY, bx = NAN, by = NAN, tmax = 0.0;
  for (const MarginPoint& p : pts) {
    if (p.tau_margin > 0.0) ++stable0;
    if (std::isinf(p.tau_margin)) ++every;
    if (std::isfinite(p.tau_margin)) tmax = std::max(tmax, p.tau_margin);
    if (p.tau_margin > 0.0 && p.max_re_0 < best) {
      best = p.max_re_0;
      bx = p.x;
      by = p.y;
    }
    if (!p.delay_helps) continue;
    ++helps;
    hx0 = std::min(hx0, p.x);
    hx1 = std::max(hx1, p.x);
    hy0 = std::min(hy0, p.y);
    hy1 = std::max(hy1, p.y);
  }
  Json ls = Json::array();
  for (double level : levels) {
    long above = 0;
    for (const MarginPoint& p : pts) above += p.tau_margin > level;
    ls.push_back(Json{{"tau", number(level)}, {"points_above", above}});
  }
  return Json{{"points", pts.size()},
              {"stable_at_zero", stable0},
              {"stable_every_tau", every},
              {"largest_finite_margin", number(tmax)},
              {"best_max_re_0", number(best)},
              {"best_at", Json::array({number(bx), number(by)})},
              {"levels", ls},
              {"delay_helps", Json{{"points", helps},
                                   {"x_range", Json::array({number(hx0), number(hx1)})},
                                   {"y_range", Json::array({number(hy0), number(hy1)})}}}};
}

std::string sidecarName(const std::string& out, const std::string& suffix) {
  const auto dot = out.rfind(".csv");
  return (dot != std::string::npos && dot + 4 == out.size() ? out.substr(0, dot) : out) + suffix;
}

}  // namespace delay_stability
