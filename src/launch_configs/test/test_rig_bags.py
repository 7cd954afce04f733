#!/usr/bin/python3
"""bag_report on emulated-rig bags recorded here in real time (issue 17): rig_emulated.launch
with the sensor noise of the emulator, 5 % packet loss both ways, armed at once, pushed by
rig_perturb (perturb:=A, psi2 by +-A every 10 s, 3 pushes), each run ending after 33 s; one
quiet bag (armed, no push). Own master on an OS-chosen port per bag (sweep.run_point's way).

Expected numbers come from the engine (trailer_stability roots, called here), not from
bag_report:
- stable point (P_Y -10, P_psi1 11, P_psi2 10, V -0.3): every push found, every event stable;
  the linear theory with the delay and lag bag_report identified, computed here with
  trailer_stability, has the measured median decay within 5 %, each event within 10 %;
- unstable point (P_psi1 12.5, unstable in the theory with and without delay): every event
  unstable or jackknife;
- quiet bag: verdict quiet, no event, no decay rate.
"""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

from launch_configs import sweep

HERE = os.path.dirname(os.path.abspath(__file__))
BAG_REPORT = os.path.join(os.path.dirname(HERE), "scripts", "bag_report")
COMMON = ["loss:=0.05", "arm:=true"]
PUSHES = ["perturb:=0.03", "perturb_every:=10", "perturb_first:=3", "perturb_count:=3",
          "duration:=33"]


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
            subprocess.run(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, timeout=timeout)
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


def tool():
    from launch_configs import rig_ident

    return rig_ident.default_tool()


def theory_rate(summary, tau, lag):
    from launch_configs import theory

    p = summary["parameters"]
    pf = os.path.join(os.path.dirname(summary["bag"]), "veh_%s.yaml" % os.getpid())
    theory.write_vehicle_file(summary["vehicle"], pf)
    r = theory.roots(pf, p["V"], (p["P_Y"], p["P_psi1"], p["P_psi2"]), tau, tool=tool(), T_a=lag)
    return -r["max_re"], r["stable"]


class RigBags(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="rig_bags_")
        cls.stable = record(os.path.join(cls.dir, "stable.bag"),
                            PUSHES + ["P_Y:=-10", "P_psi1:=11"])
        cls.unstable = record(os.path.join(cls.dir, "unstable.bag"),
                              PUSHES + ["P_Y:=-10", "P_psi1:=12.5"])
        cls.quiet = record(os.path.join(cls.dir, "quiet.bag"), ["duration:=15"])

    @classmethod
    def tearDownClass(cls):
        if os.environ.get("KEEP_RIG_BAGS"):
            return
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_stable_point(self):
        s, _ = report(self.stable, os.path.join(self.dir, "stable_report"))
        self.assertEqual(s["analysis_mode"], "events")
        ev = s["events"]
        self.assertEqual(len(ev), 3, [(e["onset"], e["verdict"], e["reason"]) for e in ev])
        for e in ev:
            self.assertEqual(e["verdict"], "stable", e["reason"])
        self.assertEqual(s["verdict"], "stable")
        # the relative time axes and the absolute start in the header
        self.assertTrue(s["t_start_utc"].startswith("20"))
        md = open(os.path.join(self.dir, "stable_report", "report.md")).read()
        self.assertIn("recording start", md)
        self.assertTrue(os.path.isfile(os.path.join(self.dir, "stable_report", "events.png")))
        lat = s["latency"]
        self.assertIsNotNone(lat["controller"])
        self.assertIsNotNone(lat["round_trip"])
        self.assertLess(lat["controller"]["median"], 0.05)
        idf = s["identification"]
        self.assertIsNotNone(idf["tau"], idf.get("message"))
        rate, stable = theory_rate(s, idf["tau"], idf["lag"])
        self.assertTrue(stable)
        med = s["event_summary"]["median_rate"]
        self.assertLess(abs(med - rate) / rate, 0.05, (med, rate, idf))
        for e in ev:
            self.assertLess(abs(e["decay_rate"] - rate) / rate, 0.10, (e["decay_rate"], rate))

    def test_unstable_point(self):
        s, _ = report(self.unstable, os.path.join(self.dir, "unstable_report"))
        _, stable0 = theory_rate(s, 0.0, 0.0)
        self.assertFalse(stable0)  # the point lies beyond the ideal boundary
        self.assertGreaterEqual(len(s["events"]), 1)
        for e in s["events"]:
            self.assertIn(e["verdict"], ("unstable", "jackknife"), e["reason"])
        self.assertEqual(s["verdict"], "unstable")

    def test_quiet_bag(self):
        s, r = report(self.quiet, os.path.join(self.dir, "quiet_report"))
        self.assertEqual(s["verdict"], "quiet")
        self.assertEqual(s["events"], [])
        self.assertIsNone(s["decay_rate"])
        self.assertIn("no perturbation", s["verdict_reason"])


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("launch_configs", "test_rig_bags", RigBags)
