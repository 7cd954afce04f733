#!/usr/bin/python3
"""gain_sweep end to end, through trailer_batch (the default) and with --ros through the real
plant and controller nodes (headless, sim time, lockstep, one ROS master per run on an
OS-chosen port): two gain points whose verdicts are known independently of
this code — the paper's most stable point (P_Y, P_psi1, P_psi2) = (-0.6566, 6.182, 10) at
V = -1 m/s (paper 000, section 3) is stable; P_Y = +0.3 lies beyond the static boundary P_Y = 0
(a real root crosses zero there, paper-notes) and is unstable. Plus argument errors and the
no-overwrite rule."""
import csv
import json
import os
import shutil
import subprocess
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SWEEP = os.path.join(os.path.dirname(HERE), "scripts", "gain_sweep")


def sweep(*args, timeout=600):
    r = subprocess.run(["/usr/bin/python3", SWEEP] + list(args), capture_output=True, text=True,
                       timeout=timeout)
    return r.returncode, r.stdout, r.stderr


class GainSweepTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="gain_sweep_test_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_two_points(self):
        out = os.path.join(self.dir, "s")
        rc, so, se = sweep("--py", "-0.6566:0.3:2", "--ppsi1", "6.182:6.182:1", "--ppsi2", "10",
                           "--speed", "-1", "--duration", "20", "--no-theory", "--out", out,
                           "--ros", "--json")
        self.assertEqual(rc, 0, se)
        j = json.loads(so)
        self.assertEqual(j["points"], 2)
        self.assertEqual(j["failed"], 0, se)
        self.assertIn("ETA", se)
        rows = list(csv.DictReader(open(os.path.join(out, "sweep.csv"))))
        verdict = {round(float(r["P_Y"]), 4): r["verdict"] for r in rows}
        self.assertEqual(verdict, {-0.6566: "stable", 0.3: "unstable"})
        rate = {round(float(r["P_Y"]), 4): float(r["decay_rate"]) for r in rows}
        self.assertGreater(rate[-0.6566], 0.0)
        self.assertLess(rate[0.3], 0.0)
        self.assertEqual(len(os.listdir(os.path.join(out, "summaries"))), 2)
        self.assertEqual(os.listdir(os.path.join(out, "bags")), [])  # not kept by default
        for f in ("sweep.md", "sweep.png"):
            self.assertTrue(os.path.isfile(os.path.join(out, f)), f)
        rc, so, se = sweep("--py", "-1:0:2", "--ppsi1", "6:6:1", "--out", out)
        self.assertEqual(rc, 2)
        self.assertIn("--force", se)

    def test_two_points_batch(self):
        out = os.path.join(self.dir, "b")
        rc, so, se = sweep("--py", "-0.6566:0.3:2", "--ppsi1", "6.182:6.182:1", "--ppsi2", "10",
                           "--speed", "-1", "--duration", "20", "--out", out, "--json")
        self.assertEqual(rc, 0, se)
        j = json.loads(so)
        self.assertEqual((j["points"], j["failed"], j["path"]), (2, 0, "batch"))
        self.assertIn("ETA", se)
        rows = list(csv.DictReader(open(os.path.join(out, "sweep.csv"))))
        verdict = {round(float(r["PY"]), 4): r["verdict"] for r in rows}
        self.assertEqual(verdict[-0.6566], "stable")
        self.assertIn(verdict[0.3], ("unstable", "jackknife"))
        self.assertGreater(float(rows[0]["decay_rate"]), 0.0)
        self.assertLess(float(rows[0]["max_re"]), 0.0)
        self.assertEqual(j["agree_with_theory"], 2)
        for f in ("sweep.md", "sweep.png", "sweep.csv.meta.json"):
            self.assertTrue(os.path.isfile(os.path.join(out, f)), f)

    def test_bad_arguments(self):
        out = os.path.join(self.dir, "bad")
        for args, needle in ((["--py", "1:0:3", "--ppsi1", "0:1:2"], "--py"),
                             (["--py", "-1:0:3", "--ppsi1", "0:1"], "--ppsi1"),
                             (["--py", "-1:0:3", "--ppsi1", "0:1:2", "--speed", "0"], "--speed"),
                             (["--py", "-1:0:3", "--ppsi1", "0:1:2", "--delay", "-0.1"],
                              "--delay"),
                             (["--py", "-1:0:3", "--ppsi1", "0:1:2", "--jobs", "0"], "--jobs"),
                             (["--py", "-1:0:3", "--ppsi1", "0:1:2", "--scenario", "a;b"],
                              "--scenario"),
                             (["--py", "-1:0:3", "--ppsi1", "0:1:2", "--keep-bags"], "--ros")):
            rc, so, se = sweep(*(args + ["--out", out]))
            self.assertEqual(rc, 2, args)
            self.assertIn(needle, se)
            self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
