// The YAML system file (see system_file.h): yaml-cpp reads it, GiNaC parses and differentiates
// its expressions, muparser evaluates the results (bytecode, constants folded) in at().
#include "delay_stability/system_file.h"

#include <yaml-cpp/yaml.h>

#include <ginac/ginac.h>
#include <muParser.h>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>

#include "sim_core/cli.h"

namespace delay_stability {

namespace {

// GiNaC's objects are reference counted without atomics and share global constants: every use
// of GiNaC (parse(), the symbolic evaluations, the derivatives, the destruction of a SystemFile)
// holds this lock, so that SystemFiles may be used from several threads. at() and rhs() do not
// use GiNaC.
std::recursive_mutex& ginacMutex() {
  static std::recursive_mutex m;
  return m;
}

const std::set<std::string>& reservedNames() {
  // Constants of GiNaC's syntax, the time t of NAME(t-DELAY), and the functions of both
  // evaluators (a name used as a variable in one and a function in the other would clash).
  static const std::set<std::string> r = {
      "t",    "I",     "Pi",   "Euler", "Catalan", "Digits", "sin",   "cos",   "tan",
      "asin", "acos",  "atan", "sinh",  "cosh",    "tanh",   "asinh", "acosh", "atanh",
      "exp",  "log",   "sqrt", "abs",   "pow",     "fabs",   "csgn",  "atan2", "ln",
      "log2", "log10", "sign", "rint",  "min",     "max",    "sum",   "avg",   "step"};
  return r;
}

// A name of states, parameters or delays: an identifier, no "__" (the delayed-state symbols use
// it), not a function or constant of the expression syntax.
bool validName(const std::string& s) {
  static const std::regex id("[A-Za-z][A-Za-z0-9_]*");
  return std::regex_match(s, id) && s.find("__") == std::string::npos;
}

std::string joinNames(const std::vector<std::string>& v) {
  std::string o;
  for (const auto& s : v) o += (o.empty() ? "" : ", ") + s;
  return o.empty() ? "(none)" : o;
}

std::string delayedSymbolName(const std::string& state, const std::string& delay) {
  return "zz__" + state + "__" + delay;
}

// The whole text as a finite number (the suite's number syntax, strtod), or false.
bool parseNumber(const std::string& t, double& v) {
  const std::optional<double> x = sim_core::cli::parseNumber(t);
  if (x) v = *x;
  return x.has_value();
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

}  // namespace

// One entry of the file: a number or an expression, with where it was written.
struct Entry {
  GiNaC::ex e;      // the expression (a numeric for a number: exact double)
  std::string key;  // e.g. "A0[1][0]"
  int line = 0;     // 1-based
};

// Expressions evaluated together: constants folded, the others compiled into one muparser
// expression list "e1, e2, ..." (one bytecode, one Eval).
class Bundle {
 public:
  void build(const std::vector<GiNaC::ex>& exprs, const std::map<std::string, double*>& vars,
             const std::vector<std::string>& keys) {
    size_ = exprs.size();
    constant_.assign(size_, 0.0);
    slots_.clear();
    std::string list;
    for (std::size_t i = 0; i < size_; ++i) {
      const GiNaC::ex v = exprs[i].evalf();
      if (GiNaC::is_a<GiNaC::numeric>(v) && GiNaC::ex_to<GiNaC::numeric>(v).is_real()) {
        constant_[i] = GiNaC::ex_to<GiNaC::numeric>(v).to_double();
        continue;
      }
      std::ostringstream o;
      o << GiNaC::csrc_double << exprs[i];
      list += (list.empty() ? "" : ", ") + o.str();
      slots_.push_back(i);
      keys_.push_back(i < keys.size() ? keys[i] : "");
    }
    if (slots_.empty()) return;
    parser_ = std::make_unique<mu::Parser>();
    parser_->DefineFun("pow", [](double a, double b) { return std::pow(a, b); });
    parser_->DefineFun("fabs", [](double a) { return std::fabs(a); });
    parser_->DefineFun("csgn", [](double a) { return a > 0 ? 1.0 : (a < 0 ? -1.0 : 0.0); });
    parser_->DefineFun("atan2", [](double a, double b) { return std::atan2(a, b); });
    parser_->DefineConst("Pi", M_PI);
    for (const auto& kv : vars) parser_->DefineVar(kv.first, kv.second);
    try {
      parser_->SetExpr(list);
      int n = 0;
      parser_->Eval(n);  // compiles (and checks) the bytecode
      if (n != static_cast<int>(slots_.size())) throw std::runtime_error("wrong count");
    } catch (const mu::Parser::exception_type& e) {
      throw SystemFileError("internal: the fast evaluator cannot compile '" + list +
                            "': " + e.GetMsg());
    }
  }
  void eval(double* out) const {
    for (std::size_t i = 0; i < size_; ++i) out[i] = constant_[i];
    if (slots_.empty()) return;
    int n = 0;
    const double* v = parser_->Eval(n);
    for (std::size_t j = 0; j < slots_.size(); ++j) out[slots_[j]] = v[j];
  }
  std::size_t size() const { return size_; }

