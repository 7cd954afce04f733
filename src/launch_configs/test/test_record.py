#!/usr/bin/python3
"""The recorder loses nothing: a gated lockstep run of sim.launch as fast as possible (headless,
own master on a free port) is recorded with record:=true, and the bag holds every state the plant
published, from t = 0 to the run's duration at the integration step, each answered by one
steering command. (rosbag record, which drops when it falls behind, lost about 11 % of the
states and the first 0.27 s of the main job's run on the 2-core machine.)"""
import os
import shutil
import tempfile
import unittest

import numpy as np

from launch_configs import bag_io, sweep

DURATION = 4.0  # [s] sim
DT = 0.001      # [s] integration step = publishing period (publish_every 1)


class RecordTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="record_test_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_every_state_and_command_is_in_the_bag(self):
        bag = os.path.join(self.dir, "run.bag")
        log = os.path.join(self.dir, "roslaunch.log")
        ok, msg = sweep.run_point(bag, {"scenario": "straight_perturbed", "duration": DURATION,
                                        "dt": DT, "publish_every": 1,
                                        "record_topics": "state steering_cmd run_info"},
                                  300, log)
        self.assertTrue(ok, msg + "\n" + open(log).read()[-3000:])
        self.assertFalse(os.path.exists(bag + ".active"))
        run = bag_io.read_run(bag)
        n = int(round(DURATION / DT)) + 1
        expected = np.arange(n) * DT
        t = run["t"]
        self.assertEqual(len(t), n, "states in the bag: %d of %d (first %.3f s, last %.3f s)"
                         % (len(t), n, t[0], t[-1]))
        np.testing.assert_allclose(t, expected, atol=1e-9)
        self.assertEqual(run["warnings"], [])
        c = run["command"]
        self.assertIsNotNone(c)
        answered = np.unique(c["state_stamp"])
        # every state but possibly the last one (the run ends there) has its command
        self.assertGreaterEqual(len(answered), n - 1)
        np.testing.assert_allclose(answered[:n - 1], expected[:n - 1], atol=1e-9)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("launch_configs", "test_record", RecordTest)
