#!/usr/bin/python3
"""Test of scripts/check_function_length.py (nosetests): on a workspace written here into a
temporary directory, with functions whose lengths are known by construction (a body of n
generated lines), it reports exactly the C++ and Python functions over the limit, by file,
first line, name and length; it lets a table with a reasoned marker pass, refuses a marker
without a reason, skips build trees, and reports an exception that is no longer needed.

It lives in launch_configs next to the test of the other workspace check
(test_launch_param_check.py); scripts/ is not a package, so catkin runs this test for it.
"""
import os
import shutil
import sys
import tempfile
import unittest

WS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
sys.path.insert(0, os.path.join(WS, "scripts"))
import check_function_length as cfl  # noqa: E402


def body(n, indent="  ", stmt="x += 1;"):
    """n lines of statements."""
    return "".join("%s%s\n" % (indent, stmt) for _ in range(n))


def cpp_function(header, n_body, close="}\n"):
    """A C++ function of len(header lines) + n_body + 1 lines."""
    return header + "\n" + body(n_body) + close


class FunctionLengthCheck(unittest.TestCase):
    def setUp(self):
        self.ws = tempfile.mkdtemp(prefix="function_length_")
        self.expected = {}  # (file, name): (first line, length) of what must be reported

    def tearDown(self):
        shutil.rmtree(self.ws)

    def write(self, rel, parts):
        """Writes the parts (text, None or (name, n_lines)) and records where each named part
        starts; returns the path."""
        path = os.path.join(self.ws, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        line = 1
        text = ""
        for part, report in parts:
            if report:
                self.expected[(rel, report[0])] = (line, report[1])
            text += part
            line += part.count("\n")
        with open(path, "w") as f:
            f.write(text)
        return path

    def run_check(self, exceptions=None):
        saved = cfl.EXCEPTIONS
        cfl.EXCEPTIONS = exceptions or {}
        try:
            return cfl.check(self.ws, limit=80)
        finally:
            cfl.EXCEPTIONS = saved

    def test_cpp_and_python(self):
        long_cpp = cpp_function("int longOne(int x) {", 80)                # 82 lines
        at_limit = cpp_function("int atLimit(int x) {", 78)                # 80 lines
        init_list = ("Foo::Foo(int a)\n    : a_(a), b_{a, 2} {\n" + body(80) + "}\n")  # 83
        templ = ("template <class T>\nT twice(T x) {\n" + body(79) + "  return x;\n}\n")  # 83
        lam = ("const auto kLambda = [](int x) {\n" + body(81) + "  return x;\n};\n")  # 84
        table = ("// function-length: table -- one row per register of the map\n" +
                 cpp_function("const char* const* registers() {", 90))
        bare = ("// function-length: table\n" + cpp_function("int bareMarker(int x) {", 90))
        strings = ('int withStrings(int x) {\n  const char* s = "}{";\n  char c = \'}\';\n'
                   '  /* } */ // }\n' + body(80) + "}\n")                   # 85 lines
        self.write("src/pkg/src/a.cpp", [
            ("#include <a.h>\n#define BRACE {\nnamespace pkg {\n", None),
            ("struct Data {\n  int v[3] = {1, 2, 3};\n};\n", None),
            ("const int kTable[] = {\n" + "  1,\n" * 120 + "};\n", None),  # data, not a function
            (long_cpp, ("longOne", 82)),
            (at_limit, None),
            (init_list, ("Foo", 83)),
            (templ, ("twice", 83)),
            (lam, ("lambda", 84)),
            (table, None),
            (bare, None),
            (strings, ("withStrings", 85)),
            ("class Inline {\n public:\n", None),
            (cpp_function("  int method() const {", 85, "  }\n"), ("method", 87)),
            ("};\n", None),
            ('extern "C" int LLVMFuzzerTestOneInput(const char* d, int n) {\n' + body(81) +
             "  return 0;\n}\n", ("LLVMFuzzerTestOneInput", 84)),
            ("}  // namespace pkg\n", None),
        ])
        self.write("src/pkg/test/t.cpp", [
            (cpp_function("TEST(Suite, Name) {", 81), ("TEST(Suite, Name)", 83)),
        ])
        self.write("src/pkg/build/ignored.cpp", [(cpp_function("int inBuild() {", 200), None)])
        py = ("def outer():\n" + body(10, "    ", "x = 1") + "    def inner():\n" +
              body(85, "        ", "y = 2") + "    return inner\n")      # outer 98, inner 86
        self.write("scripts/tool.py", [
            ("import os\n\n\n", None),
            (py, ("outer", 98)),
            ("\n\nclass K:\n", None),
            ("    def short(self):\n        return 1\n\n", None),
            ("    def long(self):\n" + body(81, "        ", "z = 3"), ("K.long", 82)),
            ("\n\n# function-length: table -- rows of the test matrix\n", None),
            ("def rows():\n    return [\n" + body(90, "        ", "(1, 2),") + "    ]\n", None),
        ])
        self.expected[("scripts/tool.py", "outer.inner")] = (self.expected[
            ("scripts/tool.py", "outer")][0] + 11, 86)
        self.write("src/pkg/scripts/noext", [
            ("#!/usr/bin/python3\n", None),
            ("def main():\n" + body(81, "    ", "pass"), ("main", 82)),
        ])
        self.write("src/pkg/scripts/notes", [("not python\n" * 200, None)])

        long_, excepted, errors = self.run_check()
        got = {(rel, name): (first, n) for rel, first, name, n in long_}
        self.assertEqual(got, self.expected)
        self.assertEqual(excepted, [])
        self.assertEqual(len(errors), 1, errors)
        self.assertIn("src/pkg/src/a.cpp", errors[0])
        self.assertIn("bareMarker", errors[0])
        self.assertIn("needs a reason", errors[0])

    def test_exceptions(self):
        self.write("src/p/a.cpp", [(cpp_function("void big() {", 90), ("big", 92)),
                                   (cpp_function("void small() {", 3), None)])
        long_, excepted, errors = self.run_check({("src/p/a.cpp", "big"): "theirs",
                                                  ("src/p/a.cpp", "small"): "done already"})
        self.assertEqual(long_, [])
        self.assertEqual(excepted, [("src/p/a.cpp", 1, "big", 92)])
        self.assertEqual(len(errors), 1, errors)
        self.assertIn("small is no longer over 80 lines", errors[0])

    def test_main_exit_status(self):
        saved = cfl.EXCEPTIONS
        cfl.EXCEPTIONS = {}
        try:
            self.write("src/p/ok.py", [("def f():\n    return 1\n", None)])
            self.assertEqual(cfl.main(["--ws", self.ws]), 0)
            self.write("src/p/bad.py", [("def g():\n" + body(80, "    ", "pass"), None)])
            self.assertEqual(cfl.main(["--ws", self.ws]), 1)
            self.assertEqual(cfl.main(["--ws", self.ws, "--limit", "100"]), 0)
        finally:
            cfl.EXCEPTIONS = saved


if __name__ == "__main__":
    unittest.main()
