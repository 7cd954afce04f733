#!/usr/bin/python3
"""Install-space test (part of the test command): the installed suite works on its own.

From the existing build directory (no second build) the workspace is installed into a temporary
prefix DIR with `cmake --install BUILD --prefix DIR`. catkin writes a few files to the prefix it
was configured with whatever --prefix says (the workspace setup files, the setup.py Python
packages), so the install runs with DESTDIR=<tmp>/stage and those files are merged into DIR;
nothing is written outside the temporary directory. Then, each a JUnit test case:

- no installed file (text files; binaries as a case of their own) names the source, build or
  devel directory;
- in a clean environment that sources only DIR/setup.bash (and, where a private mount
  namespace is allowed, with the source, build and devel trees hidden under empty tmpfs
  mounts, as on a machine that has only the install space), with the user's PATH and a
  python3 without the ROS modules first on it (e.g. pyenv's; found on PATH or under
  ~/.pyenv, reported), each tool answers --help with exit 0;
- `trailer_stability chart ... --png`, `vsc_stability zeta-curve ... --png` and
  `dde_stability chart ... --png` (scalar.yaml) write their PNG;
- `dde_stability roots --json` answers on the installed example systems (share/delay_stability/
  systems: bench_10x3.yaml, neural_network.yaml);
- `import delay_stability` under /usr/bin/python3: the module's own test
  (src/delay_stability/test/test_python_module.py, a copy run outside the trees) passes, with its
  compiled part and the example systems from the prefix;
- `roslaunch launch_configs sim.launch record:=true duration:=...` runs against its own
  master, started here in-process on a port the OS chooses (as rostest does: rosmaster's
  Master(port=0)), and leaves a bag;
- `bag_report` analyses that bag (JSON summary, report.md).

Usage: install_check.py --ws WS --build BUILD --devel DEVEL --out RESULTS_DIR [--keep]
Exit status 0 when every case passed, 1 otherwise.
"""
import argparse
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from workspace_checks import files_containing, junit  # noqa: E402

# (package, executable, extra arguments before --help)
HELP_TOOLS = (
    ("launch_configs", "bag_report", []),
    ("launch_configs", "gain_sweep", []),
    ("launch_configs", "run_info", []),
    ("rig_driver", "rig_calibrate", []),
    ("rig_rt", "rig_keygen", []),
    ("trailer_description", "generate_urdf.py", []),
    ("trailer_description", "joint_sliders.py", []),
    ("trailer_description", "rviz_screenshot.py", []),
    ("trailer_description", "viz_markers.py", []),
    ("delay_stability", "dde_stability", []),
    ("delay_stability", "dde_stability", ["roots"]),
    ("delay_stability", "dde_stability", ["chart"]),
    ("trailer_control", "trailer_stability", []),
    ("trailer_control", "trailer_stability", ["chart"]),
    ("vsc_delay", "vsc_stability", []),
    ("vsc_delay", "vsc_stability", ["zeta-curve"]),
    ("delay_stability", "paper003_fig3.py", []),
)
# The Python module's test, run from a copy outside the trees against the install space.
PYTHON_TEST = os.path.join("src", "delay_stability", "test", "test_python_module.py")


def log(msg):
    sys.stderr.write("install_check: %s\n" % msg)
    sys.stderr.flush()


def configured_prefix(build):
    with open(os.path.join(build, "CMakeCache.txt")) as f:
        for line in f:
            if line.startswith("CMAKE_INSTALL_PREFIX:"):
                return line.split("=", 1)[1].strip()
    raise RuntimeError("CMAKE_INSTALL_PREFIX not in %s/CMakeCache.txt" % build)


def merge_tree(src, dst):
    """Moves every file of src into dst (directories merged)."""
    for root, _, files in os.walk(src):
        target = os.path.join(dst, os.path.relpath(root, src))
        os.makedirs(target, exist_ok=True)
        for name in files:
            shutil.move(os.path.join(root, name), os.path.join(target, name))


