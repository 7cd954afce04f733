#!/usr/bin/python3
"""Runs the workspace's tests of one tier, the independent ones at the same time.

The tests are those catkin registered (every catkin_add_gtest, add_rostest, catkin_add_nosetests
and catkin_run_tests_target is also a ctest test, `_ctest_<name>`; `ctest --show-only=json-v1`
lists them with their commands) plus the rows of the class list that carry a command of their
own (the workspace checks, the install-space test). The class list (scripts/test_tiers.tsv) is
the one place that says, for every test, its tier and class:

- tier `quick`: needs no Xvfb, no wall-clock timing and no heavy-test lock; `--tier quick` runs
  these alone, `--tier full` (the default) runs every tier;
- class `serial`: timed on the wall clock (or real time, or the heavy-test lock); run one at a
  time, from the start of the run, at the run's own priority. The heavy ones take the
  machine-wide lock themselves, so that two runs take turns;
- class `parallel`: independent of the wall clock, run beside them at niceness 5 (so that the
  timing-sensitive tests, this run's and another run's, get the CPU first), `--jobs` at a time
  (default: nproc) while no serial test runs and one fewer while one does, the longest stated
  cost first. A serial test's wait for the heavy-test lock, or its idle time, does not hold up
  the parallel ones.

A registered test missing from the list, or a row naming no registered test, is an error: a new
test joins a tier when it is added. Each test's output goes to LOG_DIR/<test>.log; a test that
outlives its timeout is killed (its process group) and counted as a failure through a JUnit file
of its own. Writes RESULTS/timing.tsv (test, wall seconds, tier, class, stated cost, exit code, CPU seconds
of the test and the processes it waited for) and prints the ten slowest tests.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time
from xml.sax.saxutils import escape

TIERS = ("quick", "full")
CLASSES = ("parallel", "serial")
DEFAULT_TIMEOUT = 900.0  # [s] for a test without a ctest TIMEOUT
# The parallel class runs at this niceness, so that a serial (wall-clock) test beside it, and
# another run's, gets the CPU first; throughput work waits, timing work does not.
PARALLEL_NICENESS = 5


def fail(msg):
    sys.stderr.write("test_scheduler: %s\n" % msg)
    sys.exit(2)


def read_classes(path):
    """Rows of the class list: name -> dict(tier, cls, cost, why, command)."""
    rows = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip() or line.startswith("#"):
                continue
            cols = line.rstrip("\n").split("\t")
            if len(cols) < 5:
                fail("%s:%d: want name, tier, class, cost [s], why (tab-separated), got %d "
                     "columns" % (path, n, len(cols)))
            name, tier, cls, cost, why = cols[:5]
            if tier not in TIERS or cls not in CLASSES:
                fail("%s:%d: %s: tier %r (allowed %s), class %r (allowed %s)" %
                     (path, n, name, tier, "|".join(TIERS), cls, "|".join(CLASSES)))
            try:
                cost = float(cost)
            except ValueError:
                fail("%s:%d: %s: cost %r is not a number of seconds" % (path, n, name, cost))
            if name in rows:
                fail("%s:%d: %s is listed twice" % (path, n, name))
            rows[name] = dict(tier=tier, cls=cls, cost=cost, why=why,
                              command=cols[5] if len(cols) > 5 and cols[5] else None)
    return rows


def catkin_results_dir(build):
    """The build's CATKIN_TEST_RESULTS_DIR (CMakeCache.txt), where catkin's tests write."""
    with open(os.path.join(build, "CMakeCache.txt")) as f:
        for line in f:
            if line.startswith("CATKIN_TEST_RESULTS_DIR:"):
                return line.split("=", 1)[1].strip()
    fail("%s/CMakeCache.txt has no CATKIN_TEST_RESULTS_DIR: not a catkin build folder" % build)


def registered_tests(build):
    """ctest's tests of the build tree: name -> (argv, cwd, timeout). The name is ctest's
    without `_ctest_`, and with the results folder that rostest writes into the names of tests
    given `results_dir:=` (its '/' made '_') as `_RESULTS`, so that names do not depend on
    where the workspace lies."""
    mangled = catkin_results_dir(build).replace("/", "_")
    r = subprocess.run(["ctest", "--show-only=json-v1"], cwd=build, capture_output=True,
                       text=True)
    if r.returncode != 0:
        fail("ctest --show-only in %s failed: %s" % (build, r.stderr.strip()[-500:]))
    tests = {}
    for t in json.loads(r.stdout).get("tests", []):
        props = {p["name"]: p["value"] for p in t.get("properties", [])}
        name = t["name"][len("_ctest_"):] if t["name"].startswith("_ctest_") else t["name"]
        name = name.replace(mangled, "_RESULTS")
        tests[name] = (t["command"], props.get("WORKING_DIRECTORY", build),
                       float(props.get("TIMEOUT", DEFAULT_TIMEOUT)))
    return tests


def plan(classes, tests, tier, subst):
    """The jobs of the tier: dicts with name, argv (or shell), cwd, timeout and the row."""
    missing = sorted(set(tests) - set(classes))
    if missing:
        fail("registered tests missing from the class list (add each with its tier, class and "
             "cost): " + ", ".join(missing))
    jobs = []
    for name, row in classes.items():
        if row["command"]:
            job = dict(shell=row["command"].format(**subst), cwd=subst["ws"],
                       timeout=DEFAULT_TIMEOUT)
        elif name in tests:
            argv, cwd, timeout = tests[name]
            job = dict(argv=argv, cwd=cwd, timeout=timeout)
        else:
            fail("class list row %s names no registered test (removed or renamed?)" % name)
        if tier == "full" or row["tier"] == "quick":
            job.update(name=name, row=row)
            jobs.append(job)
    return sorted(jobs, key=lambda j: -j["row"]["cost"])


def start(job, log_dir, env):
    log = open(os.path.join(log_dir, job["name"] + ".log"), "w")
    cmd = job.get("argv") or ["bash", "-c", job["shell"]]
    niceness = PARALLEL_NICENESS if job["row"]["cls"] == "parallel" else 0
    # Its own process group (killed whole at a timeout), but the run's session: with the
    # kernel's autogroup scheduling (sched_autogroup_enabled, on by default), niceness only
    # orders tasks of one session, and a test in a session of its own got an equal share of the
    # CPU whatever its niceness.
    job["proc"] = subprocess.Popen(cmd, cwd=job["cwd"], env=env, stdout=log,
                                   stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                   process_group=0,
                                   preexec_fn=(lambda: os.nice(niceness)) if niceness else None)
    job["log"], job["t0"] = log, time.monotonic()


def timeout_result(job, results):
    """A JUnit failure for a test killed at its timeout (its own result may be missing)."""
    d = os.path.join(results, "timeouts")
    os.makedirs(d, exist_ok=True)
    msg = "%s killed after its timeout of %.0f s (log: %s)" % (job["name"], job["timeout"],
                                                               job["log"].name)
    with open(os.path.join(d, job["name"] + ".xml"), "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name="timeouts" tests="1" '
                'failures="1" errors="0">\n<testcase classname="timeouts" name="%s">'
                '<failure message="%s">%s</failure></testcase>\n</testsuite>\n' %
                (escape(job["name"]), escape(msg, {'"': "&quot;"}), escape(msg)))


def reap(job, results, now):
    """True when the job has ended (or was killed at its timeout). os.wait4 gives the CPU time
    of the test and of the processes it waited for (its master, nodes, tools)."""
    pid, status, usage = os.wait4(job["proc"].pid, os.WNOHANG)
    if pid == 0 and now - job["t0"] > job["timeout"]:
        os.killpg(job["proc"].pid, signal.SIGKILL)
        pid, status, usage = os.wait4(job["proc"].pid, 0)
        timeout_result(job, results)
        job["timed_out"] = True
    if pid == 0:
        return False
    job["rc"] = os.waitstatus_to_exitcode(status)
    job["proc"].returncode = job["rc"]  # reaped here, not by Popen
    job["wall"], job["cpu"] = now - job["t0"], usage.ru_utime + usage.ru_stime
    job["log"].close()
    return True


def report_end(job, done, total):
    state = "TIMEOUT" if job.get("timed_out") else ("ok" if job["rc"] == 0 else
                                                    "exit %d" % job["rc"])
    sys.stderr.write("[%d/%d] %-60s %7.1f s (cpu %.1f s)  %s\n" % (
        done, total, job["name"], job["wall"], job["cpu"], state))
    if job["rc"] != 0:
        with open(job["log"].name, errors="replace") as f:
            tail = f.read()[-3000:]
        sys.stderr.write("---- %s (last lines of %s)\n%s\n----\n" % (job["name"],
                                                                      job["log"].name, tail))


def run_all(jobs, n_jobs, log_dir, results, env):
    """The serial jobs one at a time, from the start; beside them the parallel jobs, n_jobs at a
    time while no serial job runs and n_jobs - 1 (at least 1) while one does."""
    queues = {c: [j for j in jobs if j["row"]["cls"] == c] for c in CLASSES}
    running, done = [], 0
    while queues["parallel"] or queues["serial"] or running:
        now = time.monotonic()
        for job in [j for j in running if reap(j, results, now)]:
            running.remove(job)
            done += 1
            report_end(job, done, len(jobs))
        serial_running = any(j["row"]["cls"] == "serial" for j in running)
        if queues["serial"] and not serial_running:
            job = queues["serial"].pop(0)
            start(job, log_dir, env)
            running.append(job)
            serial_running = True
        slots = max(1, n_jobs - 1) if serial_running else n_jobs
        while queues["parallel"] and sum(j["row"]["cls"] == "parallel" for j in running) < slots:
            job = queues["parallel"].pop(0)
            start(job, log_dir, env)
            running.append(job)
        time.sleep(0.1)
    return jobs


def write_timing(jobs, path):
    with open(path, "w") as f:
        f.write("test\twall_s\ttier\tclass\tstated_cost_s\texit\tcpu_s\n")
        for j in sorted(jobs, key=lambda j: -j["wall"]):
            f.write("%s\t%.1f\t%s\t%s\t%.0f\t%s\t%.1f\n" % (
                j["name"], j["wall"], j["row"]["tier"], j["row"]["cls"], j["row"]["cost"],
                "timeout" if j.get("timed_out") else j["rc"], j["cpu"]))


def print_slowest(jobs, wall):
    print("ten slowest tests (wall and CPU seconds; %d tests in %.0f s, %.0f s of CPU):" % (
        len(jobs), wall, sum(j["cpu"] for j in jobs)))
    for j in sorted(jobs, key=lambda j: -j["wall"])[:10]:
        print("  %7.1f %7.1f  %-6s %-9s %s" % (j["wall"], j["cpu"], j["row"]["tier"],
                                               j["row"]["cls"], j["name"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split(
        "\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ws", required=True, help="the workspace root")
    ap.add_argument("--build", required=True, help="the catkin build folder")
    ap.add_argument("--devel", required=True, help="the catkin devel folder")
    ap.add_argument("--classes", required=True, help="the class list (scripts/test_tiers.tsv)")
    ap.add_argument("--tier", choices=TIERS, default="full", help="quick: the quick tier only")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="parallel tests at a time (default: nproc = %(default)s)")
    ap.add_argument("--results", required=True, help="the JUnit results folder")
    ap.add_argument("--run-home", required=True, help="this run's temporary folder")
    ap.add_argument("--only", action="append", default=[],
                    help="run only this test (repeatable; for debugging a tier)")
    a = ap.parse_args()
    if not 1 <= a.jobs <= 256:
        fail("--jobs %d: allowed 1 to 256" % a.jobs)
    subst = dict(ws=a.ws, build=a.build, devel=a.devel, results=a.results,
                 run_home=a.run_home)
    jobs = plan(read_classes(a.classes), registered_tests(a.build), a.tier, subst)
    if a.only:
        unknown = sorted(set(a.only) - {j["name"] for j in jobs})
        if unknown:
            fail("--only: not in tier %s: %s" % (a.tier, ", ".join(unknown)))
        jobs = [j for j in jobs if j["name"] in a.only]
    log_dir = os.path.join(a.results, "logs")
    os.makedirs(log_dir, exist_ok=True)
    n_par = sum(1 for j in jobs if j["row"]["cls"] == "parallel")
    sys.stderr.write("test_scheduler: tier %s, %d tests (%d parallel, %d at a time; %d serial)"
                     "\n" % (a.tier, len(jobs), n_par, a.jobs, len(jobs) - n_par))
    t0 = time.monotonic()
    # One BLAS thread per test process: the tests already fill the cores, and OpenBLAS threads
    # that spin beside other tests only burn CPU (numpy, scipy in bag_report and the checks).
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    run_all(jobs, a.jobs, log_dir, a.results, env)
    write_timing(jobs, os.path.join(a.results, "timing.tsv"))
    print_slowest(jobs, time.monotonic() - t0)
    return 1 if any(j["rc"] != 0 for j in jobs) else 0


if __name__ == "__main__":
    sys.exit(main())
