#!/usr/bin/python3
"""rostest: zeroing the angle sensors. The emulated rig's sensors are mounted at psi1 = 3021 and
psi2 = 16300 counts (config/emulator.yaml, psi2 near the wrap); the driver starts with zero
offsets. rig_calibrate (the tool, through ~calibrate) must find the mounting offsets with the
vehicle straight, write them to YAML and apply them; it is refused while armed and fails while
the vehicle moves."""
import json
import math
import os
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rig_test_common import DRIVER, Monitor, call_trigger, set_emulator_state  # noqa: E402

CPR = 16384.0
PSI1_MOUNT, PSI2_MOUNT = 3021.0, 16300.0


def circ(a, b):
    d = (a - b) % CPR
    return min(d, CPR - d)


class RigCalibrate(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rig_calibrate_test")
        cls.m = Monitor()
        cls.m.wait(lambda m: m.states > 50, 30.0, "states")
        cls.out = "/tmp/rig_calibrate_test_%d.yaml" % os.getpid()

    def tool(self, *extra):
        cmd = [sys.executable, subprocess.check_output(["rospack", "find", "rig_driver"]).decode()
               .strip() + "/scripts/rig_calibrate", "--json"] + list(extra)
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=60)
        return p.returncode, p.stdout.decode(), p.stderr.decode()

    def test_1_uncalibrated_reads_the_mounting_offsets(self):
        with self.m.lock:
            psi1, psi2 = self.m.state.psi1, self.m.state.psi2
        self.assertAlmostEqual(psi1, 2 * math.pi * PSI1_MOUNT / CPR, delta=4 * 2 * math.pi / CPR)
        self.assertAlmostEqual(psi2, -2 * math.pi * (PSI2_MOUNT - CPR) / CPR,
                               delta=4 * 2 * math.pi / CPR)

    def test_2_refused_while_armed(self):
        self.assertTrue(call_trigger(DRIVER + "/arm").success)
        r = call_trigger(DRIVER + "/calibrate")
        self.assertFalse(r.success)
        self.assertIn("armed", r.message)
        self.assertTrue(call_trigger(DRIVER + "/disarm").success)

    def test_3_tool_zeroes_and_writes_yaml(self):
        rc, out, err = self.tool("--out", self.out)
        self.assertEqual(rc, 0, out + err)
        res = json.loads(out)
        self.assertTrue(res["success"], res["message"])
        self.assertLess(circ(res["psi1_offset"], PSI1_MOUNT), 1.0)
        self.assertLess(circ(res["psi2_offset"], PSI2_MOUNT), 1.0)
        with open(self.out) as f:
            y = yaml.safe_load(f)
        self.assertAlmostEqual(y["psi1_offset"], res["psi1_offset"], places=3)
        self.assertAlmostEqual(y["psi2_offset"], res["psi2_offset"], places=3)
        time.sleep(0.2)
        with self.m.lock:
            self.assertLess(abs(self.m.state.psi1), 4 * 2 * math.pi / CPR)
            self.assertLess(abs(self.m.state.psi2), 4 * 2 * math.pi / CPR)

    def test_4_fails_while_moving(self):
        # Someone swings the trailer by hand during the calibration window.
        stop = threading.Event()

        def swing():
            k = 0
            while not stop.is_set():
                set_emulator_state(psi2=0.05 if k % 2 else -0.05)
                k += 1
                time.sleep(0.05)

        th = threading.Thread(target=swing, daemon=True)
        th.start()
        try:
            r = call_trigger(DRIVER + "/calibrate")
        finally:
            stop.set()
            th.join()
        self.assertFalse(r.success, r.message)
        self.assertIn("spread", r.message)

    def test_5_bad_arguments(self):
        rc, out, err = self.tool("--out", "/nonexistent_dir/x.yaml")
        self.assertEqual(rc, 2)
        self.assertIn("--out", err)


if __name__ == "__main__":
    rostest.rosrun("rig_driver", "rig_calibrate", RigCalibrate)
