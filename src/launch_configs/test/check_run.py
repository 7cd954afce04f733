#!/usr/bin/python3
"""rostest node: a scenario launched by a .test file comes up and produces state.

Private parameters:
  ~scenario (str)        expected RunInfo.scenario
  ~until (float)         sim time [s, relative to the first state] the run must reach (default 5)
  ~timeout (float)       wall seconds allowed for that (default 40)
  ~state_type (str)      car_trailer (CarTrailerState, default) | vehicle (VehicleState)
  ~state_topic (str)     default "state"
  ~psi2_below (float)    if > 0: |psi2| must fall below it before ~until (perturbation decays)
  ~Y_above (float)       if set: Y must exceed it before ~until (lane change under way)
  ~params_contain (str)  space-separated parameter names that run_info must carry, e.g.
                         "/trailer_plant/m1 /trailer_controller/P_Y"
  ~params_equal (str)    space-separated NAME=VALUE pairs run_info must carry (numbers)
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
import yaml
from trailer_msgs.msg import CarTrailerState, RunInfo, VehicleState


def lookup(d, path):
    # parameters_yaml keys are resolved namespaces ('/trailer_plant') holding nested dicts
    parts = [p for p in path.split("/") if p]
    for k in range(len(parts), 0, -1):
        head = "/" + "/".join(parts[:k])
        if head in d:
            v = d[head]
            for p in parts[k:]:
                v = v[p]
            return v
    raise KeyError(path)


class CheckRun(unittest.TestCase):
    def test_comes_up_and_produces_state(self):
        until = float(rospy.get_param("~until", 5.0))
        timeout = float(rospy.get_param("~timeout", 40.0))
        kind = rospy.get_param("~state_type", "car_trailer")
        psi2_below = float(rospy.get_param("~psi2_below", 0.0))
        Y_above = rospy.get_param("~Y_above", None)
        lock = threading.Lock()
        states, infos = [], []
        cls = CarTrailerState if kind == "car_trailer" else VehicleState

        def on_state(m):
            with lock:
                states.append(m)

        topic = rospy.get_param("~state_topic", "state")
        rospy.Subscriber(topic, cls, on_state, queue_size=10000)
        rospy.Subscriber("run_info", RunInfo, lambda m: infos.append(m), queue_size=10)
        deadline = time.time() + timeout
        reached = False
        while time.time() < deadline and not rospy.is_shutdown():
            with lock:
                if states and (states[-1].header.stamp - states[0].header.stamp).to_sec() >= until:
                    reached = True
                    break
            time.sleep(0.05)
        with lock:
            got = list(states)
        self.assertTrue(got, "no message on %s within %.0f s" % (rospy.resolve_name(topic),
                                                                 timeout))
        span = (got[-1].header.stamp - got[0].header.stamp).to_sec()
        self.assertTrue(reached, "state reached only %.3f s of sim time in %.0f s wall (%d msgs)"
                        % (span, timeout, len(got)))
        stamps = [m.header.stamp.to_sec() for m in got]
        self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])),
                        "state stamps do not increase")
        fields = ("Y", "psi1", "psi2", "delta") if kind == "car_trailer" else ("v", "r", "M_z")
        for m in got:
            for f in fields:
                self.assertTrue(math.isfinite(getattr(m, f)), "non-finite %s" % f)
        if kind == "car_trailer":
            self.assertFalse(any(m.jackknifed for m in got), "jackknifed")
            if psi2_below > 0:
                self.assertLess(min(abs(m.psi2) for m in got[len(got) // 2:]), psi2_below,
                                "the hitch-angle perturbation did not decay")
            if Y_above is not None:
                self.assertGreater(max(m.Y for m in got), float(Y_above),
                                   "Y did not move to the new lane")
        # the run explains itself
        t_end = time.time() + 5.0
        while not infos and time.time() < t_end:
            time.sleep(0.05)
        self.assertTrue(infos, "no run_info message (latched) received")
        info = infos[-1]
        self.assertEqual(info.scenario, rospy.get_param("~scenario", info.scenario))
        self.assertTrue(info.git_revision)
        params = yaml.safe_load(info.parameters_yaml)
        for name in str(rospy.get_param("~params_contain", "")).split():
            try:
                lookup(params, name)
            except (KeyError, TypeError):
                self.fail("run_info lacks parameter %s (has %s)" % (name, sorted(params)))
        for pair in str(rospy.get_param("~params_equal", "")).split():
            name, value = pair.split("=")
            try:
                got_v = lookup(params, name)
            except (KeyError, TypeError):
                self.fail("run_info lacks parameter %s" % name)
            self.assertAlmostEqual(float(got_v), float(value), msg=name)


if __name__ == "__main__":
    rospy.init_node("check_run")
    rostest.rosrun("launch_configs", "check_run", CheckRun, sys.argv)
