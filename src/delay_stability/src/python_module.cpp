// The Python module `delay_stability` (its compiled part, delay_stability._delay_stability; the
// package's __init__.py re-exports it): the several-delay engine on numpy arrays, and system
// files with their roots, charts, boundaries and delay margins (issue 27). Built with Debian's
// pybind11; the GIL is released while the engine computes.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_stability/multi_delay_analysis.h"
#include "delay_stability/multi_delay_dde.h"
#include "delay_stability/system_file.h"

namespace py = pybind11;

namespace delay_stability {
namespace {

// One delayed term from Python: (A, tau) or (B, C, tau).
DelayTerm termFromPython(const py::handle& item, std::size_t index) {
  const std::string which = "terms[" + std::to_string(index) + "]";
  if (!py::isinstance<py::sequence>(item) || py::isinstance<py::str>(item))
    throw std::invalid_argument(which + ": a tuple (A, tau) or (B, C, tau) is allowed");
  const auto t = py::reinterpret_borrow<py::sequence>(item);
  DelayTerm term;
  if (t.size() == 2) {
    term.A = t[0].cast<Eigen::MatrixXd>();
    term.tau = t[1].cast<double>();
  } else if (t.size() == 3) {
    term.B = t[0].cast<Eigen::MatrixXd>();
    term.C = t[1].cast<Eigen::MatrixXd>();
    term.tau = t[2].cast<double>();
  } else {
    throw std::invalid_argument(which + ": a tuple (A, tau) or (B, C, tau) is allowed, got " +
                                std::to_string(t.size()) + " items");
  }
  return term;
}

// An axis from Python: (name, lo, hi, n) for grids, (name, lo, hi) for windows.
struct NamedAxis {
  std::string name;
  GridAxis axis;
};

int checkedThreads(int threads) {
  if (threads < 1 || threads > 256)
    throw std::invalid_argument("threads " + std::to_string(threads) + ": allowed 1 to 256");
  return threads;
}

void checkDistinct(const NamedAxis& x, const NamedAxis& y) {
  if (x.name == y.name)
    throw std::invalid_argument("x and y both name '" + x.name + "': two different names needed");
}

MultiDelayOptions rootOptions(int count, int nodes, int max_nodes) {
  MultiDelayOptions o;
  if (count < 1) throw std::invalid_argument("count " + std::to_string(count) + ": allowed >= 1");
  if (nodes < 0) throw std::invalid_argument("nodes " + std::to_string(nodes) + ": allowed >= 0");
  if (max_nodes < 4)
    throw std::invalid_argument("max_nodes " + std::to_string(max_nodes) + ": allowed >= 4");
  o.count = count;
  o.nodes = nodes;
  o.max_nodes = max_nodes;
  return o;
}

py::dict resultDict(const MultiDelayResult& r) {
  py::dict d;
  d["roots"] = py::cast(
      Eigen::VectorXcd(Eigen::VectorXcd::Map(r.roots.data(), static_cast<long>(r.roots.size()))));
  d["max_re"] = r.max_re;
  d["stable"] = r.unstable == 0;
  d["unstable_roots"] = r.unstable;
  d["converged"] = r.converged;
  d["nodes"] = r.nodes_used;
  d["residual"] = r.residual;
  d["size"] = r.size;
  return d;
}

py::dict rightmostRootsPy(const Eigen::MatrixXd& A0, const py::sequence& terms, int count,
                          int nodes, int max_nodes) {
  MultiDelayDde sys;
  sys.A0 = A0;
  for (std::size_t i = 0; i < terms.size(); ++i) sys.terms.push_back(termFromPython(terms[i], i));
  const MultiDelayOptions o = rootOptions(count, nodes, max_nodes);
  MultiDelayResult r;
  {
    py::gil_scoped_release release;
    r = rightmostRoots(sys, o);
  }
  return resultDict(r);
}

ValueMap overridesFrom(const py::kwargs& kw) {
  ValueMap m;
  for (const auto& item : kw) m[item.first.cast<std::string>()] = item.second.cast<double>();
  return m;
}

NamedAxis axisFrom(const py::tuple& t, bool with_n, const char* which) {
  const std::size_t want = with_n ? 4 : 3;
  if (t.size() != want)
    throw std::invalid_argument(std::string(which) + ": a tuple (name, lo, hi" +
                                (with_n ? ", n)" : ")") + " is allowed");
  NamedAxis a;
  a.name = t[0].cast<std::string>();
  a.axis.lo = t[1].cast<double>();
  a.axis.hi = t[2].cast<double>();
  a.axis.n = with_n ? t[3].cast<int>() : 2;
  if (!std::isfinite(a.axis.lo) || !std::isfinite(a.axis.hi))
    throw std::invalid_argument(std::string(which) + ": the ends must be finite");
  if (with_n && (a.axis.n < 1 || a.axis.n > 10000))
    throw std::invalid_argument(std::string(which) + ": n " + std::to_string(a.axis.n) +
                                ", allowed 1 to 10000");
  return a;
}

bool isDelay(const SystemFile& f, const std::string& name) {
  for (const auto& d : f.delays())
    if (d == name) return true;
  return false;
}

// The family (x, y) -> system of a file (SystemFile::at is safe to call from several threads).
DdeFamily familyOf(const SystemFile& f, const NamedAxis& x, const NamedAxis& y,
                   const ValueMap& fixed) {
  return [&f, fixed, xn = x.name, yn = y.name](double xv, double yv) {
    ValueMap v = fixed;
    v[xn] = xv;
    v[yn] = yv;
    return f.at(v).dde;
  };
}

std::vector<int> termsOf(const SystemPoint& p, const std::string& delay) {
  std::vector<int> idx;
  for (std::size_t i = 0; i < p.term_delay.size(); ++i)
    if (p.term_delay[i] == delay) idx.push_back(static_cast<int>(i));
  return idx;
}

class PySystem {
 public:
  explicit PySystem(const std::string& path) : file_(SystemFile::load(path)) {}

