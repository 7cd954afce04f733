#!/usr/bin/python3
"""The one real-time recording of an emulated-rig run (issue 17): rig_rt in its loop on the wall
clock, the driver, pushes, the recording, bag_report. rig_emulated.launch with the emulator's
sensor noise and quantisation, 5 % packet loss both ways, armed at once, pushed by rig_perturb
at the stable point P_Y, P_psi1 = -12, 11.5 (P_psi2 10, V -0.3 m/s): psi2 by +-0.03 rad at 3 s
and 15 s, the run ending after 27 s (the two pushes of the committed bags' 39-s runs, each with
the same 12 s to the next push or the end), own master on an OS-chosen port, under the
heavy-test lock (/tmp/trailer_suite_heavy.lock), at nice -10 when the OS allows it
(launch_configs.rig_recording, as scripts/record_rig_bags.py records the committed bags).

Checked as test_rig_bags.py checks the committed stable bags (rig_bag_checks.check_stable;
expected numbers from the engine, trailer_stability through launch_configs.theory): both pushes
found, every event stable, controller and round-trip latency medians below 50 ms, the delay and
lag identified, and the engine's decay for them within 5 % of every event's; the ideal theory
(no delay, no lag) more than 15 % off.

The emulated rig's figures depend on the machine's load, so the test measures the load it ran
under: rig_rt's missed ticks (overruns) and loop jitter from its statistics at exit in the launch
log (checked to be there), and the load average before and after the recording. Every failure
message gives those figures (the bounds are not loosened for them), and they are printed on
stderr after the recording. A failing check keeps the bag, its launch log and the report and
names their folder (KEEP_RIG_BAGS=1 keeps them always).
"""
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rig_bag_checks import check_stable, keep_or_remove, keeps_bags  # noqa: E402

from launch_configs import rig_recording  # noqa: E402

PUSHES = [a for a in rig_recording.PUSHES if not a.startswith(("perturb_count:=", "duration:="))]
# rig_rt at SCHED_FIFO 80, as on the cRIO: the decay and latency are judged on the wall clock
LIVE = (PUSHES + ["perturb_count:=2", "duration:=27", "rt_priority:=80"] +
        rig_recording.STABLE_GAINS[0])


class RigLive(unittest.TestCase):
    failed = False
    kept = "bag, launch log and report"

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="rig_live_")
        cls.bag = os.path.join(cls.dir, "live.bag")
        cls.niceness = rig_recording.recording_niceness()
        cls.load = {}
        cls.rc, cls.stats = None, None
        with rig_recording.heavy_lock():
            cls.load["before"] = os.getloadavg()
            try:
                cls.rc = rig_recording.record(cls.bag, LIVE)
            except subprocess.TimeoutExpired as e:  # the checks fail on the bag, with the load
                cls.rc = "none: killed after %g s" % e.timeout
            finally:
                cls.load["after"] = os.getloadavg()
                cls.stats = rig_recording.loop_stats(cls.bag + ".log")
        sys.stderr.write("test_rig_live: %s\n" % cls.conditions())

    @classmethod
    def tearDownClass(cls):
        keep_or_remove(cls, "test_rig_live")

    @classmethod
    def conditions(cls):
        """The load the recording ran under, for every failure message."""
        load = "; ".join("load average %s %s" % (k, "/".join("%.2f" % x for x in v))
                         for k, v in sorted(cls.load.items(), reverse=True))
        return "recorded under: %s; %s; niceness %d; nproc %d; roslaunch exit %s" % (
            rig_recording.describe_stats(cls.stats), load, cls.niceness, os.cpu_count(), cls.rc)

    @keeps_bags
    def test_load_measured(self):
        log = open(self.bag + ".log", errors="replace").read()
        self.assertIsNotNone(self.stats, "no rig_rt loop statistics in the launch log:\n"
                             + log[-3000:])
        self.assertTrue(self.stats["what"].startswith("at exit"), self.stats["line"])
        # 27 s of a 1 kHz loop: the ticks it ran and those it missed cover the run
        self.assertGreater(self.stats["ticks"] + self.stats["overruns"], 27000, self.stats)
        self.assertTrue(os.path.isfile(self.bag), log[-3000:])

    @keeps_bags
    def test_pushes_stable_latency_decay(self):
        check_stable(self, self.bag, os.path.join(self.dir, "live_report"), 2)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("launch_configs", "test_rig_live", RigLive)
