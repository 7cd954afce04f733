// Boundary, region and margin-map files. See include/delay_stability/boundary_io.h.
#include "delay_stability/boundary_io.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "delay_stability/json_writer.h"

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

std::string ring(const std::vector<Eigen::Vector2d>& r) {
  std::string s = "[";
  for (std::size_t i = 0; i < r.size(); ++i)
    s += (i ? ", [" : "[") + jsonNumber(r[i][0], 15) + ", " + jsonNumber(r[i][1], 15) + "]";
  return s + "]";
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

std::string boundaryJson(const std::vector<BoundaryCurve>& curves,
                         const std::vector<Region>& regions) {
  std::ostringstream s;
  long points = 0;
  s << "\"curves\": [";
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const BoundaryCurve& k = curves[c];
    points += static_cast<long>(k.points.size());
    const char* side = k.unstable_side > 0 ? "left" : (k.unstable_side < 0 ? "right" : "mixed");
    s << (c ? ", " : "") << "{\"id\": " << c << ", \"kind\": \"" << crossingKindName(k.kind)
      << "\", \"points\": " << k.points.size()
      << ", \"omega_first\": " << jsonNumber(k.points.front().omega, 15)
      << ", \"omega_last\": " << jsonNumber(k.points.back().omega, 15)
      << ", \"crossing_roots\": " << k.crossing_roots << ", \"unstable_side\": \"" << side << "\"}";
  }
  s << "], \"point_count\": " << points << ", \"points\": [";
  bool first = true;
  for (std::size_t c = 0; c < curves.size(); ++c)
    for (const CurvePoint& p : curves[c].points) {
      s << (first ? "" : ", ") << "{\"curve\": " << c << ", \"kind\": \""
        << crossingKindName(curves[c].kind) << "\", \"omega\": " << jsonNumber(p.omega, 15)
        << ", \"x\": " << jsonNumber(p.x, 15) << ", \"y\": " << jsonNumber(p.y, 15) << "}";
      first = false;
    }
  s << "], \"regions\": [";
  for (std::size_t r = 0; r < regions.size(); ++r) {
    const Region& g = regions[r];
    s << (r ? ", " : "") << "{\"vertices\": " << ring(g.vertices) << ", \"holes\": [";
    for (std::size_t h = 0; h < g.holes.size(); ++h) s << (h ? ", " : "") << ring(g.holes[h]);
    s << "], \"area\": " << jsonNumber(g.area, 15) << ", \"unstable_roots\": " << g.unstable_roots
      << ", \"sample\": [" << jsonNumber(g.sample[0], 15) << ", " << jsonNumber(g.sample[1], 15)
      << "]}";
  }
  s << "]";
  return s.str();
}

std::string marginJson(const std::vector<MarginPoint>& pts, const std::vector<double>& levels) {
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
  std::ostringstream s;
  s << "\"points\": " << pts.size() << ", \"stable_at_zero\": " << stable0
    << ", \"stable_every_tau\": " << every
    << ", \"largest_finite_margin\": " << jsonNumber(tmax, 15)
    << ", \"best_max_re_0\": " << jsonNumber(best, 15) << ", \"best_at\": [" << jsonNumber(bx, 15)
    << ", " << jsonNumber(by, 15) << "], \"levels\": [";
  for (std::size_t i = 0; i < levels.size(); ++i) {
    long above = 0;
    for (const MarginPoint& p : pts) above += p.tau_margin > levels[i];
    s << (i ? ", " : "") << "{\"tau\": " << jsonNumber(levels[i], 15)
      << ", \"points_above\": " << above << "}";
  }
  s << "], \"delay_helps\": {\"points\": " << helps << ", \"x_range\": [" << jsonNumber(hx0, 15)
    << ", " << jsonNumber(hx1, 15) << "], \"y_range\": [" << jsonNumber(hy0, 15) << ", "
    << jsonNumber(hy1, 15) << "]}";
  return s.str();
}

std::string sidecarName(const std::string& out, const std::string& suffix) {
  const auto dot = out.rfind(".csv");
  return (dot != std::string::npos && dot + 4 == out.size() ? out.substr(0, dot) : out) + suffix;
}

}  // namespace delay_stability
