// The command-line layer (sim_core/cli.h): --help, the = form, values that start with '-',
// unknown / repeated / missing flags, ranges, words, nested commands and roslaunch's arguments.
#include "sim_core/cli.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace sim_core {
namespace cli {
namespace {

struct Outcome {
  int rc = -1;
  std::string out, err;
  Args args;  // what the command saw
};

// A tool "t" with a command "go": --speed in [-10, 10] m/s, --count in [1, 5], --gains (2 in
// [-1, 1]), --name, the switch --json, --vary (repeatable); --speed required. Command "merge"
// takes words, "submit" a nested command after its flags.
Tool testTool(Args* seen) {
  Tool t;
  t.name = "t";
  t.usage = "usage:\n  t go ...\n  t merge ...\n  t submit ...\n";
  auto keep = [seen](const Args& a, std::ostream& out, std::ostream&) {
    *seen = a;
    if (a.command == "go") {
      const double v = a.number("speed", Range::closed(-10.0, 10.0), "m/s");
      const int n = a.integer("count", 1, 5, 1);
      if (a.has("gains")) a.list("gains", 2, Range::closed(-1.0, 1.0), "KV,KR");
      out << v << " " << n;
    }
    return 0;
  };
  Command go{"go",
             "  t go --speed V [--count N]\n",
             {"speed", "count", "gains", "name", "vary"},
             {"json"},
             {"speed"},
             keep};
  go.repeatable = {"vary"};
  Command merge{"merge", "  t merge --out F WORD...\n", {"out"}, {}, {}, keep};
  merge.words = true;
  Command submit{"submit", "  t submit --out D go FLAGS\n", {"out"}, {}, {}, keep};
  submit.rest_after = {"go"};
  t.commands = {go, merge, submit};
  t.aliases = {{"run", "go"}};
  return t;
}

Outcome run(const std::vector<std::string>& words) {
  Outcome r;
  const Tool t = testTool(&r.args);
  std::vector<std::string> store = {"t"};
  store.insert(store.end(), words.begin(), words.end());
  std::vector<char*> argv;
  for (auto& w : store) argv.push_back(&w[0]);
  std::ostringstream out, err;
  r.rc = runTool(t, static_cast<int>(argv.size()), argv.data(), out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Cli, HelpForTheToolAndEachCommand) {
  for (const char* h : {"--help", "-h", "help"}) {
    const Outcome r = run({h});
    EXPECT_EQ(r.rc, 0) << h;
    EXPECT_EQ(r.out, "usage:\n  t go ...\n  t merge ...\n  t submit ...\n");
  }
  // --help wins over a missing required flag and an unknown one
  const Outcome g = run({"go", "--bogus", "--help"});
  EXPECT_EQ(g.rc, 0);
  EXPECT_EQ(g.out, "usage:\n  t go --speed V [--count N]\n");
  EXPECT_EQ(run({"merge", "-h"}).rc, 0);
  // no command: the tool's usage on err, exit 2
  const Outcome none = run({});
  EXPECT_EQ(none.rc, 2);
  EXPECT_TRUE(has(none.err, "missing command")) << none.err;
}

TEST(Cli, EqualsFormAndSpaceFormAreTheSame) {
  const Outcome a = run({"go", "--speed=2.5", "--count=3"});
  const Outcome b = run({"go", "--speed", "2.5", "--count", "3"});
  EXPECT_EQ(a.rc, 0) << a.err;
  EXPECT_EQ(b.rc, 0) << b.err;
  EXPECT_EQ(a.out, "2.5 3");
  EXPECT_EQ(b.out, a.out);
  EXPECT_EQ(run({"run", "--speed", "1"}).out, "1 1");  // an alias
}

TEST(Cli, ValuesMayStartWithAMinus) {
  for (const std::vector<std::string>& w : {std::vector<std::string>{"go", "--speed", "-2"},
                                            {"go", "--speed=-2"},
                                            {"go", "--speed", "-.5e1", "--gains", "-0.5,-1"}}) {
    const Outcome r = run(w);
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(r.out == "-2 1" || r.out == "-5 1") << r.out;
  }
  const Outcome n = run({"go", "--speed", "1", "--name", "-x"});
  EXPECT_EQ(n.rc, 0) << n.err;
  EXPECT_EQ(n.args.get("name"), "-x");
}

TEST(Cli, UnknownFlagIsExitTwoNamingItAndTheAllowedFlags) {
  const Outcome r = run({"go", "--speed", "1", "--sped", "2"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "unknown flag --sped for 'go'")) << r.err;
  EXPECT_TRUE(has(r.err, "allowed: --count, --gains, --json, --name, --speed, --vary")) << r.err;
  EXPECT_TRUE(has(r.err, "usage:\n  t go")) << r.err;
  const Outcome e = run({"go", "--speed", "1", "--sped=2"});
  EXPECT_EQ(e.rc, 2);
  EXPECT_TRUE(has(e.err, "unknown flag --sped ")) << e.err;
  const Outcome c = run({"fly"});
  EXPECT_EQ(c.rc, 2);
  EXPECT_TRUE(has(c.err, "unknown command 'fly'; allowed: go, merge, submit")) << c.err;
}

TEST(Cli, OutOfRangeIsExitTwoNamingTheFlagAndTheRange) {
  const Outcome r = run({"go", "--speed", "11"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "flag --speed = '11': allowed [-10, 10] m/s")) << r.err;
  const Outcome h = run({"go", "--speed", "1e308"});
  EXPECT_EQ(h.rc, 2);
  EXPECT_TRUE(has(h.err, "flag --speed = '1e308': allowed [-10, 10] m/s")) << h.err;
  const Outcome nan = run({"go", "--speed", "nan"});
  EXPECT_EQ(nan.rc, 2);
  EXPECT_TRUE(has(nan.err, "'nan' is not a finite number; allowed: [-10, 10] m/s")) << nan.err;
  const Outcome c = run({"go", "--speed", "1", "--count", "2.5"});
  EXPECT_EQ(c.rc, 2);
  EXPECT_TRUE(has(c.err, "flag --count = '2.5': allowed a whole number in [1, 5]")) << c.err;
  const Outcome g = run({"go", "--speed", "1", "--gains", "0.5,2"});
  EXPECT_EQ(g.rc, 2);
  EXPECT_TRUE(has(g.err, "flag --gains = '0.5,2': KR = 2 is out of range; allowed [-1, 1]"))
      << g.err;
  const Outcome n = run({"go", "--speed", "1", "--gains", "0.5"});
  EXPECT_EQ(n.rc, 2);
  EXPECT_TRUE(has(n.err, "needs 2 comma-separated values (KV,KR)")) << n.err;
}

TEST(Cli, RepeatedMissingAndValuelessFlags) {
  const Outcome twice = run({"go", "--speed", "1", "--speed", "2"});
  EXPECT_EQ(twice.rc, 2);
  EXPECT_TRUE(has(twice.err, "flag --speed given twice")) << twice.err;
  const Outcome vary = run({"go", "--speed", "1", "--vary", "a", "--vary=b"});
  EXPECT_EQ(vary.rc, 0) << vary.err;
  EXPECT_EQ(vary.args.all("vary"), (std::vector<std::string>{"a", "b"}));
  const Outcome missing = run({"go", "--count", "2"});
  EXPECT_EQ(missing.rc, 2);
  EXPECT_TRUE(has(missing.err, "missing required flag --speed for 'go'")) << missing.err;
  const Outcome novalue = run({"go", "--speed"});
  EXPECT_EQ(novalue.rc, 2);
  EXPECT_TRUE(has(novalue.err, "flag --speed needs a value")) << novalue.err;
  const Outcome sw = run({"go", "--speed", "1", "--json=1"});
  EXPECT_EQ(sw.rc, 2);
  EXPECT_TRUE(has(sw.err, "flag --json takes no value")) << sw.err;
  const Outcome on = run({"go", "--speed", "1", "--json"});
  EXPECT_EQ(on.rc, 0);
  EXPECT_TRUE(on.args.flag("json"));
  const Outcome stray = run({"go", "--speed", "1", "extra"});
  EXPECT_EQ(stray.rc, 2);
  EXPECT_TRUE(has(stray.err, "unexpected argument 'extra' for 'go'")) << stray.err;
}

TEST(Cli, WordsAndANestedCommand) {
  const Outcome m = run({"merge", "a.csv", "--out", "m.csv", "b.csv"});
  EXPECT_EQ(m.rc, 0) << m.err;
  EXPECT_EQ(m.args.words, (std::vector<std::string>{"a.csv", "b.csv"}));
  EXPECT_EQ(m.args.get("out"), "m.csv");
  // the nested command's flags are not the outer command's: --speed, --help go to rest
  const Outcome s = run({"submit", "--out", "d", "go", "--speed", "-1", "--help"});
  EXPECT_EQ(s.rc, 0) << s.err;
  EXPECT_EQ(s.args.get("out"), "d");
  EXPECT_EQ(s.args.rest, (std::vector<std::string>{"go", "--speed", "-1", "--help"}));
  const Outcome w = run({"submit", "--out", "d", "fly"});
  EXPECT_EQ(w.rc, 2);
  EXPECT_TRUE(has(w.err, "unexpected argument 'fly' for 'submit' (the nested command is go)"))
      << w.err;
}

TEST(Cli, ASingleCommandProgramIgnoresRoslaunchArguments) {
  Args seen;
  Command c;
  c.usage = "usage: p --hal H\n";
  c.values = {"hal"};
  c.required = {"hal"};
  c.ros_remaps = true;
  c.run = [&seen](const Args& a, std::ostream&, std::ostream&) {
    seen = a;
    return 0;
  };
  auto call = [&c](std::vector<std::string> w, std::string* err = nullptr) {
    w.insert(w.begin(), "p");
    std::vector<char*> argv;
    for (auto& s : w) argv.push_back(&s[0]);
    std::ostringstream out, e;
    const int rc = runCommand("p", c, static_cast<int>(argv.size()), argv.data(), out, e);
    if (err) *err = e.str();
    return rc;
  };
  EXPECT_EQ(call({"--hal", "sim", "__name:=rig_rt", "__log:=/tmp/l.log"}), 0);
  EXPECT_EQ(seen.get("hal"), "sim");
  EXPECT_TRUE(seen.words.empty());
  std::string err;
  EXPECT_EQ(call({"--hal", "sim", "stray"}, &err), 2);
  EXPECT_TRUE(has(err, "p: unexpected argument 'stray'")) << err;
  EXPECT_TRUE(has(err, "\nusage: p --hal H\n")) << err;
  EXPECT_EQ(call({"--help"}), 0);
}

TEST(Cli, ErrorsOfTheCommandBecomeExitCodes) {
  Tool t;
  t.name = "t";
  t.commands = {{"bad",
                 "",
                 {},
                 {},
                 {},
                 [](const Args&, std::ostream&, std::ostream&) -> int {
                   throw ParamError("m1", "parameter 'm1' = -1 is out of range");
                 }},
                {"fail", "", {}, {}, {}, [](const Args&, std::ostream&, std::ostream&) -> int {
                   throw std::runtime_error("disk full");
                 }}};
  auto call = [&t](const char* cmd, std::string& err) {
    std::string a0 = "t", a1 = cmd;
    char* argv[] = {&a0[0], &a1[0]};
    std::ostringstream out, e;
    const int rc = runTool(t, 2, argv, out, e);
    err = e.str();
    return rc;
  };
  std::string err;
  EXPECT_EQ(call("bad", err), 2);
  EXPECT_TRUE(has(err, "t: bad parameter 'm1'")) << err;
  EXPECT_EQ(call("fail", err), 1);
  EXPECT_TRUE(has(err, "t: error: disk full")) << err;
}

TEST(Cli, NumbersAreWholeFiniteTexts) {
  EXPECT_EQ(parseNumber("-1.5e-3").value_or(0), -1.5e-3);
  EXPECT_FALSE(parseNumber("1.5x"));
  EXPECT_FALSE(parseNumber(""));
  EXPECT_FALSE(parseNumber(" 1"));
  EXPECT_FALSE(parseNumber("inf"));
  EXPECT_FALSE(parseNumber("1e999"));  // overflows to inf
  EXPECT_EQ(splitList("a,,b"), (std::vector<std::string>{"a", "", "b"}));
}

}  // namespace
}  // namespace cli
}  // namespace sim_core