 private:
  std::size_t size_ = 0;
  std::vector<double> constant_;
  std::vector<std::size_t> slots_;
  std::vector<std::string> keys_;
  std::unique_ptr<mu::Parser> parser_;
};

struct SystemFile::Impl {
  std::string source;
  std::vector<std::string> states, parameters, delays;
  std::vector<double> param_default;
  std::vector<int> delay_line;
  std::map<std::string, std::string> kindOf;  // name -> the key that declared it
  std::vector<Entry> delay_expr;              // per delay
  std::map<std::string, GiNaC::realsymbol> sym;
  std::vector<GiNaC::realsymbol> xs;               // x_i(t)
  std::vector<std::vector<GiNaC::realsymbol>> xd;  // [k][i]: x_i(t - tau_k)
  bool nonlinear = false;
  int n = 0;

  bool has_mass = false;
  std::vector<Entry> M;  // n x n row-major
  int mass_line = 0;

  // Linear: A0, and per term the delay index and A (n x n) or B (n x r), C (r x n).
  std::vector<Entry> A0;
  struct Term {
    int delay = 0;
    int rank = 0;  // 0: full A
    std::vector<Entry> A, B, C;
  };
  std::vector<Term> terms;

  // Nonlinear: rhs, its Jacobians J0 = df/dx(t), J[k] = df/dx(t - tau_k) (row-major), the
  // delays with a nonzero J[k], the equilibrium (given) or the guess.
  std::vector<Entry> rhs;
  std::vector<GiNaC::ex> J0;
  std::vector<std::vector<GiNaC::ex>> J;
  std::vector<int> active;
  std::vector<Entry> equilibrium;
  bool equilibrium_given = false;
  int equilibrium_line = 0;
  double equilibrium_tol = 1e-9;

  // Fast evaluation: variable storage (never reallocated after the bundles are built) and the
  // bundles; mu guards both (at() is safe to call from several threads, serialised here).
  std::vector<double> vars;
  std::map<std::string, double*> varptr;
  std::vector<Bundle> delay_b;  // one per delay (in order: later ones may use earlier ones)
  Bundle mass_b, lin_b, f_b, jac_b, eq_b;
  mutable std::mutex mu;

  [[noreturn]] void fail(int line, const std::string& key, const std::string& msg) const {
    throw SystemFileError(source + ":" + std::to_string(line) + ": " + key + ": " + msg);
  }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& msg) const {
    fail(node.Mark().line + 1, key, msg);
  }

  // ---- parsing ----
  Entry entry(const YAML::Node& node, const std::string& key, const std::vector<std::string>& known,
              bool allow_delayed) const;
  void matrix(const YAML::Node& node, const std::string& key, int rows, int cols,
              const std::vector<std::string>& known, std::vector<Entry>& out) const;
  std::vector<std::string> names(const YAML::Node& node, const std::string& key) const;
  YAML::Node need(const YAML::Node& root, const char* key) const;
  void addName(const YAML::Node& at, const std::string& key, const std::string& name);
  void parseNames(const YAML::Node& root);
  void parseLinear(const YAML::Node& root, const std::vector<std::string>& known);
  void parseNonlinear(const YAML::Node& root, const std::vector<std::string>& known);
  void compile();