  const SystemFile& file() const { return file_; }

  py::dict roots(int count, int nodes, int max_nodes, const py::kwargs& kw) const {
    const ValueMap set = overridesFrom(kw);
    const MultiDelayOptions o = rootOptions(count, nodes, max_nodes);
    SystemPoint p;
    MultiDelayResult r;
    {
      py::gil_scoped_release release;
      p = file_.at(set);
      r = rightmostRoots(p.dde, o);
    }
    py::dict d = resultDict(r);
    if (file_.nonlinear()) d["equilibrium"] = py::cast(p.equilibrium);
    return d;
  }

  py::dict matrices(const py::kwargs& kw) const {
    const SystemPoint p = file_.at(overridesFrom(kw));
    py::list terms;
    for (std::size_t i = 0; i < p.dde.terms.size(); ++i) {
      const DelayTerm& t = p.dde.terms[i];
      const Eigen::MatrixXd A = t.A.size() ? t.A : Eigen::MatrixXd(t.B * t.C);
      terms.append(py::make_tuple(A, t.tau, p.term_delay[i]));
    }
    py::dict d;
    d["A0"] = p.dde.A0;
    d["terms"] = terms;
    d["values"] = p.values;
    if (file_.nonlinear()) d["equilibrium"] = p.equilibrium;
    return d;
  }

  py::dict chart(const py::tuple& xt, const py::tuple& yt, int threads, int count,
                 const py::kwargs& kw) const {
    const NamedAxis x = axisFrom(xt, true, "x"), y = axisFrom(yt, true, "y");
    checkDistinct(x, y);
    const ValueMap fixed = overridesFrom(kw);
    FamilyChartOptions o;
    o.threads = checkedThreads(threads);
    o.roots = rootOptions(count, 0, 200);
    std::vector<FamilyChartCell> cells;
    {
      py::gil_scoped_release release;
      cells = familyChart(familyOf(file_, x, y, fixed), x.axis, y.axis, o);
    }
    const long nx = x.axis.n, ny = y.axis.n;
    py::array_t<double> max_re({nx, ny}), omega({nx, ny});
    py::array_t<int> unstable({nx, ny});
    py::array_t<bool> converged({nx, ny});
    auto mr = max_re.mutable_unchecked<2>();
    auto om = omega.mutable_unchecked<2>();
    auto un = unstable.mutable_unchecked<2>();
    auto cv = converged.mutable_unchecked<2>();
    for (long i = 0; i < nx; ++i)
      for (long j = 0; j < ny; ++j) {
        const FamilyChartCell& c = cells[static_cast<std::size_t>(i * ny + j)];
        mr(i, j) = c.max_re;
        om(i, j) = c.omega;
        un(i, j) = c.unstable_roots;
        cv(i, j) = c.converged;
      }
    Eigen::VectorXd xs(nx), ys(ny);
    for (long i = 0; i < nx; ++i) xs(i) = x.axis.at(static_cast<int>(i));
    for (long j = 0; j < ny; ++j) ys(j) = y.axis.at(static_cast<int>(j));
    py::dict d;
    d["x_name"] = x.name;
    d["y_name"] = y.name;
    d["x"] = xs;
    d["y"] = ys;
    d["max_re"] = max_re;
    d["unstable_roots"] = unstable;
    d["omega"] = omega;
    d["converged"] = converged;
    return d;
  }

  py::list boundary(const py::tuple& xt, const py::tuple& yt, int scan,
                    const py::kwargs& kw) const {
    const NamedAxis x = axisFrom(xt, false, "x"), y = axisFrom(yt, false, "y");
    checkDistinct(x, y);
    const ValueMap fixed = overridesFrom(kw);
    GainWindow w{x.axis.lo, x.axis.hi, y.axis.lo, y.axis.hi};
    FamilyBoundaryOptions o;
    o.scan = scan;
    o.x_is_delay = isDelay(file_, x.name);
    o.y_is_delay = isDelay(file_, y.name);
    std::vector<BoundaryCurve> curves;
    {
      py::gil_scoped_release release;
      curves = familyBoundary(familyOf(file_, x, y, fixed), w, o);
    }
    py::list out;
    for (const BoundaryCurve& c : curves) {
      const long n = static_cast<long>(c.points.size());
      Eigen::VectorXd om(n), xs(n), ys(n);
      for (long i = 0; i < n; ++i) {
        om(i) = c.points[static_cast<std::size_t>(i)].omega;
        xs(i) = c.points[static_cast<std::size_t>(i)].x;
        ys(i) = c.points[static_cast<std::size_t>(i)].y;
      }
      py::dict d;
      d["kind"] = c.kind == CrossingKind::kStatic ? "static" : "hopf";
      d["omega"] = om;
      d[py::str(x.name)] = xs;
      d[py::str(y.name)] = ys;
      d["x"] = xs;
      d["y"] = ys;
      out.append(d);
    }
    return out;
  }

