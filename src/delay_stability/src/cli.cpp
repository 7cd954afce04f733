#include "delay_stability/cli.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "sim_core/param_map.h"

namespace delay_stability {
namespace cli {

namespace {

bool parseNumber(const std::string& t, double& v) {
  if (t.empty()) return false;
  char* end = nullptr;
  v = std::strtod(t.c_str(), &end);
  return *end == '\0' && std::isfinite(v);
}

std::string joinFlags(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<std::string> all(a);
  all.insert(all.end(), b.begin(), b.end());
  std::sort(all.begin(), all.end());
  std::string o;
  for (const auto& f : all) o += (o.empty() ? "--" : ", --") + f;
  return o;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

bool isHelp(const std::string& a) { return a == "--help" || a == "-h"; }

Args parse(const Command& c, int argc, char** argv) {
  Args a;
  a.command = c.name;
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) != 0)
      throw UsageError("unexpected argument '" + s + "' (flags start with --)");
    s = s.substr(2);
    std::string value;
    bool attached = false;
    const auto eq = s.find('=');
    if (eq != std::string::npos) {
      value = s.substr(eq + 1);
      s = s.substr(0, eq);
      attached = true;
    }
    if (contains(c.switches, s)) {
      if (attached) throw UsageError("flag --" + s + " takes no value");
      a.switches.insert(s);
    } else if (contains(c.values, s)) {
      if (!attached) {
        if (i + 1 >= argc) throw UsageError("flag --" + s + " needs a value");
        value = argv[++i];  // may start with '-' (negative numbers)
      }
      if (a.values.count(s)) throw UsageError("flag --" + s + " given twice");
      a.values[s] = value;
    } else {
      throw UsageError("unknown flag --" + s + " for '" + c.name +
                       "'; allowed: " + joinFlags(c.values, c.switches));
    }
  }
  for (const auto& r : c.required)
    if (!a.has(r)) throw UsageError("missing required flag --" + r + " for '" + c.name + "'");
  return a;
}

}  // namespace

const std::string& Args::get(const std::string& flag) const {
  const auto it = values.find(flag);
  if (it == values.end()) throw UsageError("missing required flag --" + flag);
  return it->second;
}

double Args::number(const std::string& flag) const {
  const std::string& s = get(flag);
  double v = 0.0;
  if (!parseNumber(s, v))
    throw UsageError("flag --" + flag + " = '" + s + "' is not a finite number");
  return v;
}

double Args::numberOr(const std::string& flag, double fallback) const {
  return has(flag) ? number(flag) : fallback;
}

double Args::numberIn(const std::string& flag, double fallback, double lo, double hi,
                      const std::string& allowed) const {
  const double x = numberOr(flag, fallback);
  if (!(x >= lo && x <= hi))
    throw UsageError("flag --" + flag + " = " + (has(flag) ? get(flag) : std::to_string(x)) +
                     " is out of range; allowed: " + allowed);
  return x;
}

int Args::integer(const std::string& flag, int lo, int hi, int fallback) const {
  if (!has(flag)) return fallback;
  const std::string& t = get(flag);
  double x = 0.0;
  if (!parseNumber(t, x) || x != std::floor(x) || x < lo || x > hi)
    throw UsageError("flag --" + flag + " = '" + t + "' must be a whole number in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

std::vector<double> Args::list(const std::string& flag, std::size_t n,
                               const std::string& what) const {
  const std::string& all = get(flag);
  std::vector<std::string> parts(1);
  for (char ch : all) {
    if (ch == ',')
      parts.emplace_back();
    else
      parts.back() += ch;
  }
  std::vector<double> v;
  for (const auto& p : parts) {
    double x = 0.0;
    if (!parseNumber(p, x))
      throw UsageError("flag --" + flag + " = '" + all + "': '" + p + "' is not a finite number");
    v.push_back(x);
  }
  if (n && v.size() != n)
    throw UsageError("flag --" + flag + " = '" + all + "' needs " + std::to_string(n) +
                     " comma-separated values" + (what.empty() ? "" : " (" + what + ")"));
  return v;
}

GridAxis Args::axis(const std::string& flag, const AxisRules& rules) const {
  const std::string& t = get(flag);
  try {
    return parseAxis(t, flag, rules);
  } catch (const sim_core::ParamError& e) {
    throw UsageError("flag --" + flag + ": " + e.what());
  }
}

void asFlag(const std::string& flag, const std::function<void()>& f) {
  try {
    f();
  } catch (const sim_core::ParamError& e) {
    throw UsageError("flag --" + flag + ": " + e.what());
  }
}

std::ofstream openOutput(const std::string& path, const std::string& flag) {
  std::ofstream f(path);
  if (!f) throw UsageError("flag --" + flag + ": cannot write '" + path + "'");
  return f;
}

int runTool(const Tool& tool, int argc, char** argv, std::ostream& out, std::ostream& err) {
  const Command* cmd = nullptr;
  try {
    if (argc < 2) throw UsageError("missing command");
    std::string name = argv[1];
    if (isHelp(name)) {
      out << tool.usage;
      return kOk;
    }
    const auto alias = tool.aliases.find(name);
    if (alias != tool.aliases.end()) name = alias->second;
    for (const auto& c : tool.commands)
      if (c.name == name) cmd = &c;
    if (!cmd) {
      std::string list;
      for (const auto& c : tool.commands) list += (list.empty() ? "" : ", ") + c.name;
      throw UsageError("unknown command '" + name + "'; allowed: " + list);
    }
    for (int i = 2; i < argc; ++i) {
      if (isHelp(argv[i])) {
        out << "usage:\n" << cmd->usage;
        return kOk;
      }
    }
    const Args a = parse(*cmd, argc, argv);
    return cmd->run(a, out, err);
  } catch (const UsageError& e) {
    err << tool.name << ": " << e.what() << "\n";
    if (cmd)
      err << "usage:\n" << cmd->usage;
    else
      err << tool.usage;
    return kBadInput;
  } catch (const sim_core::ParamError& e) {
    err << tool.name << ": bad parameter '" << e.key() << "': " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    err << tool.name << ": error: " << e.what() << "\n";
    return kFailed;
  }
}

}  // namespace cli
}  // namespace delay_stability