def install(build, tmp):
    """cmake --install into tmp/install; returns (DIR, failure message or None)."""
    stage, prefix = os.path.join(tmp, "stage"), os.path.join(tmp, "install")
    env = dict(os.environ, DESTDIR=stage)
    with open(os.path.join(tmp, "install.log"), "w") as out:
        r = subprocess.run(["cmake", "--install", build, "--prefix", prefix], env=env,
                           stdout=out, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        return prefix, "cmake --install exited %d (log %s/install.log)" % (r.returncode, tmp)
    merge_tree(stage + prefix, prefix)
    conf = configured_prefix(build)
    if os.path.isdir(stage + conf):
        merge_tree(stage + conf, prefix)  # setup.bash, _setup_util.py, setup.py packages
    leftovers = [os.path.join(r_, f) for r_, _, fs in os.walk(stage) for f in fs]
    if leftovers:
        return prefix, "installed outside the prefix: %s" % ", ".join(leftovers[:10])
    if not os.path.isfile(os.path.join(prefix, "setup.bash")):
        return prefix, "no setup.bash in the install space"
    return prefix, None


def non_ros_python_dir():
    """Directory of a python3 that is not /usr/bin/python3 (the user's pyenv/conda one)."""
    cands = [shutil.which("python3", path=os.environ.get("ORIGINAL_PATH", ""))]
    cands += sorted(glob.glob(os.path.expanduser("~/.pyenv/versions/*/bin/python3")))
    cands += sorted(glob.glob("/opt/conda/bin/python3"))
    for c in cands:
        if c and os.path.realpath(c) != os.path.realpath("/usr/bin/python3"):
            return os.path.dirname(c)
    return None


def user_path(ws):
    """The user's PATH without the workspace, a non-ROS python3 first on it."""
    keep = [p for p in os.environ.get("ORIGINAL_PATH", os.environ["PATH"]).split(":")
            if p and not os.path.realpath(p).startswith(os.path.realpath(ws) + os.sep)]
    for std in ("/usr/local/bin", "/usr/bin", "/bin"):
        if std not in keep:
            keep.append(std)
    py = non_ros_python_dir()
    if py:
        keep = [py] + [p for p in keep if p != py]
    return ":".join(keep), py


HIDE = ('n=$1; shift; for i in $(seq "$n"); do mount -t tmpfs tmpfs "$1" || exit 97; shift; '
        'done; exec "$@"')


def can_hide(dirs):
    """True when a private mount namespace can cover dirs (root, unshare available)."""
    try:
        r = subprocess.run(["unshare", "-m", "--propagation", "private", "bash", "-c", HIDE,
                            "_", str(len(dirs))] + dirs + ["true"], capture_output=True,
                           timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return r.returncode == 0


class CleanShell:
    """Runs commands in `env -i` with HOME, the user PATH and DIR/setup.bash only; with
    `hidden`, inside a private mount namespace in which those directories (the source, build
    and devel trees) are empty, as on a machine that has only the install space."""

    def __init__(self, prefix, path, home, hidden=()):
        self.prefix, self.path, self.home, self.hidden = prefix, path, home, list(hidden)

    def run(self, cmd, timeout=120, extra_env=None, log_path=None):
        env = ["HOME=%s" % os.environ.get("HOME", "/root"), "PATH=%s" % self.path,
               "ROS_HOME=%s" % self.home, "ROS_LOG_DIR=%s" % os.path.join(self.home, "log"),
               "LANG=C.UTF-8"]
        env += ["%s=%s" % kv for kv in (extra_env or {}).items()]
        script = 'source "%s/setup.bash" && %s' % (self.prefix, cmd)
        argv = ["env", "-i"] + env + ["bash", "-c", script]
        if self.hidden:
            argv = ["unshare", "-m", "--propagation", "private", "bash", "-c", HIDE, "_",
                    str(len(self.hidden))] + self.hidden + argv
        r = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
        if log_path:
            with open(log_path, "w") as f:
                f.write("$ %s\n--- stdout\n%s\n--- stderr\n%s\n" % (cmd, r.stdout, r.stderr))
        return r


def tail(text, n=15):
    return "\n".join(text.strip().splitlines()[-n:])


def check(name, fn, cases):
    t0 = time.time()
    try:
        msg = fn()
    except subprocess.TimeoutExpired as e:
        msg = "timed out after %.0f s: %s" % (e.timeout, e.cmd)
    except Exception as e:  # a broken check is a failed case, not a crash of the suite
        msg = "%s: %s" % (type(e).__name__, e)
    log("%s %s (%.1f s)%s" % (name, "FAILED" if msg else "ok", time.time() - t0,
                              (": " + msg.splitlines()[0]) if msg else ""))
    cases.append((name, msg))


def check_build_paths(prefix, needles, cases):
    """The two cases on installed files that would name the source, build or devel tree."""
    def no_build_paths(binary):
        # catkin installs the devel space's message/cfg Python packages with their
        # __pycache__; the file name inside a .pyc only labels tracebacks.
        hits = ["%s names %s" % h for h in
                files_containing(prefix, needles, binary=binary, skip_suffixes=(".pyc",))]
        return ("%d installed %s files name the source/build/devel tree:\n"
                % (len(hits), "binary" if binary else "text") + "\n".join(hits[:30])
                ) if hits else None

    check("no_source_build_or_devel_paths_in_text_files", lambda: no_build_paths(False), cases)
    # Programs and libraries must not find their data through a compiled-in source path either.
    check("no_source_build_or_devel_paths_in_binaries", lambda: no_build_paths(True), cases)


def clean_shell(a, prefix, tmp):
    """The CleanShell of the runs: the user's PATH, a private ROS_HOME, the trees hidden."""
    path, py = user_path(a.ws)
    log("user PATH for the clean shell: %s (python3 without ROS first: %s)" % (path, py))
    home = os.path.join(tmp, "ros_home")
    os.makedirs(os.path.join(home, "log"))
    trees = sorted({os.path.realpath(d) for d in (os.path.join(a.ws, "src"), a.build, a.devel)
                    if os.path.isdir(d)})
    hidden = trees if can_hide(trees) else []
    log("source, build and devel trees %s" % (
        "hidden from the runs (private mount namespace)" if hidden else
        "NOT hidden (no private mount namespace here): the runs could still read them"))
    return CleanShell(prefix, path, home, hidden)


def check_help(sh, logs, cases):
    """One case per HELP_TOOLS row: --help exits 0 and prints the usage on stdout."""
    for pkg, exe, sub in HELP_TOOLS:
        def help_case(pkg=pkg, exe=exe, sub=sub):
            cmd = " ".join(["rosrun", pkg, exe] + sub + ["--help"])
            r = sh.run(cmd, timeout=60, log_path=os.path.join(logs, "help_%s.log" % exe))
            if r.returncode != 0:
                return "%s exited %d:\n%s" % (cmd, r.returncode, tail(r.stderr + r.stdout))
            if not r.stdout.strip():
                return "%s printed no usage on stdout" % cmd
            return None
        check("help_%s" % "_".join([exe.replace(".py", "")] + [s.replace("-", "_") for s in sub]),
              help_case, cases)


def check_pngs(sh, prefix, tmp, logs, cases):
    """The three tools' charts, written as PNG from the installed parameter and system files."""
    share = os.path.join(prefix, "share")

    def png_case(cmd, png, log_name):
        r = sh.run(cmd, timeout=300, log_path=os.path.join(logs, log_name))
        if r.returncode != 0:
            return "exit %d: %s\n%s" % (r.returncode, cmd, tail(r.stderr + r.stdout))
        if not os.path.isfile(png) or os.path.getsize(png) < 1000:
            return "no PNG written at %s" % png
        with open(png, "rb") as f:
            if f.read(8) != b"\x89PNG\r\n\x1a\n":
                return "%s is not a PNG" % png
        return None

    chart = os.path.join(tmp, "chart")
    check("trailer_stability_chart_png", lambda: png_case(
        "rosrun trailer_control trailer_stability chart --params %s/trailer_dynamics/config/"
        "car_trailer_full.yaml --speed -1 --ppsi2 10 --py -2:0:12 --ppsi1 0:15:12 --out %s.csv "
        "--png %s.png" % (share, chart, chart), chart + ".png", "trailer_stability_chart.log"),
        cases)
    dde = os.path.join(tmp, "dde_chart")
    check("dde_stability_chart_png", lambda: png_case(
        "rosrun delay_stability dde_stability chart --system %s/delay_stability/systems/"
        "scalar.yaml --x a=-2:1:8 --y b=-2:1:8 --out %s.csv --png %s.png" % (share, dde, dde),
        dde + ".png", "dde_stability_chart.log"), cases)
    zeta = os.path.join(tmp, "zeta")
    check("vsc_stability_zeta_curve_png", lambda: png_case(
        "rosrun vsc_delay vsc_stability zeta-curve --params %s/vsc_delay/config/"
        "vsc_understeer.yaml --speed 35 --linear --tau 0.05:0.3:4 --out %s.csv --png %s.png"
        % (share, zeta, zeta), zeta + ".png", "vsc_stability_zeta_curve.log"), cases)


def python_module_case(sh, ws, prefix, tmp, logs):
    """`import delay_stability` under /usr/bin/python3 from the install space: the module's own
    test (a copy, run outside the trees), which checks that the compiled part comes from the
    prefix (DELAY_STABILITY_EXPECT_PREFIX); the failure or None."""
    d = os.path.join(tmp, "python_test")
    os.makedirs(d)
    shutil.copy(os.path.join(ws, PYTHON_TEST), d)
    cmd = "cd %s && /usr/bin/python3 -m unittest -v test_python_module" % d
    r = sh.run(cmd, timeout=300, extra_env={"DELAY_STABILITY_EXPECT_PREFIX": prefix},
               log_path=os.path.join(logs, "python_module.log"))
    if r.returncode != 0:
        return "exit %d: %s\n%s" % (r.returncode, cmd, tail(r.stderr + r.stdout, 30))
    return None


def check_dde_roots(sh, prefix, logs, cases):
    """dde_stability roots on the installed example system files (the share's systems/)."""
    systems = os.path.join(prefix, "share", "delay_stability", "systems")

    def roots_case(name):
        cmd = "rosrun delay_stability dde_stability roots --system %s --json" % os.path.join(
            systems, name)
        r = sh.run(cmd, timeout=60, log_path=os.path.join(logs, "dde_roots_%s.log" % name))
        if r.returncode != 0:
            return "exit %d: %s\n%s" % (r.returncode, cmd, tail(r.stderr + r.stdout))
        try:
            j = json.loads(r.stdout)
        except ValueError:
            return "%s printed no JSON:\n%s" % (cmd, tail(r.stdout))
        if not j.get("converged") or len(j.get("roots", [])) != 6:
            return "%s: not converged or not 6 roots:\n%s" % (cmd, tail(r.stdout))
        return None

    for name in ("bench_10x3.yaml", "neural_network.yaml"):
        check("dde_stability_roots_%s" % name.replace(".yaml", ""),
              lambda name=name: roots_case(name), cases)


def sim_launch_case(sh, bag, logs):
    """sim.launch with record:=true against a master of its own; the failure or None."""
    from rosmaster.master import Master

    master = Master(port=0)  # the OS chooses the port, as rostest does
    master.start()
    try:
        deadline = time.time() + 10
        while not master.ok() and time.time() < deadline:
            time.sleep(0.05)
        uri = master.uri
        cmd = ("roslaunch --no-summary launch_configs sim.launch record:=true duration:=3 "
               "bag:=%s" % bag)
        r = sh.run(cmd, timeout=180, extra_env={"ROS_MASTER_URI": uri},
                   log_path=os.path.join(logs, "sim_launch.log"))
    finally:
        master.stop()
    if r.returncode != 0:
        return "exit %d: %s\n%s" % (r.returncode, cmd, tail(r.stderr + r.stdout))
    if not os.path.isfile(bag):
        return "no bag at %s:\n%s" % (bag, tail(r.stdout + r.stderr))
    return None


def report_case(sh, bag, tmp, logs):
    """bag_report on the bag of sim_launch_case; the failure or None."""
    if not os.path.isfile(bag):
        return "no bag from sim_launch_record_own_master"
    out = os.path.join(tmp, "report")
    cmd = "rosrun launch_configs bag_report %s --out %s --json" % (bag, out)
    r = sh.run(cmd, timeout=300, log_path=os.path.join(logs, "bag_report.log"))
    if r.returncode != 0:
        return "exit %d: %s\n%s" % (r.returncode, cmd, tail(r.stderr + r.stdout))
    s = json.loads(r.stdout.strip().splitlines()[-1])
    if s.get("verdict") not in ("stable", "unstable", "inconclusive"):
        return "no verdict in the summary: %r" % s
    if not os.path.isfile(os.path.join(out, "report.md")):
        return "no report.md in %s" % out
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ws", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--devel", required=True)
    ap.add_argument("--out", required=True, help="directory of the JUnit XML")
    ap.add_argument("--keep", action="store_true", help="keep the temporary install")
    a = ap.parse_args()
    # Absolute paths: a relative one would be searched for as a bare word ("build") in every
    # installed file, and found.
    a.ws, a.build, a.devel = (os.path.abspath(p) for p in (a.ws, a.build, a.devel))
    os.makedirs(a.out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="trailer_install_")
    cases = []
    prefix, err = install(a.build, tmp)
    cases.append(("install_into_temporary_prefix", err))
    log("install into %s: %s" % (prefix, err or "ok"))
    if err:
        junit(os.path.join(a.out, "install_space.xml"), "install_space", cases)
        return 1
    needles = sorted({os.path.join(os.path.realpath(a.ws), "src"), os.path.join(a.ws, "src"),
                      os.path.realpath(a.build), a.build, os.path.realpath(a.devel), a.devel})
    check_build_paths(prefix, needles, cases)
    sh = clean_shell(a, prefix, tmp)
    logs = os.path.join(tmp, "logs")
    os.makedirs(logs)
    check_help(sh, logs, cases)
    check_pngs(sh, prefix, tmp, logs, cases)
    check("python_module_from_install_space",
          lambda: python_module_case(sh, a.ws, prefix, tmp, logs), cases)
    check_dde_roots(sh, prefix, logs, cases)
    bag = os.path.join(tmp, "run.bag")
    check("sim_launch_record_own_master", lambda: sim_launch_case(sh, bag, logs), cases)
    check("bag_report_on_the_bag", lambda: report_case(sh, bag, tmp, logs), cases)

    failed = junit(os.path.join(a.out, "install_space.xml"), "install_space", cases)
    if a.keep or failed:
        log("kept %s (logs in %s)" % (tmp, logs))
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
