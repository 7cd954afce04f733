#!/usr/bin/python3
"""rostest: rig driver + emulator (+ steering controller) on loopback at V = -0.3 m/s,
P_psi2 = 10, gains from the middle of the stable region (config/rig_gains.yaml).

Checks, in order: nothing reaches the rig before arming; garbage and even well-formed packets
from other ports change nothing (driver and emulator); arming; the perturbed reversing motion
converges; a NaN command is rejected; the e-stop latches (arm refused until reset_estop, and
reset_estop alone does not re-arm). With ~loss > 0 (rig_loss.test) only the convergence part
runs, and the loss must show in the diagnostics."""
import math
import os
import random
import socket
import struct
import sys
import time
import unittest
import zlib

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rig_test_common import (DRIVER, EMULATOR, Monitor, call_trigger, finite,  # noqa: E402
                             set_emulator_state, wait_param, window_max)
from trailer_msgs.msg import SteeringCommand  # noqa: E402


def measurement_packet(seq, psi2_raw):
    b = struct.pack("<IHHIQiHHiHHIQ", 0x4D475254, 1, 0, seq, seq * 4000, 0, 0, psi2_raw,
                    300000, 15000, 0, 0, 0)
    return b + struct.pack("<I", zlib.crc32(b) & 0xFFFFFFFF)


def command_packet(seq, pulse):
    b = struct.pack("<IHHIQHH", 0x43475254, 1, 1, seq, 1, pulse, 0)
    return b + struct.pack("<I", zlib.crc32(b) & 0xFFFFFFFF)


