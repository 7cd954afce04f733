#!/usr/bin/python3
"""Figures of trailer_batch (printed as `name  text` lines for scripts/run_benchmarks.py):

- batch_sweep100x100_early: 100 x 100 sweep (P_Y -2:0.5, P_psi1 0:20, P_psi2 = 10, Table 1,
  V = -1 m/s, psi2(0) = 0.01 rad) of 40 s runs at dt = 1 ms on 2 threads, early stop on
  (target <= 60 s); batch_sweep100x100_full: the same without early stop;
- batch_vs_ros: seconds per point of `gain_sweep --ros` (2 points of 40 s, 1 job) against the
  batch sweep's seconds per point (wall / points, 2 threads): the ratio;
- batch_montecarlo10000: 10 000 runs of 40 s (C_F, C_R, C_T, m2 +-20 % uniform), 2 threads;
- batch_slurm_overhead: a 12 x 12 sweep of 40 s, unsharded on the local machine against
  `submit --shards 4 --wait` on a private one-node Slurm cluster (as test_slurm_submit.py sets
  it up; root only, skipped otherwise): the extra wall time of the array plus the merge.

The machine's load average is printed with each figure (other work slows every figure down).
BENCH_BATCH_SCALE=0.1 runs a tenth of the rows (a quick look).
"""
import json
import os
import subprocess
import sys
import tempfile
import time

SCALE = float(os.environ.get("BENCH_BATCH_SCALE", "1"))


def tool():
    from catkin.find_in_workspaces import find_in_workspaces

    return find_in_workspaces(["libexec"], project="trailer_control", path="trailer_batch",
                              first_match_only=True)[0]


def vehicle():
    import rospkg

    return os.path.join(rospkg.RosPack().get_path("trailer_dynamics"), "config",
                        "car_trailer_full.yaml")


def load():
    return "load %.1f" % os.getloadavg()[0]


def run(args, env=None):
    t0 = time.time()
    r = subprocess.run(args, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        raise RuntimeError("%s: exit %d: %s" % (args[1], r.returncode, r.stderr[-2000:]))
    return time.time() - t0, r.stdout


def main():
    tb, veh = tool(), vehicle()
    d = tempfile.mkdtemp(prefix="bench_batch_")
    n = max(2, int(round(100 * SCALE ** 0.5)))
    base = [tb, "sweep", "--params", veh, "--speed", "-1", "--gains", "-0.6566,6.182,10",
            "--vary", "PY=-2:0.5:%d" % n, "--vary", "Ppsi1=0:20:%d" % n, "--duration", "40",
            "--dt", "0.001", "--threads", "2", "--json"]
    w_early, so = run(base + ["--out", os.path.join(d, "early.csv")])
    j = json.loads(so)
    print("batch_sweep%dx%d_early  %.1f s wall, %d early stops of %d, %.3g steps/s (%s; target "
          "<= 60 s for 100 x 100)" % (n, n, w_early, j["early_stops"], j["rows"],
                                      j["steps"] / w_early, load()))
    w_full, so = run(base + ["--no-early-stop", "--out", os.path.join(d, "full.csv")])
    j = json.loads(so)
    print("batch_sweep%dx%d_full  %.1f s wall, %.3g steps/s (%s)" % (
        n, n, w_full, j["steps"] / w_full, load()))
    per_point = w_early / (n * n)
    try:
        out = os.path.join(d, "ros")
        from catkin.find_in_workspaces import find_in_workspaces

        gs = find_in_workspaces(["libexec"], project="launch_configs", path="gain_sweep",
                                first_match_only=True)[0]
        w_ros, _ = run(["/usr/bin/python3", gs, "--ros", "--py", "-0.6566:-0.5:2", "--ppsi1", "6.182:6.182:1",
                        "--duration", "40", "--no-theory", "--jobs", "1", "--out", out])
        print("batch_vs_ros  gain_sweep --ros %.1f s per point (40 s, 1 job) vs batch %.4f s per "
              "point (2 threads, early stop): %.0fx (%s)" % (w_ros / 2, per_point,
                                                            w_ros / 2 / per_point, load()))
    except Exception as e:  # noqa: BLE001
        print("batch_vs_ros  FAILED: %s" % str(e)[:200])
    runs = max(10, int(10000 * SCALE))
    w_mc, so = run([tb, "montecarlo", "--params", veh, "--speed", "-1", "--gains",
                    "-0.6566,6.182,10", "--runs", str(runs), "--seed", "1", "--perturb",
                    "C_F=0.2,C_R=0.2,C_T=0.2,m2=0.2", "--duration", "40", "--threads", "2",
                    "--out", os.path.join(d, "mc.csv"), "--json"])
    j = json.loads(so)
    print("batch_montecarlo%d  %.1f s wall, p_stable %.3f [%.3f, %.3f], %d early stops (%s)" % (
        runs, w_mc, j["p_stable"], j["ci95_low"], j["ci95_high"], j["early_stops"], load()))
    slurm(tb, veh, d)


def slurm(tb, veh, d):
    if os.geteuid() != 0:
        print("batch_slurm_overhead  skipped: not root (the private Slurm cluster needs root)")
        return
    here = os.path.dirname(os.path.realpath(__file__))
    src = os.path.join(here, "..", "test")
    try:
        import rospkg

        src = os.path.join(rospkg.RosPack().get_path("trailer_control"), "test")
    except Exception:  # noqa: BLE001
        pass
    sys.path.insert(0, src)
    try:
        import fcntl

        import test_slurm_submit as tss
    except ImportError:
        print("batch_slurm_overhead  skipped: test/test_slurm_submit.py not found (source tree)")
        return
    root = tempfile.mkdtemp(prefix="bench_slurm_")
    for sub in ("munge", "state", "spool", "log"):
        os.makedirs(os.path.join(root, sub), mode=0o700)
    lock = open(tss.LOCK, "a")
    fcntl.flock(lock, fcntl.LOCK_EX)
    c = tss.Cluster(root)
    try:
        c.start_munge()
        c.start_slurm()
        args = ["sweep", "--params", veh, "--speed", "-1", "--gains", "-0.6566,6.182,10",
                "--vary", "PY=-2:0.5:12", "--vary", "Ppsi1=0:20:12", "--duration", "40",
                "--threads", "1"]
        w1, _ = run([tb] + args + ["--out", os.path.join(d, "s_whole.csv")], env=c.env)
        w4, _ = run([tb, "submit", "--scheduler", "slurm", "--shards", "4", "--wait", "--out",
                     os.path.join(d, "s_job")] + args, env=c.env)
        print("batch_slurm_overhead  12x12 sweep: unsharded %.1f s (1 thread), 4-shard array + "
              "merge %.1f s: overhead %+.1f s (%s; the array's tasks share the 2 cores)" % (
                  w1, w4, w4 - w1, load()))
    finally:
        c.stop()
        fcntl.flock(lock, fcntl.LOCK_UN)


if __name__ == "__main__":
    main()