  // ---- evaluation (mu held) ----
  ValueMap setValues(const ValueMap& overrides) const;
  void setHistory(const Eigen::VectorXd& x) const;
  Eigen::VectorXd evalF() const;
  Eigen::MatrixXd evalJacobianSum(std::vector<Eigen::MatrixXd>* parts) const;
  Eigen::VectorXd findEquilibrium(double& residual) const;
  struct Mass;
  Mass mass() const;
  void linearPoint(SystemPoint& p, const Mass& ms) const;
  void nonlinearPoint(SystemPoint& p, const Mass& ms) const;
  double* var(const std::string& name) const { return varptr.at(name); }
};

// ---------------------------------------------------------------------------------------------
// Parsing

std::vector<std::string> SystemFile::Impl::names(const YAML::Node& node,
                                                 const std::string& key) const {
  std::vector<std::string> out;
  if (!node.IsSequence()) fail(node, key, "expected a list of names, e.g. [x1, x2]");
  for (const auto& it : node) {
    if (!it.IsScalar()) fail(it, key, "expected a name");
    out.push_back(it.Scalar());
  }
  return out;
}

Entry SystemFile::Impl::entry(const YAML::Node& node, const std::string& key,
                              const std::vector<std::string>& known, bool allow_delayed) const {
  Entry en;
  en.key = key;
  en.line = node.Mark().line + 1;
  if (!node.IsScalar()) fail(node, key, "expected a number or an expression");
  std::string text = node.Scalar();
  double v = 0.0;
  if (parseNumber(text, v)) {
    en.e = GiNaC::numeric(v);
    return en;
  }
  GiNaC::symtab table;
  for (const auto& k : known) table[k] = sym.at(k);
  if (allow_delayed) {
    // NAME(t-DELAY) -> the symbol of the delayed state.
    static const std::regex delayed("([A-Za-z][A-Za-z0-9_]*)\\s*\\(\\s*t\\s*-\\s*([^)]*?)\\s*\\)");
    std::string outText;
    auto begin = std::sregex_iterator(text.begin(), text.end(), delayed);
    std::size_t last = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
      const std::smatch& m = *it;
      const std::string s = m[1], d = m[2];
      if (std::find(states.begin(), states.end(), s) == states.end())
        fail(node, key,
             "'" + m.str() + "': '" + s + "' is not a state; states: " + joinNames(states));
      if (std::find(delays.begin(), delays.end(), d) == delays.end())
        fail(node, key,
             "delayed state '" + m.str() + "': unknown delay '" + d +
                 "'; delays: " + joinNames(delays));
      outText += text.substr(last, m.position() - last) + delayedSymbolName(s, d);
      last = m.position() + m.length();
    }
    outText += text.substr(last);
    text = outText;
    for (std::size_t k = 0; k < delays.size(); ++k)
      for (std::size_t i = 0; i < states.size(); ++i)
        table[delayedSymbolName(states[i], delays[k])] = xd[k][i];
  }
  std::lock_guard<std::recursive_mutex> lock(ginacMutex());
  GiNaC::parser reader(table);
  try {
    en.e = reader(text);
  } catch (const std::exception& e) {
    std::string what = e.what();
    const std::size_t nl = what.find('\n');
    if (nl != std::string::npos) what = what.substr(0, nl);
    fail(node, key, "cannot parse '" + node.Scalar() + "': " + what);
  }
  std::vector<std::string> unknown;
  for (const auto& kv : reader.get_syms())
    if (!table.count(kv.first)) unknown.push_back(kv.first);
  if (!unknown.empty()) {
    std::vector<std::string> k = known;
    if (allow_delayed) k.push_back("NAME(t-DELAY) for a state NAME and a delay DELAY");
    fail(node, key,
         "unknown name" + std::string(unknown.size() > 1 ? "s " : " ") + joinNames(unknown) +
             " in '" + node.Scalar() + "'; known names: " + joinNames(k));
  }
  if (en.e.has(GiNaC::I)) fail(node, key, "'" + node.Scalar() + "' is not real (I)");
  return en;
}

void SystemFile::Impl::matrix(const YAML::Node& node, const std::string& key, int rows, int cols,
                              const std::vector<std::string>& known,
                              std::vector<Entry>& out) const {
  const std::string shape = std::to_string(rows) + " x " + std::to_string(cols);
  if (!node.IsSequence())
    fail(node, key, "expected a " + shape + " matrix (a list of rows, e.g. [[1, 0], [0, 1]])");
  if (static_cast<int>(node.size()) != rows)
    fail(node, key,
         "expected a " + shape + " matrix, got " + std::to_string(node.size()) + " rows");
  out.clear();
  for (int i = 0; i < rows; ++i) {
    const YAML::Node row = node[i];
    if (!row.IsSequence() || static_cast<int>(row.size()) != cols)
      fail(row, key,
           "expected a " + shape + " matrix: row " + std::to_string(i) + " has " +
               (row.IsSequence() ? std::to_string(row.size()) : std::string("no")) + " entries");
    for (int j = 0; j < cols; ++j)
      out.push_back(entry(row[j], key + "[" + std::to_string(i) + "][" + std::to_string(j) + "]",
                          known, false));
  }
}

namespace {

// The map's keys in file order; duplicate keys are an error.
std::vector<std::pair<std::string, YAML::Node>> orderedMap(const SystemFile::Impl& im,
                                                           const YAML::Node& node,
                                                           const std::string& key) {
  if (!node.IsMap()) im.fail(node, key, "expected a map (NAME: VALUE, ...)");
  std::vector<std::pair<std::string, YAML::Node>> out;
  std::set<std::string> seen;
  for (const auto& it : node) {
    const std::string k = it.first.as<std::string>();
    if (!seen.insert(k).second) im.fail(it.first, key, "duplicate name '" + k + "'");
    out.emplace_back(k, it.second);
  }
  return out;
}

}  // namespace

