#!/usr/bin/python3
"""rostest (test/tf_chain.test): the tf tree while the plant runs.

Expected transforms are computed here from the vehicle YAML and the plant's published state
(the planar kinematics of paper 000: hitch b behind C1, C2 l_c behind the hitch along the
trailer, trailer axle l_2 behind C2, trailer yaw psi1 + psi2), not from the URDF."""

import argparse
import math
import os
import sys
import threading
import time
import unittest

import rospkg
import rospy
import rostest
import tf2_ros
import yaml
from nav_msgs.msg import Path
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool
from tf2_msgs.msg import TFMessage
from trailer_msgs.msg import CarTrailerState

LINKS = ("base_link", "front_left_wheel", "front_right_wheel", "rear_axle", "hitch_link",
         "trailer_link", "trailer_axle")
ARGS = None


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


class TfChainTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_tf_chain", anonymous=True)
        path = os.path.join(rospkg.RosPack().get_path("trailer_dynamics"), "config",
                            ARGS.vehicle + ".yaml")
        with open(path) as f:
            cls.p = {k: float(v) for k, v in yaml.safe_load(f).items()}
        cls.lock = threading.Lock()
        cls.states = {}        # stamp (ns) -> CarTrailerState
        cls.hitch_tf = {}      # stamp (ns) -> base_link -> hitch_link transform (robot_state_publisher)
        cls.joint_names = set()
        cls.paths = []
        cls.trailer_paths = []
        cls.buffer = tf2_ros.Buffer(rospy.Duration(60.0))
        cls.listener = tf2_ros.TransformListener(cls.buffer)
        rospy.Subscriber("state", CarTrailerState, cls.on_state, queue_size=1000)
        rospy.Subscriber("/tf", TFMessage, cls.on_tf, queue_size=1000)
        rospy.Subscriber("joint_states", JointState, cls.on_joints, queue_size=100)
        rospy.Subscriber("driven_path", Path, cls.on_path, queue_size=10)
        # The plant starts paused: run it once this test listens, so that it sees the run from
        # its start (uncontrolled, the rig jackknifes within a few seconds).
        state_sub = rospy.Subscriber("state", CarTrailerState, lambda m: None)
        deadline = time.time() + 30.0
        while state_sub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)
        state_sub.unregister()
        rospy.wait_for_service("trailer_plant/pause", timeout=30.0)
        rospy.ServiceProxy("trailer_plant/pause", SetBool)(False)
        rospy.Subscriber("trailer_path", Path,
                         lambda m: cls.store(cls.trailer_paths, m), queue_size=10)

    @classmethod
    def on_state(cls, msg):
        with cls.lock:
            cls.states[msg.header.stamp.to_nsec()] = msg

    @classmethod
    def on_tf(cls, msg):
        with cls.lock:
            for t in msg.transforms:
                if t.header.frame_id == "base_link" and t.child_frame_id == "hitch_link":
                    cls.hitch_tf[t.header.stamp.to_nsec()] = t

    @classmethod
    def on_joints(cls, msg):
        with cls.lock:
            cls.joint_names.update(msg.name)

    @classmethod
    def store(cls, where, msg):
        with cls.lock:
            where.append(msg)

    @classmethod
    def on_path(cls, msg):
        with cls.lock:
            cls.paths.append(msg)

    def wait_for(self, cond, timeout=20.0):
        deadline = time.time() + timeout
        while time.time() < deadline and not rospy.is_shutdown():
            with self.lock:
                if cond():
                    return True
            time.sleep(0.05)
        return False

    def common_stamps(self):
        return sorted(set(self.states) & set(self.hitch_tf))

    def test_chain_follows_the_plant(self):
        # Wait until this test has seen 1.5 s of simulation.
        self.assertTrue(self.wait_for(lambda: len(self.common_stamps()) > 20 and
                                      max(self.states) - min(self.states) > 1.5e9),
                        "no state/hitch transforms with common stamps")
        p = self.p
        b, l_c, l_2 = p["b"], p["l_c"], p["l_2"]
        with self.lock:
            self.assertEqual(self.joint_names, {"hitch_joint", "front_left_steer_joint",
                                                "front_right_steer_joint"})
        checked = 0
        for stamp in self.common_stamps()[-10:]:
            with self.lock:
                s = self.states[stamp]
                hitch = self.hitch_tf[stamp]
            t = s.header.stamp
            # robot_state_publisher: the hitch turned by psi2 at b behind C1.
            self.assertAlmostEqual(hitch.transform.translation.x, -b, places=9)
            self.assertAlmostEqual(hitch.transform.translation.y, 0.0, places=9)
            self.assertAlmostEqual(wrap(yaw_of(hitch.transform.rotation) - s.psi2), 0.0,
                                   places=6)
            for link in LINKS:
                self.assertTrue(self.buffer.can_transform("odom", link, t, rospy.Duration(5.0)),
                                "no tf odom -> %s at the state's stamp" % link)
            # The plant: odom -> base_link is (X, Y, psi1).
            car = self.buffer.lookup_transform("odom", "base_link", t).transform
            self.assertAlmostEqual(car.translation.x, s.X, places=6)
            self.assertAlmostEqual(car.translation.y, s.Y, places=6)
            self.assertAlmostEqual(wrap(yaw_of(car.rotation) - s.psi1), 0.0, places=6)
            # base_link -> trailer_link: C2 at l_c behind the hitch, along the trailer.
            tr = self.buffer.lookup_transform("base_link", "trailer_link", t).transform
            self.assertAlmostEqual(tr.translation.x, -b - l_c * math.cos(s.psi2), places=6)
            self.assertAlmostEqual(tr.translation.y, -l_c * math.sin(s.psi2), places=6)
            self.assertAlmostEqual(wrap(yaw_of(tr.rotation) - s.psi2), 0.0, places=6)
            # odom -> trailer_axle: the trailer axle T in the ground frame.
            ax = self.buffer.lookup_transform("odom", "trailer_axle", t).transform
            psi_t = s.psi1 + s.psi2
            self.assertAlmostEqual(ax.translation.x, s.X - b * math.cos(s.psi1) -
                                   (l_c + l_2) * math.cos(psi_t), places=6)
            self.assertAlmostEqual(ax.translation.y, s.Y - b * math.sin(s.psi1) -
                                   (l_c + l_2) * math.sin(psi_t), places=6)
            self.assertAlmostEqual(wrap(yaw_of(ax.rotation) - psi_t), 0.0, places=6)
            # Front wheels at e_f, steered by delta; rear axle at e_r behind C1.
            fl = self.buffer.lookup_transform("base_link", "front_left_wheel", t).transform
            self.assertAlmostEqual(fl.translation.x, p["e_f"], places=9)
            self.assertGreater(fl.translation.y, 0.0)
            self.assertAlmostEqual(wrap(yaw_of(fl.rotation) - s.delta), 0.0, places=6)
            ra = self.buffer.lookup_transform("base_link", "rear_axle", t).transform
            self.assertAlmostEqual(ra.translation.x, -p["e_r"], places=9)
            checked += 1
        self.assertEqual(checked, 10)
        # The car moves at V along its own heading: over consecutive published states
        # (10 ms apart: publish_every 10, dt 1 ms; states this test missed are skipped) the
        # displacement of C1 projected on the mean heading is V times the time step. Steps
        # where the car yaws by more than 0.01 rad are left out: uncontrolled, the rig
        # jackknifes within seconds and then spins too fast for the midpoint rule.
        with self.lock:
            seq = [self.states[k] for k in sorted(self.states)]
        along, elapsed, worst = 0.0, 0.0, (0.0, None)
        for a, c in zip(seq, seq[1:]):
            h = (c.header.stamp - a.header.stamp).to_sec()
            if abs(h - 0.01) > 1e-6 or abs(c.psi1 - a.psi1) > 0.01:
                continue
            mid = 0.5 * (a.psi1 + c.psi1)
            step = (c.X - a.X) * math.cos(mid) + (c.Y - a.Y) * math.sin(mid)
            along += step
            elapsed += h
            if abs(step / h - ARGS.speed) > worst[0]:
                worst = (abs(step / h - ARGS.speed), (a, c))
        if worst[1] is not None and worst[0] > 0.001 * abs(ARGS.speed):
            a, c = worst[1]
            sys.stderr.write("tf_chain: worst step %.3f -> %.3f s: X %.6f -> %.6f, Y %.6f -> %.6f, "
                             "psi1 %.5f -> %.5f (seq %d -> %d)\n"
                             % (a.header.stamp.to_sec(), c.header.stamp.to_sec(), a.X, c.X, a.Y,
                                c.Y, a.psi1, c.psi1, a.header.seq, c.header.seq))
        self.assertGreater(elapsed, 0.5)
        self.assertAlmostEqual(along / elapsed, ARGS.speed, delta=0.001 * abs(ARGS.speed))
        self.assertEqual(seq[-1].V, ARGS.speed)

    def test_driven_path_follows_the_state(self):
        self.assertTrue(self.wait_for(lambda: self.paths and len(self.paths[-1].poses) > 10),
                        "no driven_path")
        with self.lock:
            path = self.paths[-1]
            s = self.states.get(path.header.stamp.to_nsec())
        self.assertIsNotNone(s, "driven_path stamp is not a state stamp")
        last = path.poses[-1].pose
        spacing = rospy.get_param("viz_markers/path_spacing")
        self.assertLess(math.hypot(last.position.x - s.X, last.position.y - s.Y),
                        spacing + 1e-9)
        self.assertEqual(path.header.frame_id, "odom")
        # The trailer axle's path: T from the state and the YAML geometry.
        self.assertTrue(self.wait_for(lambda: self.trailer_paths and
                                      len(self.trailer_paths[-1].poses) > 10), "no trailer_path")
        with self.lock:
            tpath = self.trailer_paths[-1]
            s = self.states.get(tpath.header.stamp.to_nsec())
        self.assertIsNotNone(s)
        p = self.p
        psi_t = s.psi1 + s.psi2
        tx = s.X - p["b"] * math.cos(s.psi1) - (p["l_c"] + p["l_2"]) * math.cos(psi_t)
        ty = s.Y - p["b"] * math.sin(s.psi1) - (p["l_c"] + p["l_2"]) * math.sin(psi_t)
        last = tpath.poses[-1].pose
        self.assertLess(math.hypot(last.position.x - tx, last.position.y - ty), spacing + 1e-9)


def main():
    global ARGS
    ap = argparse.ArgumentParser()
    ap.add_argument("--vehicle", default="car_trailer_full")
    ap.add_argument("--speed", type=float, default=-1.0, help="the plant's V [m/s]")
    ARGS, _ = ap.parse_known_args([a for a in sys.argv[1:] if not a.startswith("__")])
    rostest.rosrun("trailer_description", "tf_chain_" + ARGS.vehicle, TfChainTest, sys.argv)


if __name__ == "__main__":
    main()
