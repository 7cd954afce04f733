#!/usr/bin/python3
"""rostest: stale commands and a dropped link.

1. Armed, a constant steering command; when the commands stop, the driver sends neutral
   steering within command_timeout (0.1 s) (+ one measurement period and the link latency).
2. Armed again and steering; the emulator drops the link (both ways): the rig's own watchdog
   returns the servo target to neutral within 100 ms of the last command it received, and the
   driver disarms and reports ERROR on the rig link diagnostics. The link comes back: still
   disarmed, neutral."""
import os
import sys
import threading
import time
import unittest

import dynamic_reconfigure.client
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rig_test_common import (DRIVER, EMULATOR, Monitor, call_setbool, call_trigger,  # noqa: E402
                             load_note)
from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from trailer_msgs.msg import SteeringCommand  # noqa: E402


class Steerer(object):
    """Publishes a constant steering angle at 200 Hz while on."""

    def __init__(self):
        self.pub = rospy.Publisher("/steering_cmd", SteeringCommand, queue_size=10,
                                   tcp_nodelay=True)
        self.value = None
        self.last = 0.0
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        r = rospy.Rate(200)
        while not rospy.is_shutdown():
            v = self.value
            if v is not None:
                c = SteeringCommand()
                c.header.stamp = rospy.Time.now()
                c.steering_angle = v
                self.pub.publish(c)
                self.last = time.time()
            r.sleep()


class RigLinkDrop(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rig_link_drop_test")
        cls.m = Monitor()
        cls.steer = Steerer()
        cls.m.wait(lambda m: m.states > 50 and m.target is not None and m.diag is not None, 30.0,
                   "states, servo target and diagnostics")

    def test_1_stale_command_gives_neutral(self):
        self.assertTrue(call_trigger(DRIVER + "/arm").success)
        self.steer.value = 0.1
        self.m.wait(lambda m: abs(m.target - 0.1) < 0.002, 2.0, "servo target 0.1 rad")
        self.steer.value = None
        time.sleep(0.05)
        t_last = self.steer.last
        self.m.wait(lambda m: m.target == 0.0, 1.0, "neutral target after the commands stopped")
        with self.m.lock:
            t_neutral = min(t for (t, v) in self.m.target_hist if t > t_last and v == 0.0)
        # command_timeout 0.1 s + measurement period 4 ms + loop and scheduling slack.
        self.assertLess(t_neutral - t_last, 0.15, load_note())
        self.assertGreater(t_neutral - t_last, 0.08, load_note())  # and not before the timeout
        self.assertEqual(self.m.diag_value("armed"), "True")  # stale is not a disarm

    def test_2_link_drop(self):
        self.assertTrue(call_trigger(DRIVER + "/arm").success)
        self.steer.value = 0.1
        self.m.wait(lambda m: abs(m.target - 0.1) < 0.002, 2.0, "servo target 0.1 rad")
        t_drop = time.time()
        call_setbool(EMULATOR + "/link_drop", True)
        self.m.wait(lambda m: m.target == 0.0, 1.0, "neutral target after the link drop")
        with self.m.lock:
            t_neutral = min(t for (t, v) in self.m.target_hist if t > t_drop and v == 0.0)
        # The emulator's watchdog: 100 ms after the last command it got (which is before t_drop).
        self.assertLess(t_neutral - t_drop, 0.1 + 0.03, load_note())
        self.m.wait(lambda m: m.diag is not None and m.diag.level == DiagnosticStatus.ERROR and
                    m.diag_value("link up") == "False", 3.0, "rig link ERROR")
        self.assertEqual(self.m.diag_value("armed"), "False")
        call_setbool(EMULATOR + "/link_drop", False)
        self.m.wait(lambda m: m.diag_value("link up") == "True", 3.0, "link back")
        time.sleep(0.5)
        with self.m.lock:
            self.assertEqual(self.m.target, 0.0)
            self.assertEqual(self.m.raw.servo_pulse, 15000)
        self.assertEqual(self.m.diag_value("armed"), "False")
        self.steer.value = None

    def test_3_reconfigured_limit_applies(self):
        self.assertTrue(call_trigger(DRIVER + "/arm").success)
        self.steer.value = 0.3
        self.m.wait(lambda m: abs(m.target - 0.3) < 0.002, 2.0, "servo target 0.3 rad")
        client = dynamic_reconfigure.client.Client(DRIVER, timeout=10.0)
        client.update_configuration({"max_steering": 0.05})
        self.m.wait(lambda m: abs(m.target - 0.05) < 0.002, 2.0, "servo target clamped to 0.05")
        client.update_configuration({"max_steering": 0.4})
        self.steer.value = None


if __name__ == "__main__":
    rostest.rosrun("rig_driver", "rig_link_drop", RigLinkDrop)
