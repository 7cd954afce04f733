#!/usr/bin/env python3
"""Workspace-wide checks written as JUnit XML so catkin_test_results counts them.

- clang_format: every C++ file under src/ is formatted per the committed .clang-format.
- catkin_lint: `catkin_lint -W2 src` reports no warning or error.
- rosinstall: catkin_ws.rosinstall names every package directory under src/.
- compiler_warnings: the build logs (-Wall -Wextra) hold no compiler warning.
"""
import argparse
import os
import subprocess
import sys
from xml.sax.saxutils import escape


def junit(path, suite, cases):
    """cases: list of (name, failure_message or None)."""
    failures = sum(1 for _, msg in cases if msg)
    with open(path, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n')
        f.write('<testsuite name="%s" tests="%d" failures="%d" errors="0">\n' %
                (suite, len(cases), failures))
        for name, msg in cases:
            f.write('  <testcase classname="%s" name="%s">' % (suite, escape(name)))
            if msg:
                f.write('<failure message="%s">%s</failure>' %
                        (escape(msg.splitlines()[0] if msg else "", {'"': "&quot;"}), escape(msg)))
            f.write("</testcase>\n")
        f.write("</testsuite>\n")
    return failures


def cpp_files(src):
    for root, _, files in os.walk(src):
        for name in sorted(files):
            if name.endswith((".cpp", ".h", ".hpp", ".cc")):
                yield os.path.join(root, name)


def check_format(ws):
    files = list(cpp_files(os.path.join(ws, "src")))
    bad = []
    for path in files:
        r = subprocess.run(["clang-format", "--dry-run", "-Werror", "--style=file", path],
                           cwd=ws, capture_output=True, text=True)
        if r.returncode != 0:
            bad.append(os.path.relpath(path, ws))
    msg = None
    if bad:
        msg = "not clang-formatted (run clang-format -i): " + ", ".join(bad)
    return [("clang_format_%d_files" % len(files), msg)]


def check_lint(ws):
    r = subprocess.run(["catkin_lint", "-W2", "--quiet", "src"], cwd=ws,
                       capture_output=True, text=True)
    text = (r.stdout + r.stderr).strip()
    # -W2 reports errors, warnings and notices; clean means none of them.
    issues = [l for l in text.splitlines() if ": error:" in l or ": warning:" in l
              or ": notice:" in l]
    if r.returncode and not issues:
        issues = [text or "catkin_lint exited %d" % r.returncode]
    return [("catkin_lint_W2", "\n".join(issues) if issues else None)]


def check_rosinstall(ws):
    src = os.path.join(ws, "src")
    pkgs = sorted(d for d in os.listdir(src)
                  if os.path.isfile(os.path.join(src, d, "package.xml")))
    with open(os.path.join(ws, "catkin_ws.rosinstall")) as f:
        text = f.read()
    missing = [p for p in pkgs if ("src/" + p) not in text]
    return [("rosinstall_lists_packages",
             ("catkin_ws.rosinstall misses: " + ", ".join(missing)) if missing else None)]


def check_warnings(logs):
    found = []
    for path in logs:
        try:
            with open(path, errors="replace") as f:
                found += [l.rstrip() for l in f if "warning:" in l and "/src/" in l]
        except OSError as e:
            found.append("cannot read build log %s: %s" % (path, e))
    return [("compiler_warnings", ("%d compiler warnings:\n" % len(found)) + "\n".join(found[:40])
             if found else None)]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ws", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--build-log", action="append", default=[])
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    failed = 0
    for suite, fn in (("clang_format", check_format), ("catkin_lint", check_lint),
                      ("rosinstall", check_rosinstall),
                      ("compiler_warnings", lambda ws: check_warnings(a.build_log))):
        cases = fn(a.ws)
        for name, msg in cases:
            print("workspace_checks: %s %s" % (name, "FAILED: " + msg if msg else "ok"),
                  file=sys.stderr)
        failed += junit(os.path.join(a.out, "%s.xml" % suite), suite, cases)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
