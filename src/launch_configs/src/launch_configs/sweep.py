"""Gain sweep: for a grid of (P_Y, P_psi1) points run the closed loop headless, in sim time and
lockstep (as fast as the loop goes), record each run, summarise it with the bag analysis, and
draw the simulated stable/unstable map over the linear stability boundary computed by
trailer_stability for the same delay and filter (the prediction paper 000 left open).

Two paths:
- run_batch_sweep (the default of gain_sweep): `trailer_batch sweep`, the same closed loop (the
  nodes' objects in lockstep order, bit-identical to sim.launch) without ROS, in-process;
- run_sweep (gain_sweep --ros, the cross-check): each run is a separate `roslaunch
  launch_configs sim.launch ...` with its own master and its own ROS_HOME, so sweeps do not
  collide with each other or with tests. The master is started the way rostest starts one: in
  this process, on a port the OS chooses (port 0), and its URI is passed to roslaunch in
  ROS_MASTER_URI (no "pick a free port, close it, hope").
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from . import batch, report
from .bag_io import BagError, read_run, run_parameters


def start_master():
    """A private ROS master on an OS-chosen port, in this process (as rostest does)."""
    from rosmaster.master import Master

    m = Master(port=0)
    m.start()
    deadline = time.time() + 10
    while not m.ok() and time.time() < deadline:
        time.sleep(0.01)
    return m


def grid(rng):
    a, b, n = rng
    return list(np.linspace(a, b, int(n)))


def run_point(out_bag, launch_args, timeout, log_path):
    """One closed-loop run; returns (ok, message)."""
    master = start_master()
    try:
        return _run_point(master.uri, out_bag, launch_args, timeout, log_path)
    finally:
        master.stop()


def _run_point(master_uri, out_bag, launch_args, timeout, log_path):
    home = tempfile.mkdtemp(prefix="sweep_ros_")
    env = dict(os.environ)
    env.update(ROS_MASTER_URI=master_uri, ROS_HOME=home, ROS_LOG_DIR=os.path.join(home, "log"))
    env.pop("DISPLAY", None)
    cmd = ["roslaunch", "--no-summary", "launch_configs", "sim.launch",
           "record:=true", "bag:=%s" % out_bag, "rviz:=false", "required:=true",
           "record_topics:=state run_info"] + \
        ["%s:=%s" % kv for kv in launch_args.items()]
    with open(log_path, "w") as log:
        log.write(" ".join(cmd) + "\n")
        log.flush()
        try:
            p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env,
                                 start_new_session=True)
        except FileNotFoundError as e:
            shutil.rmtree(home, ignore_errors=True)
            return False, "cannot start roslaunch (%s)" % e
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, 2)  # SIGINT: roslaunch shuts down and the bag is closed
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, 9)
                p.wait()
            shutil.rmtree(home, ignore_errors=True)
            return False, "timed out after %.0f s (see %s)" % (timeout, log_path)
    shutil.rmtree(home, ignore_errors=True)
    if not os.path.exists(out_bag):
        return False, "roslaunch exited with %d and wrote no bag (see %s)" % (rc, log_path)
    return True, ""


def run_sweep(out_dir, py_range, ppsi1_range, fixed, jobs=1, timeout=600, keep_bags=False,
              theory_enabled=True, tool=None, progress=True):
    """fixed: launch arguments common to all points (scenario, vehicle, speed, P_psi2, delay,
    filter, sample, duration, psi2_0, publish_every). Writes out_dir/sweep.md, sweep.csv,
    sweep.png, summaries/*.json (bags/*.bag with keep_bags)."""
    bags = os.path.join(out_dir, "bags")
    logs = os.path.join(out_dir, "logs")
    sums = os.path.join(out_dir, "summaries")
    for d in (bags, logs, sums):
        os.makedirs(d, exist_ok=True)
    points = [(py, p1) for p1 in grid(ppsi1_range) for py in grid(py_range)]
    results, failures = [], []
    t0 = time.time()
    from concurrent.futures import ThreadPoolExecutor

    def one(k, py, p1):
        name = "run_%03d_PY%+.4f_Ppsi1%+.4f" % (k, py, p1)
        bag = os.path.join(bags, name + ".bag")
        args = dict(fixed)
        args.update(P_Y=repr(float(py)), P_psi1=repr(float(p1)))
        ok, msg = run_point(bag, args, timeout, os.path.join(logs, name + ".log"))
        if not ok:
            return name, None, msg
        try:
            run = read_run(bag)
            s = report.analyse(run, run_parameters(run))
        except BagError as e:
            return name, None, str(e)
        with open(os.path.join(sums, name + ".json"), "w") as f:
            json.dump(report._jsonable(s), f, indent=1, sort_keys=True)
        if not keep_bags:
            os.remove(bag)
        return name, s, ""

    done = 0
    with ThreadPoolExecutor(max_workers=max(1, int(jobs))) as ex:
        futs = [ex.submit(one, k, py, p1) for k, (py, p1) in enumerate(points)]
        for fu in futs:
            name, s, msg = fu.result()
            done += 1
            if s is None:
                failures.append((name, msg))
            else:
                results.append(s)
            if progress:
                el = time.time() - t0
                sys.stderr.write("sweep: %d/%d done (%s: %s), elapsed %.0f s, ETA %.0f s\n" % (
                    done, len(points), name, s["verdict"] if s else "FAILED: " + msg, el,
                    el / done * (len(points) - done)))
    info = None
    if results:
        groups = {}
        for s in results:
            groups.setdefault(batch._group_key(s), []).append(s)
        key = max(groups, key=lambda k: len(groups[k]))
        n = max(61, 4 * max(int(py_range[2]), int(ppsi1_range[2])))
        info = batch._group_chart(0, key, groups[key], out_dir, tool, theory_enabled, min(n, 201),
                                  ranges=(py_range, ppsi1_range), png="sweep.png")
    _write_sweep(out_dir, points, results, failures, fixed, py_range, ppsi1_range, info, t0)
    return {"points": len(points), "results": results, "failures": failures, "chart": info}


def _write_sweep(out_dir, points, results, failures, fixed, py_range, ppsi1_range, info, t0):
    """sweep.csv (one row per simulated point) and sweep.md (summary, chart, failures)."""
    with open(os.path.join(out_dir, "sweep.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["P_Y", "P_psi1", "verdict", "decay_rate", "peak_hitch_angle", "jackknife",
                    "theory_verdict_grid"])
        for s in results:
            p = s["parameters"]
            w.writerow([p["P_Y"], p["P_psi1"], s["verdict"], s["decay_rate"],
                        s["peak_hitch_angle"], int(bool(s["jackknife_events"])),
                        s.get("theory_verdict_grid", "")])
    L = ["# Gain sweep\n",
         "%d points (P_Y %g ... %g, P_psi1 %g ... %g), %d failed; fixed: %s\n" % (
             len(points), py_range[0], py_range[1], ppsi1_range[0], ppsi1_range[1],
             len(failures), ", ".join("%s=%s" % kv for kv in sorted(fixed.items()))),
         "wall time %.0f s.\n" % (time.time() - t0)]
    if info:
        if info["error"]:
            L.append("theory: %s\n" % info["error"])
        if info["agree"] is not None:
            L.append("simulated verdict equals the linear theory at %d of %d points.\n"
                     % (info["agree"], info["n"]))
        L.append("![sweep](sweep.png)\n")
    for name, msg in failures:
        L.append("- %s failed: %s" % (name, msg))
    with open(os.path.join(out_dir, "sweep.md"), "w") as f:
        f.write("\n".join(L) + "\n")


def batch_tool():
    """The trailer_batch command: $TRAILER_BATCH, or rosrun trailer_control trailer_batch."""
    env = os.environ.get("TRAILER_BATCH")
    return env.split() if env else ["rosrun", "trailer_control", "trailer_batch"]


def package_file(package, *parts):
    """A file of a ROS package (source tree or install space)."""
    import rospkg

    return os.path.join(rospkg.RosPack().get_path(package), *parts)


def run_batch_sweep(out_dir, py_range, ppsi1_range, fixed, threads=2, progress=True):
    """The sweep by trailer_batch (no ROS): out_dir/sweep.csv (+ .meta.json), sweep.png (verdicts
    over the linear boundary), sweep.md. fixed: as run_sweep's. Returns the summary dict."""
    # The vehicle file lives with the model that owns its keys, as in the launch files.
    vehicle = fixed.get("vehicle") or package_file("trailer_dynamics", "config",
                                                   "car_trailer_full.yaml")
    scenario = package_file("launch_configs", "config", "scenarios", fixed["scenario"] + ".yaml")
    csv_path = os.path.join(out_dir, "sweep.csv")
    png = os.path.join(out_dir, "sweep.png")
    cmd = batch_tool() + [
        "sweep", "--params", vehicle, "--scenario", scenario, "--speed", fixed["speed"],
        "--gains", "%s,%s,%s" % (repr(float(py_range[0])), repr(float(ppsi1_range[0])),
                                 fixed["P_psi2"]),
        "--vary", "PY=%r:%r:%d" % (float(py_range[0]), float(py_range[1]), int(py_range[2])),
        "--vary", "Ppsi1=%r:%r:%d" % (float(ppsi1_range[0]), float(ppsi1_range[1]),
                                      int(ppsi1_range[2])),
        "--delay", fixed["delay"], "--filter", fixed["filter"], "--sample", fixed["sample"],
        "--duration", fixed["duration"], "--psi2-0", fixed["psi2_0"],
        "--threads", str(int(threads)), "--out", csv_path, "--png", png, "--json"]
    t0 = time.time()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=None if progress else subprocess.PIPE,
                       text=True)
    if r.returncode != 0:
        return {"points": int(py_range[2]) * int(ppsi1_range[2]), "results": [],
                "failures": [("trailer_batch", "exit %d: %s" % (r.returncode, " ".join(cmd)))],
                "chart": None, "rc": r.returncode}
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    results = []
    agree = 0
    for row in rows:
        theory = "stable" if row["max_re"] and float(row["max_re"]) < 0 else "unstable"
        verdict = "stable" if row["verdict"] == "stable" else "unstable"
        agree += theory == verdict
        results.append({"verdict": verdict, "simulated": row["verdict"], "row": row})
    L = ["# Gain sweep (trailer_batch)\n",
         "%d points (P_Y %g ... %g, P_psi1 %g ... %g); fixed: %s\n" % (
             len(rows), py_range[0], py_range[1], ppsi1_range[0], ppsi1_range[1],
             ", ".join("%s=%s" % kv for kv in sorted(fixed.items()))),
         "wall time %.1f s (the closed loop of sim.launch without ROS; `gain_sweep --ros` runs "
         "every point through roslaunch as a cross-check).\n" % (time.time() - t0),
         "simulated verdict equals the linear theory at %d of %d points.\n" % (agree, len(rows)),
         "![sweep](sweep.png)\n"]
    with open(os.path.join(out_dir, "sweep.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    return {"points": len(rows), "results": results, "failures": [],
            "chart": {"agree": agree, "error": None, "n": len(rows)}, "rc": 0}
