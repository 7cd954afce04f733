#!/usr/bin/python3
"""bag_report on the committed emulated-rig bags (issue 17): test/data/rig_bags, recorded in real
time by scripts/record_rig_bags.py (its MANIFEST.md says from which commit, on which machine,
under which load) from rig_emulated.launch with the emulator's sensor noise and quantisation,
5 % packet loss both ways, armed at once, pushed by rig_perturb (perturb:=A: psi2 by +-0.03 rad
every 12 s, 3 pushes), each run ending after 39 s; an unstable point (3 pushes, 33 s) and a
quiet bag (armed, no push, 15 s). The bags hold the topics bag_report reads (the script checks
that their reports equal those of the full recordings). First every bag's sha256 is checked
against manifest.json: a mismatch (or a missing or extra bag) fails every test, naming the file.
No master, no lock, no wall clock: the real-time recording is test_rig_live.py's.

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
A failing test keeps the reports and names their folder (KEEP_RIG_BAGS=1 keeps them always).
"""
import csv
import glob
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rig_bag_checks import (batch, check_stable, keep_or_remove, keeps_bags, rel,  # noqa
                            report, theory_rate, tool)

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "data", "rig_bags")
BAGS = ("stable_0.bag", "stable_1.bag", "unstable.bag", "quiet.bag")
RECORD = "/usr/bin/python3 src/launch_configs/scripts/record_rig_bags.py --force"


def verify_bags():
    """Every bag of the manifest is there, unchanged (sha256), and no other bag is."""
    from launch_configs.rig_recording import sha256

    path = os.path.join(DATA, "manifest.json")
    if not os.path.isfile(path):
        raise AssertionError("%s is missing: record the bags with %s" % (path, RECORD))
    with open(path) as f:
        listed = json.load(f)["bags"]
    found = sorted(os.path.basename(b) for b in glob.glob(os.path.join(DATA, "*.bag")))
    if sorted(listed) != sorted(BAGS) or found != sorted(BAGS):
        raise AssertionError("%s: bags %s, manifest.json lists %s, the test needs %s"
                             % (DATA, found, sorted(listed), sorted(BAGS)))
    for name in BAGS:
        got = sha256(os.path.join(DATA, name))
        if got != listed[name]["sha256"]:
            raise AssertionError("%s: sha256 %s, manifest.json says %s: the bag changed after it "
                                 "was recorded (restore it from git, or record all again with %s)"
                                 % (os.path.join(DATA, name), got, listed[name]["sha256"],
                                    RECORD))


class RigBags(unittest.TestCase):
    failed = False
    kept = "reports"

    @classmethod
    def setUpClass(cls):
        verify_bags()
        cls.dir = tempfile.mkdtemp(prefix="rig_bags_")
        cls.stable = [os.path.join(DATA, "stable_%d.bag" % k) for k in (0, 1)]
        cls.unstable = os.path.join(DATA, "unstable.bag")
        cls.quiet = os.path.join(DATA, "quiet.bag")

    @classmethod
    def tearDownClass(cls):
        keep_or_remove(cls, "test_rig_bags")

    @keeps_bags
    def test_stable_point_0(self):
        check_stable(self, self.stable[0], os.path.join(self.dir, "stable_0_report"), 3)

    @keeps_bags
    def test_stable_point_1(self):
        check_stable(self, self.stable[1], os.path.join(self.dir, "stable_1_report"), 3)

    @keeps_bags
    def test_batch_identifies_one_delay_and_lag(self):
        j = batch(DATA, os.path.join(self.dir, "batch"))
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
