#!/usr/bin/python3
"""Unit tests of the ROS-free part of scripts/viz_markers.py (nosetests, no master)."""

import math
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "scripts"))
import viz_markers as vm  # noqa: E402


class State:
    def __init__(self, **kw):
        for f in vm.STATE_FIELDS:
            setattr(self, f, 0.0)
        for k, v in kw.items():
            setattr(self, k, v)


class ParamsTest(unittest.TestCase):

    def test_defaults(self):
        p = vm.validate_params({})
        self.assertEqual(p["Y_ref"], 0.0)
        self.assertEqual(p["lane_width"], 3.5)
        self.assertEqual(p["max_path_points"], 20000)
        self.assertIsInstance(p["max_path_points"], int)
        self.assertEqual(p["frame_id"], "odom")
        self.assertEqual(p["text_frame"], "base_link")

    def test_bad_values_name_the_key(self):
        bad = [("lane_width", -1.0), ("lane_width", 0.0), ("lane_length", float("nan")),
               ("Y_ref", float("inf")), ("path_spacing", -0.1), ("max_path_points", 1),
               ("max_path_points", 2.5), ("text_height", "big"), ("publish_period", True),
               ("frame_id", ""), ("text_frame", 3), ("text_y", float("nan"))]
        for key, value in bad:
            with self.assertRaises(vm.ParamError, msg="%s=%r" % (key, value)) as ctx:
                vm.validate_params({key: value})
            self.assertIn("~" + key, str(ctx.exception))

    def test_good_values(self):
        p = vm.validate_params({"Y_ref": -1, "lane_width": 0.3, "max_path_points": 100.0})
        self.assertEqual(p["Y_ref"], -1.0)
        self.assertEqual(p["max_path_points"], 100)


PKG = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class TrailerGeometryTest(unittest.TestCase):

    def test_from_the_committed_urdf(self):
        # Paper 000, Table 1 and Table 2: (b, l_c, l_2).
        for urdf, expected in (("car_trailer_full.urdf", (1.8, 0.7, 1.3)),
                               ("rig_1to10.urdf", (0.19, 0.2, 0.02))):
            with open(os.path.join(PKG, "urdf", urdf)) as f:
                self.assertEqual(vm.urdf_trailer_geometry(f.read()), expected)

    def test_errors_name_the_joint(self):
        with open(os.path.join(PKG, "urdf", "rig_1to10.urdf")) as f:
            xml = f.read()
        for joint in ("hitch_joint", "trailer_joint", "trailer_axle_joint"):
            with self.assertRaises(vm.ParamError) as ctx:
                vm.urdf_trailer_geometry(xml.replace('"%s"' % joint, '"other"'))
            self.assertIn(joint, str(ctx.exception))
        with self.assertRaises(vm.ParamError) as ctx:
            vm.urdf_trailer_geometry(xml.replace('xyz="-0.19 0.0 0.0"', 'xyz="0.19 0.0 0.0"'))
        self.assertIn("hitch_joint", str(ctx.exception))
        with self.assertRaises(vm.ParamError):
            vm.urdf_trailer_geometry("<robot><joint")


class ReconfigureTest(unittest.TestCase):

    def test_applies_only_the_reconfigurable_keys(self):
        p = vm.validate_params({"lane_width": 2.0})
        new = vm.apply_reconfigure(p, {"lane_width": 4.0, "Y_ref": -1.0, "text_height": 0.2,
                                       "path_spacing": 0.5, "clear_path": True, "groups": {}})
        self.assertEqual((new["lane_width"], new["Y_ref"], new["text_height"],
                          new["path_spacing"]), (4.0, -1.0, 0.2, 0.5))
        self.assertEqual(new["lane_length"], p["lane_length"])
        self.assertNotIn("clear_path", new)

    def test_rejects_bad_values_and_keeps_the_old(self):
        p = vm.validate_params({})
        for key, bad in (("lane_width", float("nan")), ("lane_width", 0.0),
                         ("text_height", float("inf")), ("path_spacing", -1.0)):
            with self.assertRaises(vm.ParamError):
                vm.apply_reconfigure(p, {key: bad})
        self.assertEqual(p, vm.validate_params({}))


class StateTest(unittest.TestCase):

    def test_finite(self):
        self.assertTrue(vm.state_is_finite(State(X=1.0, psi2=0.1)))
        for f in vm.STATE_FIELDS:
            for bad in (float("nan"), float("inf"), -float("inf")):
                self.assertFalse(vm.state_is_finite(State(**{f: bad})), f)


class PathTest(unittest.TestCase):

    def test_decimation_by_distance(self):
        acc = vm.PathAccumulator(spacing=0.095, max_points=1000)
        # Reversing at 1 m/s sampled every 10 ms: a point every 0.1 m (every 10th sample).
        added = [acc.add(0.01 * i, -0.01 * i, 0.0, 0.0) for i in range(101)]
        self.assertTrue(added[0])
        self.assertEqual(len(acc.points), 11)
        xs = [p[1] for p in acc.points]
        for a, b in zip(xs, xs[1:]):
            self.assertAlmostEqual(abs(b - a), 0.1, places=9)

    def test_bounded_keeps_the_newest(self):
        acc = vm.PathAccumulator(spacing=0.0, max_points=5)
        for i in range(12):
            acc.add(float(i), float(i), 0.0, 0.0)
        self.assertEqual([p[1] for p in acc.points], [7.0, 8.0, 9.0, 10.0, 11.0])

    def test_time_going_back_clears(self):
        acc = vm.PathAccumulator(spacing=0.0, max_points=100)
        for i in range(5):
            acc.add(float(i), float(i), 0.0, 0.0)
        self.assertTrue(acc.add(0.5, 0.0, 0.0, 0.0))
        self.assertEqual(len(acc.points), 1)


