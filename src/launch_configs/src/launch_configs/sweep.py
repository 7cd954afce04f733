"""Gain sweep: for a grid of (P_Y, P_psi1) points run the closed loop headless, in sim time and
lockstep (as fast as the loop goes), record each run, summarise it with the bag analysis, and
draw the simulated stable/unstable map over the linear stability boundary computed by
trailer_stability for the same delay and filter (the prediction paper 000 left open).

Each run is a separate `roslaunch -p PORT launch_configs sim.launch ...` with its own master on a
free port and its own ROS_HOME, so sweeps do not collide with each other or with tests.
"""
import csv
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np

from . import batch, report
from .bag_io import BagError, read_run, run_parameters


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def grid(rng):
    a, b, n = rng
    return list(np.linspace(a, b, int(n)))


def run_point(out_bag, launch_args, timeout, log_path):
    """One closed-loop run; returns (ok, message)."""
    port = free_port()
    home = tempfile.mkdtemp(prefix="sweep_ros_")
    env = dict(os.environ)
    env.update(ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=home,
               ROS_LOG_DIR=os.path.join(home, "log"))
    env.pop("DISPLAY", None)
    cmd = ["roslaunch", "-p", str(port), "--no-summary", "launch_configs", "sim.launch",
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
    return {"points": len(points), "results": results, "failures": failures, "chart": info}