void SystemFile::Impl::compile() {
  // Variable storage: parameters, delays, states, delayed states.
  std::vector<std::string> all = parameters;
  all.insert(all.end(), delays.begin(), delays.end());
  all.insert(all.end(), states.begin(), states.end());
  for (const auto& d : delays)
    for (const auto& s : states) all.push_back(delayedSymbolName(s, d));
  vars.assign(all.size(), 0.0);
  for (std::size_t i = 0; i < all.size(); ++i) varptr[all[i]] = &vars[i];

  auto exprs = [](const std::vector<Entry>& v) {
    std::vector<GiNaC::ex> e;
    for (const auto& x : v) e.push_back(x.e);
    return e;
  };
  auto keys = [](const std::vector<Entry>& v) {
    std::vector<std::string> k;
    for (const auto& x : v) k.push_back(x.key);
    return k;
  };
  std::lock_guard<std::recursive_mutex> lock(ginacMutex());
  delay_b.resize(delays.size());
  for (std::size_t k = 0; k < delays.size(); ++k)
    delay_b[k].build({delay_expr[k].e}, varptr, {delay_expr[k].key});
  if (has_mass) mass_b.build(exprs(M), varptr, keys(M));
  if (!nonlinear) {
    std::vector<Entry> lin = A0;
    for (const auto& t : terms) {
      lin.insert(lin.end(), t.A.begin(), t.A.end());
      lin.insert(lin.end(), t.B.begin(), t.B.end());
      lin.insert(lin.end(), t.C.begin(), t.C.end());
    }
    lin_b.build(exprs(lin), varptr, keys(lin));
    return;
  }
  // Jacobians (exact, symbolic).
  J0.clear();
  J.assign(delays.size(), {});
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) J0.push_back(rhs[i].e.diff(xs[j]));
  active.clear();
  for (std::size_t k = 0; k < delays.size(); ++k) {
    bool nonzero = false;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        J[k].push_back(rhs[i].e.diff(xd[k][j]));
        nonzero = nonzero || !J[k].back().is_zero();
      }
    if (nonzero) active.push_back(static_cast<int>(k));
  }
  f_b.build(exprs(rhs), varptr, keys(rhs));
  std::vector<GiNaC::ex> jac = J0;
  for (std::size_t k = 0; k < delays.size(); ++k) jac.insert(jac.end(), J[k].begin(), J[k].end());
  jac_b.build(jac, varptr, {});
  eq_b.build(exprs(equilibrium), varptr, keys(equilibrium));
}