class LaneAndTextTest(unittest.TestCase):

    def test_lane_span_contains_the_car_with_margin(self):
        for x in (-1234.5, -3.0, 0.0, 12.49, 12.51, 1e4):
            x0, x1 = vm.lane_span(x, 100.0)
            self.assertAlmostEqual(x1 - x0, 100.0)
            self.assertGreaterEqual(x - x0, 25.0 - 1e-9)
            self.assertGreaterEqual(x1 - x, 25.0 - 1e-9)

    def test_lane_span_changes_only_in_quarter_steps(self):
        spans = {vm.lane_span(0.01 * i, 100.0) for i in range(1000)}  # 0 .. 10 m
        self.assertEqual(len(spans), 1)

    def test_hitch_text(self):
        self.assertEqual(vm.hitch_text(math.radians(12.34), False), "hitch +12.3 deg")
        self.assertEqual(vm.hitch_text(-math.radians(70.0), True), "hitch -70.0 deg  JACKKNIFED")


def min_jerk(y0, width, start, duration, t):
    """The minimum-jerk lane change of paper-000 scenarios, written out as the expectation."""
    s = min(max((t - start) / duration, 0.0), 1.0)
    return y0 + width * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5)


def path_of(poses):
    """nav_msgs/Path of [(t, X, Y)] (message classes only, no master)."""
    import rospy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    msg = Path()
    for t, x, y in poses:
        ps = PoseStamped()
        ps.header.stamp = rospy.Time.from_sec(t)
        ps.pose.position.x, ps.pose.position.y = x, y
        msg.poses.append(ps)
    return msg


class ReferenceTest(unittest.TestCase):
    """The lane drawn from the controller's reference_path (the poses are given here)."""

    def lane_change_points(self, x_first=2.0, V=-1.0, step=0.5):
        # Poses of a lane change (Y0 0, width 3.5, start 5 s, duration 20 s) every `step` s,
        # at the X the car passes at time t reversing at V from x_first (t from 0 to 25 s).
        n = int(round(25.0 / step))
        return [(100.0 + i * step, x_first + V * i * step, min_jerk(0.0, 3.5, 5.0, 20.0, i * step))
                for i in range(n + 1)]

    def test_points_from_a_path(self):
        msg = path_of([(1.0, 2.0, 0.5), (2.0, 1.0, 0.7)])
        self.assertEqual(vm.reference_points(msg), [(1.0, 2.0, 0.5), (2.0, 1.0, 0.7)])
        msg = path_of([(1.0, 2.0, 0.5), (3.0, float("nan"), 0.0)])
        with self.assertRaises(vm.ParamError) as ctx:
            vm.reference_points(msg)
        self.assertIn("non-finite", str(ctx.exception))

    def test_polyline_passes_through_the_poses(self):
        pts = self.lane_change_points()
        line = vm.reference_polyline(pts, -48.0, 2.0, 0.0)
        self.assertEqual(line[0][0], -48.0)
        self.assertEqual(line[-1][0], 2.0)
        xs = [x for x, _ in line]
        self.assertEqual(xs, sorted(xs))
        at = dict(line)
        for _, x, y in pts:
            if -48.0 < x < 2.0:
                self.assertEqual(at[x], y)  # every pose inside the span, exactly
        # Beyond the last pose (X < -23: after the change) the target lane, straight on.
        self.assertAlmostEqual(line[0][1], 3.5, places=12)
        # Between the poses within the linear-interpolation bound h^2/8 max|Y''| of the quintic
        # (max|Y''| = 10/sqrt(3) width/duration^2, h = 0.5 m).
        bound = 0.5 ** 2 / 8 * 10 / math.sqrt(3) * 3.5 / 20.0 ** 2
        fine = vm.reference_polyline(pts, -30.0, 2.0, 0.0)
        for (xa, ya), (xb, yb) in zip(fine, fine[1:]):
            xm = 0.5 * (xa + xb)
            self.assertLessEqual(abs(0.5 * (ya + yb) - min_jerk(0.0, 3.5, 5.0, 20.0, 2.0 - xm)),
                                 bound + 1e-12)

    def test_span_before_the_reference(self):
        # The whole drawn span ahead of the first pose (X > 2): the starting lane.
        line = vm.reference_polyline(self.lane_change_points(), 10.0, 30.0, 0.0)
        self.assertEqual(line, [(10.0, 0.0), (30.0, 0.0)])

    def test_standstill_uses_the_time(self):
        # V = 0: every pose at X = 2; the line is straight at the reference of t_now.
        pts = self.lane_change_points(V=0.0)
        self.assertEqual(vm.reference_polyline(pts, -1.0, 1.0, 90.0), [(-1.0, 0.0), (1.0, 0.0)])
        y = vm.reference_polyline(pts, -1.0, 1.0, 115.0)[0][1]
        self.assertAlmostEqual(y, min_jerk(0.0, 3.5, 5.0, 20.0, 15.0), places=12)
        self.assertEqual(vm.reference_polyline(pts, -1.0, 1.0, 1e6), [(-1.0, 3.5), (1.0, 3.5)])

    def test_straight_single_pose(self):
        self.assertEqual(vm.reference_polyline([(0.0, 5.0, 0.3)], -1.0, 1.0, 7.0),
                         [(-1.0, 0.3), (1.0, 0.3)])


if __name__ == "__main__":
    unittest.main()