  py::dict delayMargin(const std::string& delay, const py::kwargs& kw) const {
    if (!isDelay(file_, delay)) {
      std::string known;
      for (const auto& d : file_.delays()) known += (known.empty() ? "" : ", ") + d;
      throw std::invalid_argument("delay '" + delay + "' is not a delay of " + file_.source() +
                                  "; its delays: " + known);
    }
    const ValueMap set = overridesFrom(kw);  // Python objects: before the GIL is released
    FamilyMarginResult r;
    {
      py::gil_scoped_release release;
      const SystemPoint p = file_.at(set);
      r = familyDelayMargin(p.dde, termsOf(p, delay));
    }
    py::dict d;
    d["tau_margin"] = r.tau_margin;
    d["omega"] = r.omega;
    d["method"] = r.method;
    d["max_re_0"] = r.max_re_0;
    py::list cr;
    for (const DelayCrossing& c : r.crossings) cr.append(py::make_tuple(c.omega, c.tau));
    d["crossings"] = cr;
    return d;
  }

 private:
  SystemFile file_;
};

}  // namespace
}  // namespace delay_stability

PYBIND11_MODULE(_delay_stability, m) {
  using namespace delay_stability;
  m.doc() =
      "Rightmost characteristic roots, charts, D-subdivision boundaries and delay margins "
      "of linear(ised) systems with several discrete delays (the delay_stability engine).";
  py::register_exception<SystemFileError>(m, "SystemFileError", PyExc_ValueError);
  m.def("rightmost_roots", &rightmostRootsPy, py::arg("A0"), py::arg("terms"), py::arg("count") = 6,
        py::arg("nodes") = 0, py::arg("max_nodes") = 200,
        "Rightmost roots of x'(t) = A0 x(t) + sum_k A_k x(t - tau_k). terms: a list of (A_k, "
        "tau_k) or (B_k, C_k, tau_k) with A_k = B_k C_k. Returns a dict: roots (complex array, "
        "largest real part first), max_re, stable, unstable_roots, converged, nodes, residual, "
        "size.");
  py::class_<PySystem>(m, "System", "A system file (YAML), loaded by load_system(path).")
      .def_property_readonly("source", [](const PySystem& s) { return s.file().source(); })
      .def_property_readonly("states", [](const PySystem& s) { return s.file().states(); })
      .def_property_readonly("parameters", [](const PySystem& s) { return s.file().parameters(); })
      .def_property_readonly("delays", [](const PySystem& s) { return s.file().delays(); })
      .def_property_readonly("nonlinear", [](const PySystem& s) { return s.file().nonlinear(); })
      .def_property_readonly("defaults", [](const PySystem& s) { return s.file().defaults(); })
      .def("roots", &PySystem::roots, py::arg("count") = 6, py::arg("nodes") = 0,
           py::arg("max_nodes") = 200,
           "Rightmost roots at the file's values, overridden by keyword arguments (parameter or "
           "delay names): the dict of rightmost_roots, with equilibrium for nonlinear systems.")
      .def("matrices", &PySystem::matrices,
           "The (linearised) matrices at the given values: dict A0, terms [(A, tau, delay name)], "
           "values, equilibrium (nonlinear).")
      .def("chart", &PySystem::chart, py::arg("x"), py::arg("y"), py::arg("threads") = 1,
           py::arg("count") = 6,
           "Stability chart: x and y are (name, lo, hi, n) of parameters or delays; other "
           "values as keyword arguments. Returns a dict: x, y (axes), max_re, unstable_roots, "
           "omega, converged (arrays of shape (nx, ny), x first).")
      .def("boundary", &PySystem::boundary, py::arg("x"), py::arg("y"), py::arg("scan") = 24,
           "Exact D-subdivision curves in the window x = (name, lo, hi), y = (name, lo, hi): a "
           "list of dicts kind ('static' or 'hopf'), omega, x, y (arrays).")
      .def("delay_margin", &PySystem::delayMargin, py::arg("delay"),
           "Delay margin of one delay of the file (the other delays fixed): dict tau_margin, "
           "omega, method, max_re_0, crossings [(omega, tau)].");
  m.def(
      "load_system", [](const std::string& path) { return PySystem(path); }, py::arg("path"),
      "Loads a system file (YAML; format in the delay_stability README).");
}
