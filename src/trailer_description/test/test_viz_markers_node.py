#!/usr/bin/python3
"""rostest of scripts/viz_markers.py (started by test/viz_markers.test with Y_ref 0.5,
lane_width 2, path_spacing 0.09, max_path_points 50, publish_period 0)."""

import math
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest
from nav_msgs.msg import Path
from trailer_msgs.msg import CarTrailerState
from visualization_msgs.msg import MarkerArray


class VizMarkersTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_viz_markers", anonymous=True)
        cls.lock = threading.Lock()
        cls.paths, cls.arrays = [], []
        rospy.Subscriber("driven_path", Path, lambda m: cls.store(cls.paths, m))
        rospy.Subscriber("viz_markers", MarkerArray, lambda m: cls.store(cls.arrays, m))
        cls.pub = rospy.Publisher("state", CarTrailerState, queue_size=100)
        deadline = time.time() + 20.0
        while cls.pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)

    @classmethod
    def store(cls, where, msg):
        with cls.lock:
            where.append(msg)

    def send(self, t, X=0.0, Y=0.0, psi1=0.0, psi2=0.0, jackknifed=False):
        s = CarTrailerState()
        s.header.stamp = rospy.Time.from_sec(t)
        s.header.frame_id = "odom"
        s.X, s.Y, s.psi1, s.psi2, s.V = X, Y, psi1, psi2, -1.0
        s.jackknifed = jackknifed
        self.pub.publish(s)

    def wait_for(self, cond, timeout=10.0):
        deadline = time.time() + timeout
        while time.time() < deadline:
            with self.lock:
                if cond():
                    return True
            time.sleep(0.02)
        return False

    def test_contract(self):
        self.assertGreater(self.pub.get_num_connections(), 0, "viz_markers did not subscribe")
        # Reversing along Y = 0.3 at 1 m/s, a state every 50 ms for 1 s (t starts at 1 s).
        for i in range(21):
            self.send(1.0 + 0.05 * i, X=-0.05 * i, Y=0.3, psi1=0.0, psi2=0.01 * i)
            time.sleep(0.01)
        self.assertTrue(self.wait_for(lambda: self.paths and len(self.paths[-1].poses) == 11),
                        "path: %s points" % (len(self.paths[-1].poses) if self.paths else None))
        path = self.paths[-1]
        self.assertEqual(path.header.frame_id, "odom")
        self.assertAlmostEqual(path.poses[-1].pose.position.x, -1.0, places=9)
        self.assertAlmostEqual(path.poses[-1].pose.position.y, 0.3, places=9)
        self.assertAlmostEqual(path.poses[0].pose.position.x, 0.0, places=9)

        # The node publishes with queue_size 1 (rviz wants the newest): under load, arrays of
        # intermediate states may be replaced before they are sent, so wait for the last state's.
        last_text = "hitch %+.1f deg" % math.degrees(0.2)
        self.assertTrue(self.wait_for(lambda: self.arrays and any(
            m.ns == "hitch_angle" and m.text == last_text for m in self.arrays[-1].markers)),
            "no marker array of the last state (%d arrays)" % len(self.arrays))
        markers = {(m.ns, m.id): m for m in self.arrays[-1].markers}
        self.assertEqual(set(markers), {("lane", 0), ("lane", 1), ("lane", 2),
                                        ("hitch_angle", 0)})
        for i, y in ((0, 1.5), (1, 0.5), (2, -0.5)):  # Y_ref +- lane_width / 2
            m = markers[("lane", i)]
            self.assertEqual(m.header.frame_id, "odom")
            self.assertEqual([p.y for p in m.points], [y, y])
            x0, x1 = m.points[0].x, m.points[1].x
            self.assertAlmostEqual(x1 - x0, 40.0)
            self.assertTrue(x0 + 10.0 <= -1.0 <= x1 - 10.0, (x0, x1))
        text = markers[("hitch_angle", 0)]
        self.assertEqual(text.header.frame_id, "base_link")
        self.assertEqual(text.text, "hitch %+.1f deg" % math.degrees(0.2))
        self.assertAlmostEqual(text.pose.position.z, 1.5)
        self.assertAlmostEqual(text.pose.position.y, -0.75)

        # Non-finite states are dropped; the node lives on.
        n_arrays = len(self.arrays)
        for field in ("X", "Y", "psi2"):
            s = CarTrailerState()
            s.header.stamp = rospy.Time.from_sec(3.0)
            setattr(s, field, float("nan"))
            self.pub.publish(s)
        s = CarTrailerState()
        s.header.stamp = rospy.Time.from_sec(3.0)
        s.X = float("inf")
        self.pub.publish(s)
        time.sleep(1.0)
        self.assertEqual(len(self.arrays), n_arrays, "a non-finite state was published")

        # Jackknifed: the text says so, in red.
        self.send(3.0, X=-2.0, Y=0.3, psi2=1.3, jackknifed=True)
        self.assertTrue(self.wait_for(lambda: len(self.arrays) > n_arrays))
        text = [m for m in self.arrays[-1].markers if m.ns == "hitch_angle"][0]
        self.assertIn("JACKKNIFED", text.text)
        self.assertGreater(text.color.r, 0.9)
        self.assertLess(text.color.g, 0.5)

        # A stamp going back (plant reset) starts a new path.
        self.send(0.5, X=5.0, Y=-1.0)
        self.assertTrue(self.wait_for(lambda: len(self.paths[-1].poses) == 1))
        self.assertAlmostEqual(self.paths[-1].poses[0].pose.position.x, 5.0)

        # The path is bounded by max_path_points (50), the newest kept.
        for i in range(1, 80):
            self.send(0.5 + 0.01 * i, X=5.0 + 0.2 * i, Y=-1.0)
            time.sleep(0.005)
        self.assertTrue(self.wait_for(
            lambda: abs(self.paths[-1].poses[-1].pose.position.x - (5.0 + 0.2 * 79)) < 1e-9))
        self.assertEqual(len(self.paths[-1].poses), 50)

    def test_lane_change_reference_from_the_controller(self):
        # As the controller does: at its first state (t = 10 s, X = 3, V = -0.5) it latches the
        # lane change Y0 0.5, width 2, start 1 s, duration 4 s on lc/reference_path.
        from geometry_msgs.msg import PoseStamped

        def y_ref(t):
            u = min(max((t - 1.0) / 4.0, 0.0), 1.0)
            return 0.5 + 2.0 * (10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5)

        ref = Path()
        ref.header.stamp = rospy.Time.from_sec(10.0)
        ref.header.frame_id = "odom"
        for i in range(201):
            t = 1.0 + 4.0 * i / 200
            ps = PoseStamped()
            ps.header.stamp = rospy.Time.from_sec(10.0 + t)
            ps.pose.position.x, ps.pose.position.y = 3.0 - 0.5 * t, y_ref(t)
            ref.poses.append(ps)
        ref_pub = rospy.Publisher("lc/reference_path", Path, queue_size=1, latch=True)
        ref_pub.publish(ref)
        arrays = []
        sub = rospy.Subscriber("lc/viz_markers", MarkerArray, lambda m: arrays.append(m))
        pub = rospy.Publisher("lc/state", CarTrailerState, queue_size=10)
        deadline = time.time() + 20.0
        while (pub.get_num_connections() == 0 or sub.get_num_connections() == 0 or
               ref_pub.get_num_connections() == 0) and time.time() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)  # the latched reference arrives
        s = CarTrailerState()
        s.header.stamp = rospy.Time.from_sec(10.0)
        s.X, s.V = 3.0, -0.5
        pub.publish(s)
        self.assertTrue(self.wait_for(lambda: len(arrays) > 0))
        lane = {m.id: m for m in arrays[-1].markers if m.ns == "lane"}
        self.assertEqual(set(lane), {0, 1, 2})
        centre = lane[1].points
        self.assertGreater(len(centre), 100)  # the poses inside the drawn span
        # Piecewise linear through the poses: within h^2/8 max|Y''| of the quintic (h = 0.01 m
        # of X = 0.02 s, max|Y''| = 10/sqrt(3) width/duration^2).
        bound = 0.02 ** 2 / 8 * 10 / math.sqrt(3) * 2.0 / 4.0 ** 2
        for pt in centre:
            t = (pt.x - 3.0) / -0.5  # when the car passes X reversing at 0.5 m/s
            self.assertLessEqual(abs(pt.y - y_ref(t)), bound + 1e-12)
        for a, c, b in zip(lane[0].points, centre, lane[2].points):
            self.assertAlmostEqual(a.y - c.y, 0.5, places=9)  # lane_width / 2
            self.assertAlmostEqual(c.y - b.y, 0.5, places=9)
        ys = [pt.y for pt in centre]
        self.assertAlmostEqual(min(ys), 0.5, places=9)  # both lanes are in the drawn span
        self.assertAlmostEqual(max(ys), 2.5, places=9)
        sub.unregister()

    def test_reconfigure(self):
        import dynamic_reconfigure.client
        # Its own node (rc namespace in the launch file) so the other tests are not disturbed.
        arrays, paths = [], []
        subs = [rospy.Subscriber("rc/viz_markers", MarkerArray, lambda m: arrays.append(m)),
                rospy.Subscriber("rc/driven_path", Path, lambda m: paths.append(m))]
        pub = rospy.Publisher("rc/state", CarTrailerState, queue_size=10)
        client = dynamic_reconfigure.client.Client("rc/viz_markers", timeout=20.0)
        # Seeded with the loaded values (launch file: Y_ref 0.5, lane_width 2, spacing 0).
        cfg = client.get_configuration(timeout=10.0)
        self.assertEqual(cfg["Y_ref"], 0.5)
        self.assertEqual(cfg["lane_width"], 2.0)
        self.assertEqual(cfg["path_spacing"], 0.0)
        deadline = time.time() + 20.0
        while pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)

        def send(t, x):
            s = CarTrailerState()
            s.header.stamp = rospy.Time.from_sec(t)
            s.X, s.V = x, -1.0
            pub.publish(s)

        for i in range(5):
            send(1.0 + 0.1 * i, -0.1 * i)
            time.sleep(0.02)
        self.assertTrue(self.wait_for(lambda: paths and len(paths[-1].poses) == 5))
        out = client.update_configuration({"Y_ref": -1.0, "lane_width": 4.0})
        self.assertEqual(out["lane_width"], 4.0)
        send(2.0, -1.0)
        self.assertTrue(self.wait_for(lambda: arrays and [p.y for p in [
            m for m in arrays[-1].markers if m.ns == "lane" and m.id == 0][0].points][:1] == [1.0]))
        lane = {m.id: m for m in arrays[-1].markers if m.ns == "lane"}
        self.assertEqual(lane[1].points[0].y, -1.0)
        self.assertEqual(lane[2].points[0].y, -3.0)
        # A non-finite width is refused; the old one stays.
        out = client.update_configuration({"lane_width": float("nan")})
        self.assertEqual(out["lane_width"], 4.0)
        # clear_path clears at the next state and resets itself.
        out = client.update_configuration({"clear_path": True})
        self.assertFalse(out["clear_path"])
        send(2.1, -1.1)
        self.assertTrue(self.wait_for(lambda: len(paths[-1].poses) == 1))
        self.assertAlmostEqual(paths[-1].poses[0].pose.position.x, -1.1)
        for sub in subs:
            sub.unregister()

    def test_bad_parameter_exits_2_naming_it(self):
        cases = (("_lane_width:=-1.0", "~lane_width"), ("_Y_ref:=.nan", "~Y_ref"),
                 ("_max_path_points:=1", "~max_path_points"), ("_text_height:=big", "~text_height"))
        for i, (arg, key) in enumerate(cases):
            # A fresh node name each time: private parameters stay on the server.
            p = subprocess.run(["rosrun", "trailer_description", "viz_markers.py", arg,
                                "__name:=viz_markers_bad%d" % i], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, universal_newlines=True, timeout=30)
            self.assertEqual(p.returncode, 2, p.stdout)
            self.assertIn(key, p.stdout)


if __name__ == "__main__":
    rostest.rosrun("trailer_description", "viz_markers_contract", VizMarkersTest, sys.argv)
