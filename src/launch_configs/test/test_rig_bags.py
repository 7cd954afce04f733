#!/usr/bin/python3
"""bag_report on emulated-rig bags recorded here in real time (issue 17): rig_emulated.launch
with the emulator's sensor noise and quantisation, 5 % packet loss both ways, armed at once,
pushed by rig_perturb (perturb:=A: psi2 by +-0.03 rad every 12 s, 3 pushes), each run ending
after 39 s; an unstable point (3 pushes, 33 s) and a quiet bag (armed, no push, 15 s). Four
bags, own master on an OS-chosen port each (sweep.start_master).

Expected numbers come from the engine (trailer_stability roots, called here through
launch_configs.theory), not from bag_report's own output:
- stable points (P_psi2 10, V -0.3 m/s; P_Y, P_psi1 = -12, 11.5 and -14, 11.5): every push is
  found, every event is stable, and the engine's decay for the run's gains with the delay and
  lag bag_report identified is within 5 % of every event's measured decay; the ideal theory (no
  delay, no lag) is more than 15 % off (the mismatch the identification explains);
- the batch view identifies one delay and lag from both stable bags; with them the engine's
  decay is within 5 % of each stable bag's median;
- unstable point (-10, 12.5: unstable in the ideal theory): every event unstable or jackknife;
- quiet bag: verdict quiet, no event, no decay rate.
"""
import csv
import fcntl
import functools
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from launch_configs import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
# The machine-wide lock of the heavy tests (rig_rt's load test, the Slurm test, the long
# fuzzers, the rig_driver rostests that time the rig link): the bags are recorded in real time,
# and two test runs recording at once starve each other's emulated rigs, so they take turns.
HEAVY_LOCK = "/tmp/trailer_suite_heavy.lock"
BAG_REPORT = os.path.join(os.path.dirname(HERE), "scripts", "bag_report")
COMMON = ["loss:=0.05", "arm:=true"]
PUSHES = ["perturb:=0.03", "perturb_every:=12", "perturb_first:=3", "perturb_count:=3",
          "duration:=39"]
UNSTABLE_PUSHES = ["perturb:=0.03", "perturb_every:=10", "perturb_first:=3",
                   "perturb_count:=3", "duration:=33"]


def raise_priority():
    """In the recording's processes (before exec): a higher CPU priority when the OS allows it
    (root, or CAP_SYS_NICE), as a rig PC gives its rig loop. The emulated rig is timed on the
    wall clock, so another test run's load on the same cores would otherwise change the loop's
    delay from push to push; without the privilege the priority stays as it is."""
    try:
        os.nice(-10)
    except OSError:
        pass


def record(bag, args, timeout=150):
    master = sweep.start_master()
    home = tempfile.mkdtemp(prefix="rig_bag_")
    try:
        env = dict(os.environ, ROS_MASTER_URI=master.uri, ROS_HOME=home,
                   ROS_LOG_DIR=os.path.join(home, "log"))
        env.pop("DISPLAY", None)
        cmd = ["roslaunch", "--no-summary", "launch_configs", "rig_emulated.launch",
               "record:=true", "bag:=" + bag] + COMMON + args
        with open(bag + ".log", "w") as log:
            subprocess.run(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, timeout=timeout,
                           preexec_fn=raise_priority)
    finally:
        master.stop()
        shutil.rmtree(home, ignore_errors=True)
    return bag


