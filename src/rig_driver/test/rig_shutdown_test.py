#!/usr/bin/python3
"""rostest: on shutdown (SIGINT) the driver sends neutral steering and disarm to the rig.
The test starts the driver itself, arms it, steers 0.1 rad, interrupts it, and checks that the
rig saw a disarmed, neutral command (the emulator's ~armed goes False, which its own command
watchdog never does) and that the driver exited cleanly."""
import os
import signal
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rig_test_common import Monitor, call_trigger  # noqa: E402
from std_msgs.msg import Bool  # noqa: E402
from trailer_msgs.msg import SteeringCommand  # noqa: E402

NAME = "/rig_driver_sd"


class RigShutdown(unittest.TestCase):
    def test_shutdown_sends_neutral_and_disarm(self):
        rospy.init_node("rig_shutdown_test")
        m = Monitor()
        armed = {"v": None, "t_false": None}

        def on_armed(msg):
            armed["v"] = msg.data
            if not msg.data and armed["t_false"] is None and armed.get("seen_true"):
                armed["t_false"] = time.time()
            if msg.data:
                armed["seen_true"] = True

        rospy.Subscriber("/rig_emulator/armed", Bool, on_armed, queue_size=100)
        pkg = subprocess.check_output(["rospack", "find", "rig_driver"]).decode().strip()
        with open(os.path.join(pkg, "config", "rig_calibration.yaml")) as f:
            for k, v in yaml.safe_load(f).items():
                rospy.set_param(NAME + "/" + k, v)
        # OS-chosen ports on both sides: the driver reads the rig's from its port file.
        rospy.set_param(NAME + "/rig_port", 0)
        rospy.set_param(NAME + "/rig_port_file", rospy.get_param("~port_file"))
        rospy.set_param(NAME + "/key_file", rospy.get_param("~port_file") + ".key")
        rospy.set_param(NAME + "/local_port", 0)
        drv = subprocess.Popen(["rosrun", "rig_driver", "rig_driver", "__name:=rig_driver_sd"])
        try:
            m.wait(lambda m: m.states > 20, 30.0, "states from the driver")
            self.assertTrue(call_trigger(NAME + "/arm").success)
            pub = rospy.Publisher("/steering_cmd", SteeringCommand, queue_size=10)
            stop = threading.Event()

            def steer():
                while not stop.is_set():
                    c = SteeringCommand()
                    c.steering_angle = 0.1
                    pub.publish(c)
                    time.sleep(0.005)

            threading.Thread(target=steer, daemon=True).start()
            m.wait(lambda m: m.target is not None and abs(m.target - 0.1) < 0.002, 5.0,
                   "servo target 0.1 rad")
            self.assertTrue(armed["v"])
            t_int = time.time()
            drv.send_signal(signal.SIGINT)
            rc = drv.wait(timeout=15.0)
            stop.set()
            self.assertEqual(rc, 0)
            m.wait(lambda m: armed["t_false"] is not None, 2.0, "the rig disarmed")
            with m.lock:
                t_neutral = min(t for (t, v) in m.target_hist if t > t_int and v == 0.0)
            self.assertLessEqual(t_neutral, armed["t_false"] + 0.02)
            self.assertEqual(m.target, 0.0)
        finally:
            if drv.poll() is None:
                drv.kill()


if __name__ == "__main__":
    rostest.rosrun("rig_driver", "rig_shutdown", RigShutdown)