SystemFile SystemFile::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SystemFileError(path + ": cannot read the system file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

SystemFile SystemFile::parse(const std::string& yaml_text, const std::string& source) {
  std::lock_guard<std::recursive_mutex> lock(ginacMutex());  // before im: held while it dies
  auto im = std::make_unique<Impl>();
  im->source = source;
  YAML::Node loaded;
  try {
    loaded = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw SystemFileError(source + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  const YAML::Node root = loaded;  // const: operator[] must not add keys
  if (!root.IsMap())
    throw SystemFileError(source + ":1: the system file must be a map (states:, parameters:, ...)");
  static const std::vector<std::string> allowed = {
      "states", "M",           "parameters",        "delays",          "A0",         "A",
      "rhs",    "equilibrium", "equilibrium_guess", "equilibrium_tol", "description"};
  for (const auto& kv : orderedMap(*im, root, "(top level)"))
    if (std::find(allowed.begin(), allowed.end(), kv.first) == allowed.end())
      im->fail(kv.second, kv.first, "unknown key; allowed: " + joinNames(allowed));
  im->parseNames(root);
  std::vector<std::string> known = im->parameters;  // the names of the matrices
  known.insert(known.end(), im->delays.begin(), im->delays.end());
  if (root["M"]) {
    im->has_mass = true;
    im->mass_line = root["M"].Mark().line + 1;
    im->matrix(root["M"], "M", im->n, im->n, known, im->M);
  }
  const bool linear = static_cast<bool>(root["A0"]) || static_cast<bool>(root["A"]);
  im->nonlinear = static_cast<bool>(root["rhs"]);
  if (linear && im->nonlinear)
    im->fail(root["rhs"], "rhs", "give either A0 and A (linear) or rhs (nonlinear), not both");
  if (!linear && !im->nonlinear)
    throw SystemFileError(source + ": missing key 'A0' (linear system) or 'rhs' (nonlinear)");
  if (im->nonlinear)
    im->parseNonlinear(root, known);
  else
    im->parseLinear(root, known);
  im->compile();
  SystemFile f(std::move(im));
  f.defaults();  // every delay evaluates (> 0, finite) at the defaults
  return f;
}

YAML::Node SystemFile::Impl::need(const YAML::Node& root, const char* key) const {
  if (!root[key]) throw SystemFileError(source + ": missing key '" + key + "'");
  return root[key];
}

void SystemFile::Impl::addName(const YAML::Node& at, const std::string& key,
                               const std::string& name) {
  if (!validName(name) || reservedNames().count(name))
    fail(at, key,
         "'" + name +
             "' is not a valid name (a letter, then letters, digits or single '_'; not t, I, Pi "
             "or a function name)");
  if (kindOf.count(name))
    fail(at, key, "duplicate name '" + name + "' (already in " + kindOf[name] + ")");
  kindOf[name] = key;
  sym.emplace(name, GiNaC::realsymbol(name));
}

// states, parameters, delays (values or expressions of the parameters and earlier delays).
void SystemFile::Impl::parseNames(const YAML::Node& root) {
  const YAML::Node st = need(root, "states");
  states = names(st, "states");
  if (states.empty()) fail(st, "states", "needs at least one state");
  for (const auto& s : states) addName(st, "states", s);
  n = static_cast<int>(states.size());
  for (const auto& s : states) xs.push_back(sym.at(s));
  if (root["parameters"] && !root["parameters"].IsNull()) {
    for (const auto& kv : orderedMap(*this, root["parameters"], "parameters")) {
      addName(kv.second, "parameters", kv.first);
      double v = 0.0;
      if (!kv.second.IsScalar() || !parseNumber(kv.second.Scalar(), v))
        fail(kv.second, "parameters." + kv.first, "expected a finite number");
      parameters.push_back(kv.first);
      param_default.push_back(v);
    }
  }
  const YAML::Node dl = need(root, "delays");
  const auto delayNodes = orderedMap(*this, dl, "delays");
  for (const auto& kv : delayNodes) {
    addName(kv.second, "delays", kv.first);
    delays.push_back(kv.first);
  }
  // Delayed-state symbols (before any rhs is parsed).
  xd.resize(delays.size());
  for (std::size_t k = 0; k < delays.size(); ++k)
    for (const auto& s : states)
      xd[k].push_back(GiNaC::realsymbol(delayedSymbolName(s, delays[k])));
  std::vector<std::string> known = parameters;
  for (const auto& kv : delayNodes) {
    delay_expr.push_back(entry(kv.second, "delays." + kv.first, known, false));
    delay_line.push_back(kv.second.Mark().line + 1);
    known.push_back(kv.first);
  }
}

void SystemFile::Impl::parseLinear(const YAML::Node& root, const std::vector<std::string>& known) {
  for (const char* k : {"equilibrium", "equilibrium_guess", "equilibrium_tol"})
    if (root[k]) fail(root[k], k, "only for nonlinear systems (rhs:)");
  matrix(need(root, "A0"), "A0", n, n, known, A0);
  if (!root["A"] || root["A"].IsNull()) return;
  for (const auto& kv : orderedMap(*this, root["A"], "A")) {
    const std::string key = "A." + kv.first;
    const auto d = std::find(delays.begin(), delays.end(), kv.first);
    if (d == delays.end())
      fail(kv.second, key, "'" + kv.first + "' is not a delay; delays: " + joinNames(delays));
    Term t;
    t.delay = static_cast<int>(d - delays.begin());
    if (!kv.second.IsMap()) {
      matrix(kv.second, key, n, n, known, t.A);
      terms.push_back(std::move(t));
      continue;
    }
    for (const auto& f : orderedMap(*this, kv.second, key))
      if (f.first != "B" && f.first != "C")
        fail(f.second, key + "." + f.first, "unknown key; allowed: B, C (A = B C)");
    if (!kv.second["B"] || !kv.second["C"])
      fail(kv.second, key, "the factors need both B (n x r) and C (r x n)");
    const YAML::Node B = kv.second["B"];
    if (!B.IsSequence() || B.size() == 0 || !B[0].IsSequence() || B[0].size() == 0)
      fail(B, key + ".B", "expected an " + std::to_string(n) + " x r matrix (a list of rows)");
    t.rank = static_cast<int>(B[0].size());
    matrix(B, key + ".B", n, t.rank, known, t.B);
    matrix(kv.second["C"], key + ".C", t.rank, n, known, t.C);
    terms.push_back(std::move(t));
  }
}

void SystemFile::Impl::parseNonlinear(const YAML::Node& root,
                                      const std::vector<std::string>& known) {
  const YAML::Node r = root["rhs"];
  std::vector<std::string> rknown = known;
  rknown.insert(rknown.end(), states.begin(), states.end());
  std::map<std::string, YAML::Node> byState;
  for (const auto& kv : orderedMap(*this, r, "rhs")) {
    if (std::find(states.begin(), states.end(), kv.first) == states.end())
      fail(kv.second, "rhs." + kv.first,
           "'" + kv.first + "' is not a state; states: " + joinNames(states));
    byState[kv.first] = kv.second;
  }
  for (const auto& s : states) {
    if (!byState.count(s)) fail(r, "rhs", "missing the right-hand side of state '" + s + "'");
    rhs.push_back(entry(byState[s], "rhs." + s, rknown, true));
  }
  const bool given = static_cast<bool>(root["equilibrium"]);
  const bool guess = static_cast<bool>(root["equilibrium_guess"]);
  if (given == guess)
    throw SystemFileError(source +
                          ": a nonlinear system needs exactly one of 'equilibrium' (checked) or "
                          "'equilibrium_guess' (Newton)");
  const char* ek = given ? "equilibrium" : "equilibrium_guess";
  const YAML::Node e = root[ek];
  equilibrium_given = given;
  equilibrium_line = e.Mark().line + 1;
  if (!e.IsSequence() || static_cast<int>(e.size()) != n)
    fail(e, ek,
         "expected a list of " + std::to_string(n) +
             " values (one per state: " + joinNames(states) + ")");
  for (int i = 0; i < n; ++i)
    equilibrium.push_back(
        entry(e[i], std::string(ek) + "[" + std::to_string(i) + "]", known, false));
  if (root["equilibrium_tol"]) {
    const YAML::Node t = root["equilibrium_tol"];
    if (!t.IsScalar() || !parseNumber(t.Scalar(), equilibrium_tol) || !(equilibrium_tol > 0.0))
      fail(t, "equilibrium_tol", "expected a number > 0");
  }
}

// ---------------------------------------------------------------------------------------------
// Evaluation

ValueMap SystemFile::Impl::setValues(const ValueMap& overrides) const {
  for (const auto& kv : overrides) {
    const bool isParam =
        std::find(parameters.begin(), parameters.end(), kv.first) != parameters.end();
    const bool isDelay = std::find(delays.begin(), delays.end(), kv.first) != delays.end();
    if (!isParam && !isDelay)
      throw SystemFileError(source + ": unknown parameter or delay '" + kv.first +
                            "'; parameters: " + joinNames(parameters) +
                            "; delays: " + joinNames(delays));
    if (!std::isfinite(kv.second))
      throw SystemFileError(source + ": " + kv.first + " = " + fmt(kv.second) +
                            " is not a finite number");
  }
  ValueMap used;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const auto o = overrides.find(parameters[i]);
    const double v = o != overrides.end() ? o->second : param_default[i];
    *var(parameters[i]) = v;
    used[parameters[i]] = v;
  }
  for (std::size_t k = 0; k < delays.size(); ++k) {
    const auto o = overrides.find(delays[k]);
    double v = 0.0;
    if (o != overrides.end()) {
      v = o->second;
      if (!(v > 0.0))
        throw SystemFileError(source + ": delay " + delays[k] + " = " + fmt(v) +
                              ": a delay must be > 0 [s]");
    } else {
      delay_b[k].eval(&v);
      if (!std::isfinite(v) || !(v > 0.0))
        fail(delay_line[k], "delays." + delays[k],
             "the delay evaluates to " + fmt(v) + " [s]; a delay must be finite and > 0");
    }
    *var(delays[k]) = v;
    used[delays[k]] = v;
  }
  return used;
}

void SystemFile::Impl::setHistory(const Eigen::VectorXd& x) const {
  for (int i = 0; i < n; ++i) {
    *var(states[i]) = x(i);
    for (const auto& d : delays) *var(delayedSymbolName(states[i], d)) = x(i);
  }
}

Eigen::VectorXd SystemFile::Impl::evalF() const {
  Eigen::VectorXd f(n);
  f_b.eval(f.data());
  return f;
}

// J0 + sum_k J_k at the current variables (the Jacobian of f(x, x, ..., x)); the parts if asked.
Eigen::MatrixXd SystemFile::Impl::evalJacobianSum(std::vector<Eigen::MatrixXd>* parts) const {
  std::vector<double> v(jac_b.size());
  jac_b.eval(v.data());
  const std::size_t nn = static_cast<std::size_t>(n) * n;
  Eigen::MatrixXd sum(n, n);
  if (parts) parts->clear();
  for (std::size_t b = 0; b <= delays.size(); ++b) {
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) m(i, j) = v[b * nn + i * n + j];
    if (b == 0)
      sum = m;
    else
      sum += m;
    if (parts) parts->push_back(m);
  }
  return sum;
}

Eigen::VectorXd SystemFile::Impl::findEquilibrium(double& residual) const {
  Eigen::VectorXd x(n);
  eq_b.eval(x.data());
  const char* ek = equilibrium_given ? "equilibrium" : "equilibrium_guess";
  if (!x.allFinite()) fail(equilibrium_line, ek, "not finite at these values");
  if (!equilibrium_given) {
    for (int it = 0; it < 60; ++it) {
      setHistory(x);
      const Eigen::VectorXd f = evalF();
      const Eigen::MatrixXd Jm = evalJacobianSum(nullptr);
      if (!f.allFinite() || !Jm.allFinite()) break;
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Jm);
      const Eigen::VectorXd dx = lu.solve(-f);
      if (!dx.allFinite()) break;
      x += dx;
      if (dx.lpNorm<Eigen::Infinity>() <= 1e-14 * (1.0 + x.lpNorm<Eigen::Infinity>())) break;
    }
  }
  setHistory(x);
  const Eigen::VectorXd f = evalF();
  residual = f.allFinite() ? f.lpNorm<Eigen::Infinity>() : INFINITY;
  if (!(residual <= equilibrium_tol)) {
    std::ostringstream o;
    o.precision(10);
    o << (equilibrium_given ? "does not solve f = 0" : "Newton from the guess did not converge")
      << ": max |f(x)| = " << residual << " > equilibrium_tol " << equilibrium_tol << " at x = [";
    for (int i = 0; i < n; ++i) o << (i ? ", " : "") << x(i);
    o << "]";
    fail(equilibrium_line, ek, o.str());
  }
  return x;
}

