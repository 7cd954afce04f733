"""The checks of emulated-rig bags shared by test_rig_bags.py (the committed bags) and
test_rig_live.py (one bag recorded in real time): bag_report of a bag or a folder, the engine's
decay for a run (trailer_stability roots through launch_configs.theory, not bag_report's own
output), the checks of a stable point, and keeps_bags (a failing test keeps its folder)."""
import functools
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
BAG_REPORT = os.path.join(os.path.dirname(HERE), "scripts", "bag_report")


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
    with tempfile.TemporaryDirectory(prefix="rig_theory_") as d:
        pf = theory.write_vehicle_file(summary["vehicle"], os.path.join(d, "vehicle.yaml"))
        r = theory.roots(pf, p["V"], (p["P_Y"], p["P_psi1"], p["P_psi2"]), tau, tool=tool(),
                         T_a=lag)
    return -r["max_re"], r["stable"]


def rel(a, b):
    return abs(a - b) / abs(b)


def check_stable(tc, bag, out, pushes):
    """A stable point pushed `pushes` times: every push found, every event stable, the latency
    of the loop, the identified delay and lag, and the engine's decay for them within 5 % of
    every event's; the ideal theory (no delay, no lag) more than 15 % off. Returns the summary."""
    s, _ = report(bag, out)
    tc.assertEqual(s["analysis_mode"], "events")
    ev = s["events"]
    tc.assertEqual(len(ev), pushes, [(e["onset"], e["verdict"], e["reason"]) for e in ev])
    for e in ev:
        tc.assertEqual(e["verdict"], "stable", e["reason"])
    tc.assertEqual(s["verdict"], "stable")
    # the relative time axes and the absolute start in the header
    tc.assertTrue(s["t_start_utc"].startswith("20"))
    md = open(os.path.join(out, "report.md")).read()
    tc.assertIn("recording start", md)
    tc.assertIn("Effective delay and actuator lag", md)
    tc.assertTrue(os.path.isfile(os.path.join(out, "events.png")))
    lat = s["latency"]
    tc.assertLess(lat["controller"]["median"], 0.05, lat)
    tc.assertLess(lat["round_trip"]["median"], 0.05, lat)
    tc.assertEqual(lat["round_trip_source"], "rig_raw latency")
    idf = s["identification"]
    tc.assertIsNotNone(idf["tau"], idf.get("message"))
    tc.assertIsNotNone(idf["total_error"])
    rate, stable = theory_rate(s, idf["tau"], idf["lag"])
    tc.assertTrue(stable)
    for e in ev:
        tc.assertLess(rel(e["decay_rate"], rate), 0.05, (e["decay_rate"], rate, idf))
    ideal, _ = theory_rate(s, 0.0, 0.0)
    tc.assertGreater(rel(s["event_summary"]["median_rate"], ideal), 0.15)
    return s


def keeps_bags(test):
    """A test that fails marks its class failed (tearDownClass keeps the class's folder dir)
    and names that folder, and what it holds (the class's `kept`), in the failure; a class with
    a `conditions()` method (the load a real-time recording ran under) adds its text to every
    failure."""

    @functools.wraps(test)
    def run(self):
        try:
            test(self)
        except AssertionError as e:
            type(self).failed = True
            notes = ["(%s kept in %s)" % (self.kept, self.dir)]
            if hasattr(self, "conditions"):
                notes.insert(0, self.conditions())
            raise AssertionError("\n".join([str(e)] + notes)) from e
        except BaseException:
            type(self).failed = True
            raise

    return run


def keep_or_remove(cls, test_name):
    """The tearDownClass of a class with keeps_bags: keeps its folder (and names it) when a test
    failed or KEEP_RIG_BAGS is set, else removes it."""
    if os.environ.get("KEEP_RIG_BAGS") or cls.failed:
        sys.stderr.write("%s: %s kept in %s\n" % (test_name, cls.kept, cls.dir))
        return
    shutil.rmtree(cls.dir, ignore_errors=True)