def report(bag, out):
    r = subprocess.run(["/usr/bin/python3", BAG_REPORT, bag, "--out", out, "--force", "--json",
                        "--no-chart"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f), r


def batch(folder, out):
    r = subprocess.run(["/usr/bin/python3", BAG_REPORT, "--batch", folder, "--out", out,
                        "--force", "--json"], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout)


def tool():
    from launch_configs import rig_ident

    return rig_ident.default_tool()


def theory_rate(summary, tau, lag):
    """The engine's decay rate and stability for the run's vehicle and gains."""
    from launch_configs import theory

    p = summary["parameters"]
    pf = os.path.join(os.path.dirname(summary["bag"]), "veh_%s.yaml" % os.getpid())
    theory.write_vehicle_file(summary["vehicle"], pf)
    r = theory.roots(pf, p["V"], (p["P_Y"], p["P_psi1"], p["P_psi2"]), tau, tool=tool(), T_a=lag)
    return -r["max_re"], r["stable"]


def rel(a, b):
    return abs(a - b) / abs(b)


def keeps_bags(test):
    """A test that fails keeps the bags, their launch logs (rig_rt's loop statistics included)
    and the reports, and names their folder: a recording disturbed by the machine cannot be
    recorded again."""

    @functools.wraps(test)
    def run(self):
        try:
            test(self)
        except AssertionError as e:
            type(self).failed = True
            kept = "(bags, launch logs and reports kept in %s)" % self.dir
            raise AssertionError("%s\n%s" % (e, kept)) from e
        except BaseException:
            type(self).failed = True
            raise

    return run


class RigBags(unittest.TestCase):
    failed = False

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="rig_bags_")
        bags = os.path.join(cls.dir, "bags")
        os.makedirs(bags)
        with open(HEAVY_LOCK, "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file is closed
            cls.stable = [record(os.path.join(bags, "stable_%d.bag" % k), PUSHES + g)
                          for k, g in enumerate((["P_Y:=-12", "P_psi1:=11.5"],
                                                 ["P_Y:=-14", "P_psi1:=11.5"]))]
            cls.unstable = record(os.path.join(bags, "unstable.bag"),
                                  UNSTABLE_PUSHES + ["P_Y:=-10", "P_psi1:=12.5"])
            cls.quiet = record(os.path.join(bags, "quiet.bag"), ["duration:=15"])
        cls.bags = bags

    @classmethod
    def tearDownClass(cls):
        if os.environ.get("KEEP_RIG_BAGS") or cls.failed:
            sys.stderr.write("test_rig_bags: bags, launch logs and reports kept in %s\n" % cls.dir)
            return
        shutil.rmtree(cls.dir, ignore_errors=True)

    def check_stable(self, k):
        out = os.path.join(self.dir, "stable_%d_report" % k)
        s, _ = report(self.stable[k], out)
        self.assertEqual(s["analysis_mode"], "events")
        ev = s["events"]
        self.assertEqual(len(ev), 3, [(e["onset"], e["verdict"], e["reason"]) for e in ev])
        for e in ev:
            self.assertEqual(e["verdict"], "stable", e["reason"])
        self.assertEqual(s["verdict"], "stable")
        # the relative time axes and the absolute start in the header
        self.assertTrue(s["t_start_utc"].startswith("20"))
        md = open(os.path.join(out, "report.md")).read()
        self.assertIn("recording start", md)
        self.assertIn("Effective delay and actuator lag", md)
        self.assertTrue(os.path.isfile(os.path.join(out, "events.png")))
        lat = s["latency"]
        self.assertLess(lat["controller"]["median"], 0.05, lat)
        self.assertLess(lat["round_trip"]["median"], 0.05, lat)
        self.assertEqual(lat["round_trip_source"], "rig_raw latency")
        idf = s["identification"]
        self.assertIsNotNone(idf["tau"], idf.get("message"))
        self.assertIsNotNone(idf["total_error"])
        rate, stable = theory_rate(s, idf["tau"], idf["lag"])
        self.assertTrue(stable)
        for e in ev:
            self.assertLess(rel(e["decay_rate"], rate), 0.05, (e["decay_rate"], rate, idf))
        ideal, _ = theory_rate(s, 0.0, 0.0)
        self.assertGreater(rel(s["event_summary"]["median_rate"], ideal), 0.15)
        return s

    @keeps_bags
    def test_stable_point_0(self):
        self.check_stable(0)

    @keeps_bags
    def test_stable_point_1(self):
        self.check_stable(1)

    @keeps_bags
    def test_batch_identifies_one_delay_and_lag(self):
        j = batch(self.bags, os.path.join(self.dir, "batch"))
        self.assertEqual(j["runs"], 4)
        self.assertEqual(len(j["charts"]), 1)
        idf = j["charts"][0]["identification"]
        self.assertIsNotNone(idf["tau"], idf)
        self.assertEqual(idf["events_used"], 6)
        self.assertTrue(os.path.isfile(os.path.join(self.dir, "batch", "chart_0.png")))
        from launch_configs import theory

        vehicle = os.path.join(self.dir, "batch", "theory_0", "vehicle.yaml")
        with open(os.path.join(self.dir, "batch", "points.csv")) as f:
            rows = [r for r in csv.DictReader(f) if r["verdict"] == "stable"]
        self.assertEqual(len(rows), 2)
        for r in rows:
            th = theory.roots(vehicle, float(r["V"]), (float(r["P_Y"]), float(r["P_psi1"]),
                                                       float(r["P_psi2"])),
                              idf["tau"], tool=tool(), T_a=idf["lag"])
            self.assertLess(rel(float(r["decay_rate"]), -th["max_re"]), 0.05,
                            (r["bag"], r["decay_rate"], th["max_re"], idf))

    @keeps_bags
    def test_unstable_point(self):
        s, _ = report(self.unstable, os.path.join(self.dir, "unstable_report"))
        _, stable0 = theory_rate(s, 0.0, 0.0)
        self.assertFalse(stable0)  # the point lies beyond the ideal boundary
        self.assertGreaterEqual(len(s["events"]), 2)
        for e in s["events"]:
            self.assertIn(e["verdict"], ("unstable", "jackknife"), e["reason"])
        self.assertEqual(s["verdict"], "unstable")

    @keeps_bags
    def test_quiet_bag(self):
        s, r = report(self.quiet, os.path.join(self.dir, "quiet_report"))
        self.assertEqual(s["verdict"], "quiet")
        self.assertEqual(s["events"], [])
        self.assertIsNone(s["decay_rate"])
        self.assertIn("no perturbation", s["verdict_reason"])


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("launch_configs", "test_rig_bags", RigBags)