// M (LU) at the current values; `any` false without a mass matrix.
struct SystemFile::Impl::Mass {
  Eigen::FullPivLU<Eigen::MatrixXd> lu;
  bool any = false;
  Eigen::MatrixXd apply(const Eigen::MatrixXd& m) const {
    return any ? Eigen::MatrixXd(lu.solve(m)) : m;
  }
};

SystemFile::Impl::Mass SystemFile::Impl::mass() const {
  Mass ms;
  if (!has_mass) return ms;
  Eigen::MatrixXd Mm(n, n);
  std::vector<double> v(static_cast<std::size_t>(n) * n);
  mass_b.eval(v.data());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Mm(i, j) = v[i * n + j];
  if (!Mm.allFinite()) fail(mass_line, "M", "not finite at these values");
  ms.lu.compute(Mm);
  if (!ms.lu.isInvertible() || ms.lu.rcond() < 1e-14)
    fail(mass_line, "M", "the mass matrix is singular at these values");
  ms.any = true;
  return ms;
}

void SystemFile::Impl::linearPoint(SystemPoint& p, const Mass& ms) const {
  std::vector<double> v(lin_b.size());
  lin_b.eval(v.data());
  std::size_t off = 0;
  // The next rows x cols entries (row-major), checked finite (src: their entries).
  auto take = [&](int rows, int cols, const std::vector<Entry>& src) {
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) {
        const double x = v[off + i * cols + j];
        if (!std::isfinite(x))
          fail(src[i * cols + j].line, src[i * cols + j].key,
               "evaluates to " + fmt(x) + " (not finite)");
        m(i, j) = x;
      }
    off += static_cast<std::size_t>(rows) * cols;
    return m;
  };
  p.dde.A0 = ms.apply(take(n, n, A0));
  for (const auto& t : terms) {
    DelayTerm d;
    d.tau = p.values.at(delays[t.delay]);
    if (t.rank == 0) {
      d.A = ms.apply(take(n, n, t.A));
    } else {
      d.B = ms.apply(take(n, t.rank, t.B));
      d.C = take(t.rank, n, t.C);
    }
    p.dde.terms.push_back(std::move(d));
    p.term_delay.push_back(delays[t.delay]);
  }
}

