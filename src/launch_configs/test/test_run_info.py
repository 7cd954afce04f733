#!/usr/bin/python3
"""rostest node for run_info: the latched message carries the dumped namespaces, scenario,
vehicle file and a git revision; the plant is started (pause service called with false) only
after the named node (this one, `starter_probe`) has subscribed to `state`, and exactly once."""
import sys
import time
import unittest

import rospy
import rostest
import yaml
from std_srvs.srv import SetBool, SetBoolResponse
from trailer_msgs.msg import CarTrailerState, RunInfo


class RunInfoTest(unittest.TestCase):
    def test_contract(self):
        calls = []

        def on_pause(req):
            calls.append((time.time(), req.data))
            return SetBoolResponse(True, "")

        rospy.Service("trailer_plant/pause", SetBool, on_pause)
        infos = []
        rospy.Subscriber("run_info", RunInfo, lambda m: infos.append(m))
        t_end = time.time() + 20.0
        while not infos and time.time() < t_end:
            time.sleep(0.05)
        self.assertTrue(infos, "no latched run_info")
        m = infos[0]
        self.assertEqual(m.scenario, "unit_scenario")
        self.assertEqual(m.vehicle_file, "/some/vehicle.yaml")
        self.assertTrue(m.git_revision)
        p = yaml.safe_load(m.parameters_yaml)
        self.assertEqual(p["/trailer_plant"]["m1"], 1300.0)
        self.assertEqual(p["/trailer_plant"]["initial"]["psi2"], 0.05)
        self.assertEqual(p["/trailer_controller"]["P_Y"], -0.6566)
        self.assertIsNone(p["/not_there"])  # a namespace asked for but unset is recorded
        self.assertTrue(p["/use_sim_time"] in (True, False))
        # not started before we listen to state
        time.sleep(1.0)
        self.assertEqual(calls, [], "plant started before the controller subscribed")
        t_sub = time.time()
        rospy.Subscriber("state", CarTrailerState, lambda m: None)
        t_end = time.time() + 10.0
        while not calls and time.time() < t_end:
            time.sleep(0.02)
        self.assertEqual(len(calls), 1, "pause service calls: %r" % calls)
        self.assertFalse(calls[0][1], "pause called with true: the plant would stay paused")
        self.assertGreaterEqual(calls[0][0], t_sub)
        time.sleep(0.5)
        self.assertEqual(len(calls), 1)
        # republished after the start
        t_end = time.time() + 5.0
        while len(infos) < 2 and time.time() < t_end:
            time.sleep(0.05)
        self.assertGreaterEqual(len(infos), 2)


if __name__ == "__main__":
    rospy.init_node("starter_probe")
    rostest.rosrun("launch_configs", "run_info_contract", RunInfoTest, sys.argv)
