#!/usr/bin/python3
"""rostest (test/joint_sliders.test) of scripts/joint_sliders.py.

With a display (an Xvfb this test starts) the GUI of joint_state_publisher_gui comes up (it
crashes at start without the wrapper's fix on Debian 12) and publishes the three joints at
their zeros; the window is drawn (the screenshot is not blank). Without DISPLAY the script
publishes the same joint states without sliders."""

import os
import subprocess
import sys
import tempfile
import time
import unittest

import numpy
import rospy
import rostest
from PIL import Image
from sensor_msgs.msg import JointState

from trailer_description.screenshot import VirtualDisplay, stop

JOINTS = {"hitch_joint", "front_left_steer_joint", "front_right_steer_joint"}


class JointSlidersTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_joint_sliders", anonymous=True)

    def run_sliders(self, name, env, topic):
        """Starts joint_sliders.py as node `name` publishing on `topic`; returns the first
        JointState and the process (still running)."""
        proc = subprocess.Popen(["rosrun", "trailer_description", "joint_sliders.py",
                                 "__name:=" + name, "joint_states:=" + topic], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                universal_newlines=True)
        try:
            msg = rospy.wait_for_message(topic, JointState, timeout=30.0)
        except rospy.ROSException:
            stop([proc])
            self.fail("%s published no joint states: %s" % (name, proc.stdout.read()))
        self.assertIsNone(proc.poll(), "%s exited" % name)
        return msg, proc

    def test_gui_on_a_display(self):
        with tempfile.TemporaryDirectory() as tmp, VirtualDisplay(800, 600, tmp) as x:
            msg, proc = self.run_sliders("sliders_gui", x.env(), "gui_joint_states")
            try:
                values = dict(zip(msg.name, msg.position))
                self.assertEqual(set(values), JOINTS)
                # Slider resolution: RANGE = 10000 steps over the joint's limits.
                self.assertAlmostEqual(values["hitch_joint"], 0.4, delta=1e-3)
                self.assertAlmostEqual(values["front_left_steer_joint"], -0.2, delta=1e-3)
                self.assertAlmostEqual(values["front_right_steer_joint"], 0.0, delta=1e-3)
                time.sleep(1.0)
                shot = os.path.join(tmp, "gui.png")
                x.grab(shot)
                img = numpy.asarray(Image.open(shot).convert("L"))
                self.assertGreater(img.std(), 10.0, "the slider window is not drawn")
                self.assertIsNone(proc.poll(), "the GUI exited")
            finally:
                stop([proc])

    def test_without_display_falls_back(self):
        env = dict(os.environ)
        env.pop("DISPLAY", None)
        msg, proc = self.run_sliders("sliders_plain", env, "plain_joint_states")
        try:
            values = dict(zip(msg.name, msg.position))
            self.assertEqual(set(values), JOINTS)
            self.assertEqual(values["hitch_joint"], -0.3)
            self.assertEqual(values["front_left_steer_joint"], 0.0)
        finally:
            stop([proc])


if __name__ == "__main__":
    rostest.rosrun("trailer_description", "joint_sliders", JointSlidersTest, sys.argv)