void SystemFile::Impl::nonlinearPoint(SystemPoint& p, const Mass& ms) const {
  p.equilibrium = findEquilibrium(p.equilibrium_residual);
  std::vector<Eigen::MatrixXd> parts;
  evalJacobianSum(&parts);
  for (std::size_t b = 0; b < parts.size(); ++b)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (!std::isfinite(parts[b](i, j)))
          fail(rhs[i].line, rhs[i].key,
               "its derivative d/d" + states[j] + (b == 0 ? "(t)" : "(t-" + delays[b - 1] + ")") +
                   " is not finite at the equilibrium");
  p.dde.A0 = ms.apply(parts[0]);
  for (int k : active) {
    DelayTerm d;
    d.tau = p.values.at(delays[k]);
    d.A = ms.apply(parts[k + 1]);
    p.dde.terms.push_back(std::move(d));
    p.term_delay.push_back(delays[k]);
  }
}

SystemPoint SystemFile::at(const ValueMap& overrides) const {
  const Impl& im = *impl_;
  std::lock_guard<std::mutex> lock(im.mu);
  SystemPoint p;
  p.values = im.setValues(overrides);
  const Impl::Mass ms = im.mass();
  if (im.nonlinear)
    im.nonlinearPoint(p, ms);
  else
    im.linearPoint(p, ms);
  return p;
}

// ---------------------------------------------------------------------------------------------
// GiNaC-side evaluation (the reference of at(), the derivatives of higher order)

namespace {

double toDouble(const GiNaC::ex& e, const std::string& what) {
  const GiNaC::ex v = e.evalf();
  if (!GiNaC::is_a<GiNaC::numeric>(v) || !GiNaC::ex_to<GiNaC::numeric>(v).is_real())
    throw SystemFileError(what + ": does not evaluate to a real number");
  return GiNaC::ex_to<GiNaC::numeric>(v).to_double();
}

}  // namespace

SystemPoint SystemFile::atSymbolic(const ValueMap& overrides) const {
  const Impl& im = *impl_;
  // The values (and the equilibrium) as at() finds them; the matrices from GiNaC.
  SystemPoint fast = at(overrides);
  std::lock_guard<std::recursive_mutex> lock(ginacMutex());
  GiNaC::exmap values;
  for (const auto& kv : fast.values) values[im.sym.at(kv.first)] = GiNaC::numeric(kv.second);
  if (im.nonlinear)
    for (int i = 0; i < im.n; ++i) {
      values[im.xs[i]] = GiNaC::numeric(fast.equilibrium(i));
      for (std::size_t k = 0; k < im.delays.size(); ++k)
        values[im.xd[k][i]] = GiNaC::numeric(fast.equilibrium(i));
    }
  const int n = im.n;
  auto mat = [&](const std::vector<GiNaC::ex>& e, int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j)
        m(i, j) = toDouble(e[i * cols + j].subs(values), im.source + ": entry");
    return m;
  };
  auto ents = [](const std::vector<Entry>& v) {
    std::vector<GiNaC::ex> e;
    for (const auto& x : v) e.push_back(x.e);
    return e;
  };
  Eigen::FullPivLU<Eigen::MatrixXd> lu;
  if (im.has_mass) lu.compute(mat(ents(im.M), n, n));
  auto applyM = [&](const Eigen::MatrixXd& m) {
    return im.has_mass ? Eigen::MatrixXd(lu.solve(m)) : m;
  };
  SystemPoint p;
  p.values = fast.values;
  p.equilibrium = fast.equilibrium;
  p.equilibrium_residual = fast.equilibrium_residual;
  p.term_delay = fast.term_delay;
  if (!im.nonlinear) {
    p.dde.A0 = applyM(mat(ents(im.A0), n, n));
    for (const auto& t : im.terms) {
      DelayTerm d;
      d.tau = p.values.at(im.delays[t.delay]);
      if (t.rank == 0) {
        d.A = applyM(mat(ents(t.A), n, n));
      } else {
        d.B = applyM(mat(ents(t.B), n, t.rank));
        d.C = mat(ents(t.C), t.rank, n);
      }
      p.dde.terms.push_back(d);
    }
    return p;
  }
  p.dde.A0 = applyM(mat(im.J0, n, n));
  for (int k : im.active) {
    DelayTerm d;
    d.tau = p.values.at(im.delays[k]);
    d.A = applyM(mat(im.J[k], n, n));
    p.dde.terms.push_back(d);
  }
  return p;
}