class RigClosedLoop(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rig_closed_loop_test")
        cls.m = Monitor()
        cls.loss = rospy.get_param("~loss", 0.0)
        cls.driver_port = wait_param(DRIVER + "/bound_port")  # OS-chosen ports
        cls.rig_port = wait_param(EMULATOR + "/rig_port")
        cls.nan_pub = rospy.Publisher("/steering_cmd", SteeringCommand, queue_size=10)
        cls.m.wait(lambda m: m.states > 50 and m.truth is not None and m.diag is not None, 30.0,
                   "states, truth and diagnostics")

    def test_1_nothing_before_arming(self):
        # The steering source is already publishing, and with the trailer off straight it asks
        # for a large steering angle; the rig must still steer neutral.
        set_emulator_state(psi2=0.05)
        time.sleep(1.0)
        with self.m.lock:
            self.assertGreater(abs(self.m.state.psi2), 0.04)
            self.assertEqual(self.m.raw.servo_pulse, 15000)
            self.assertEqual(self.m.raw.status & 4, 0)  # not armed at the rig
            self.assertEqual(self.m.truth.delta, 0.0)
        self.assertEqual(self.m.diag_value("armed"), "False")
        set_emulator_state()

    def test_2_garbage_from_other_ports_changes_nothing(self):
        if self.loss > 0:
            self.skipTest("checked in rig_closed_loop.test (no loss)")
        foreign_before = int(self.m.diag_value("foreign datagrams"))
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        rnd = random.Random(5)
        sent = 50
        for i in range(200):
            n = rnd.choice([0, 1, 28, 51, 52, 53, 200])
            sent += 1 if n > 0 else 0  # an empty datagram is not seen as one
            s.sendto(bytes(rnd.getrandbits(8) for _ in range(n)), ("127.0.0.1", self.driver_port))
            time.sleep(0.002)  # paced: a burst could overflow the socket buffer on a busy machine
        # Well-formed packets with valid CRC and a huge sequence number: psi2 would read ~90 deg.
        for i in range(50):
            s.sendto(measurement_packet(10 ** 9 + i, 4096), ("127.0.0.1", self.driver_port))
            s.sendto(command_packet(10 ** 9 + i, 19000), ("127.0.0.1", self.rig_port))
            time.sleep(0.002)
        s.close()
        t0 = time.time()
        time.sleep(1.5)
        with self.m.lock:
            self.assertLess(abs(self.m.state.psi2), 0.05)
            self.assertEqual(self.m.truth.delta, 0.0)  # the emulator ignored the commands
            psi2_max = window_max(self.m.truth_hist, t0, time.time(), lambda x: abs(x.psi2))
            raw_psi2 = [r.psi2_raw for (t, r) in self.m.raw_hist if t >= t0]
        self.assertLess(psi2_max, 1e-9)
        self.assertNotIn(4096, raw_psi2)
        self.m.wait(lambda m: int(m.diag_value("foreign datagrams") or 0) >= foreign_before + sent,
                    5.0, "foreign datagrams counted")

    def test_3_arm_and_converge(self):
        r = call_trigger(DRIVER + "/arm")
        self.assertTrue(r.success, r.message)
        set_emulator_state(Y=0.02, psi2=0.1)
        t0 = time.time()
        # Converges: |psi2| < 0.01 rad and |Y| < 5 mm, and stays there for 3 s.
        self.m.wait(lambda m: m.truth is not None and abs(m.truth.psi2) < 0.01 and
                    abs(m.truth.Y) < 0.005 and time.time() - t0 > 2.0, 20.0, "convergence")
        t1 = time.time()
        time.sleep(3.0)
        with self.m.lock:
            psi2_max = window_max(self.m.truth_hist, t1, time.time(), lambda x: abs(x.psi2))
            y_max = window_max(self.m.truth_hist, t1, time.time(), lambda x: abs(x.Y))
            peak = window_max(self.m.truth_hist, t0, time.time(), lambda x: abs(x.psi2))
            jk = self.m.state.jackknifed
        self.assertLess(psi2_max, 0.015)
        self.assertLess(y_max, 0.008)
        self.assertGreater(peak, 0.05)  # the perturbation really happened
        self.assertFalse(jk)
        if self.loss > 0:
            self.m.wait(lambda m: float(m.diag_value("loss (total)") or 0) > 0.02, 5.0,
                        "loss visible in the diagnostics")
            # Corrupted packets fail the MAC (protocol v2) where v1 counted CRC errors.
            for key in ("bad MAC", "duplicates", "out of order"):
                self.assertGreater(int(self.m.diag_value(key)), 0, key)

    def test_4_nan_command_rejected(self):
        if self.loss > 0:
            self.skipTest("checked in rig_closed_loop.test (no loss)")
        before = int(self.m.diag_value("rejected commands (non-finite)"))
        t0 = time.time()
        for v in (float("nan"), float("inf"), -float("inf")) * 5:
            c = SteeringCommand()
            c.header.stamp = rospy.Time.now()
            c.steering_angle = v
            self.nan_pub.publish(c)
            time.sleep(0.01)
        self.m.wait(lambda m: int(m.diag_value("rejected commands (non-finite)")) >= before + 15,
                    5.0, "15 rejected commands in the diagnostics")
        with self.m.lock:
            pulses = [r.servo_pulse for (t, r) in self.m.raw_hist if t >= t0]
            d = [m.delta for (t, m) in self.m.truth_hist if t >= t0]
        self.assertTrue(all(10000 <= p <= 20000 for p in pulses))
        self.assertTrue(all(finite(x) and abs(x) < 0.1 for x in d))
        self.assertEqual(self.m.diag_value("armed"), "True")

    def test_5_estop_latches(self):
        if self.loss > 0:
            self.skipTest("checked in rig_closed_loop.test (no loss)")
        r = call_trigger(DRIVER + "/estop")
        self.assertTrue(r.success)
        t0 = time.time()
        self.m.wait(lambda m: m.target == 0.0 and m.raw is not None and m.raw.status & 1, 0.5,
                    "neutral target and the e-stop bit at the rig")
        self.assertLess(time.time() - t0, 0.2)
        r = call_trigger(DRIVER + "/arm")
        self.assertFalse(r.success)
        self.assertIn("e-stop", r.message)
        time.sleep(0.3)
        with self.m.lock:
            self.assertEqual(self.m.raw.servo_pulse, 15000)
        r = call_trigger(DRIVER + "/reset_estop")
        self.assertTrue(r.success)
        time.sleep(0.5)
        with self.m.lock:
            self.assertEqual(self.m.raw.servo_pulse, 15000)  # still disarmed
            self.assertEqual(self.m.raw.status & 4, 0)
        self.assertEqual(self.m.diag_value("armed"), "False")
        set_emulator_state()  # straight again before re-arming
        r = call_trigger(DRIVER + "/arm")
        self.assertTrue(r.success, r.message)


if __name__ == "__main__":
    rostest.rosrun("rig_driver", "rig_closed_loop", RigClosedLoop)