Eigen::VectorXd SystemFile::rhs(const Eigen::VectorXd& x, const ValueMap& overrides) const {
  const Impl& im = *impl_;
  if (!im.nonlinear) throw SystemFileError(im.source + ": rhs() needs a nonlinear system (rhs:)");
  if (x.size() != im.n)
    throw SystemFileError(im.source + ": rhs(): x has " + std::to_string(x.size()) +
                          " entries, the system " + std::to_string(im.n) + " states");
  std::lock_guard<std::mutex> lock(im.mu);
  im.setValues(overrides);
  im.setHistory(x);
  return im.evalF();
}

Eigen::VectorXd SystemFile::directionalDerivative(const Eigen::VectorXd& x,
                                                  const std::vector<Eigen::VectorXd>& directions,
                                                  const ValueMap& overrides) const {
  const Impl& im = *impl_;
  if (!im.nonlinear)
    throw SystemFileError(im.source + ": directionalDerivative() needs a nonlinear system");
  const int n = im.n;
  const std::size_t K = im.delays.size();
  const Eigen::Index len = static_cast<Eigen::Index>(n * (1 + K));
  if (x.size() != n)
    throw SystemFileError(im.source + ": directionalDerivative(): x needs " + std::to_string(n) +
                          " entries");
  for (const auto& v : directions)
    if (v.size() != len)
      throw SystemFileError(im.source + ": directionalDerivative(): each direction needs n (1 + " +
                            "number of delays) = " + std::to_string(len) + " entries");
  ValueMap values;
  {
    std::lock_guard<std::mutex> lock(im.mu);
    values = im.setValues(overrides);
  }
  std::lock_guard<std::recursive_mutex> lock(ginacMutex());
  // The variables z = (x(t), x(t - tau_1), ...), shifted along s_m v_m.
  std::vector<GiNaC::realsymbol> s;
  for (std::size_t m = 0; m < directions.size(); ++m) s.emplace_back("s__" + std::to_string(m));
  GiNaC::exmap shift, at0, vals;
  for (Eigen::Index j = 0; j < len; ++j) {
    const GiNaC::realsymbol& z = j < n ? im.xs[j] : im.xd[(j - n) / n][(j - n) % n];
    GiNaC::ex e = z;
    for (std::size_t m = 0; m < directions.size(); ++m)
      e += GiNaC::numeric(directions[m](j)) * s[m];
    shift[z] = e;
    vals[z] = GiNaC::numeric(x(j % n));
  }
  for (const auto& kv : values) vals[im.sym.at(kv.first)] = GiNaC::numeric(kv.second);
  for (const auto& sm : s) at0[sm] = 0;
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) {
    GiNaC::ex g = im.rhs[i].e.subs(shift);
    for (const auto& sm : s) g = g.diff(sm);
    out(i) = toDouble(g.subs(at0).subs(vals), im.source + ": " + im.rhs[i].key);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

SystemFile::SystemFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SystemFile::SystemFile(SystemFile&&) noexcept = default;
SystemFile& SystemFile::operator=(SystemFile&& o) noexcept {
  std::lock_guard<std::recursive_mutex> lock(ginacMutex());  // the old Impl's GiNaC objects
  impl_ = std::move(o.impl_);
  return *this;
}
SystemFile::~SystemFile() {
  if (!impl_) return;
  std::lock_guard<std::recursive_mutex> lock(ginacMutex());
  impl_.reset();
}

const std::string& SystemFile::source() const { return impl_->source; }
const std::vector<std::string>& SystemFile::states() const { return impl_->states; }
const std::vector<std::string>& SystemFile::parameters() const { return impl_->parameters; }
const std::vector<std::string>& SystemFile::delays() const { return impl_->delays; }
bool SystemFile::nonlinear() const { return impl_->nonlinear; }

ValueMap SystemFile::defaults() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->setValues({});
}

}  // namespace delay_stability
