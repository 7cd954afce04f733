#!/usr/bin/env python3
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

    def test_trailer_axle_position(self):
        b, l_c, l_2 = 1.8, 0.7, 1.3
        x, y = vm.trailer_axle_position(10.0, 2.0, 0.0, 0.0, b, l_c, l_2)
        self.assertAlmostEqual(x, 10.0 - 3.8)
        self.assertAlmostEqual(y, 2.0)
        # Trailer folded 90 degrees to the left of a car heading +y: T lies 2 m along +x
        # from the hitch, which is b behind C1 (at -y).
        x, y = vm.trailer_axle_position(0.0, 0.0, math.pi / 2, math.pi / 2, b, l_c, l_2)
        self.assertAlmostEqual(x, 2.0)
        self.assertAlmostEqual(y, -1.8)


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
    """The controller's lane change (trailer_control/control_law.h), typed in again here."""
    s = min(max((t - start) / duration, 0.0), 1.0)
    return y0 + width * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5)


class ReferenceTest(unittest.TestCase):

    def test_straight(self):
        ref = vm.reference_from_params({"type": "straight", "Y0": 0.7})
        for t in (-5.0, 0.0, 3.0, 1e6):
            self.assertEqual(ref.at(t, -1.0), 0.7)
        self.assertEqual(vm.reference_from_params({}).at(1.0, 1.0), 0.0)

    def test_lane_change_shape(self):
        ref = vm.reference_from_params({"type": "lane_change", "Y0": 1.0, "width": 3.5,
                                        "start": 5.0, "duration": 20.0})
        self.assertEqual(ref.at(0.0, -1.0), 1.0)
        self.assertEqual(ref.at(5.0, -1.0), 1.0)
        self.assertAlmostEqual(ref.at(15.0, -1.0), 1.0 + 3.5 / 2, places=12)  # symmetric
        self.assertAlmostEqual(ref.at(25.0, -1.0), 4.5, places=12)
        self.assertEqual(ref.at(100.0, -1.0), 4.5)
        # Largest slope 1.875 width / duration at the middle (central difference).
        h = 1e-4
        slope = (ref.at(15.0 + h, -1.0) - ref.at(15.0 - h, -1.0)) / (2 * h)
        self.assertAlmostEqual(slope, 1.875 * 3.5 / 20.0, places=6)
        for t in (6.0, 9.5, 17.25, 24.0):
            self.assertAlmostEqual(ref.at(t, -1.0), min_jerk(1.0, 3.5, 5.0, 20.0, t), places=12)

    def test_length_uses_the_speed(self):
        ref = vm.reference_from_params({"type": "lane_change", "width": 2.0, "length": 10.0})
        # 10 m at 0.5 m/s take 20 s: halfway at 10 s.
        self.assertAlmostEqual(ref.at(10.0, -0.5), 1.0, places=12)
        self.assertAlmostEqual(ref.at(10.0, 2.0), 2.0, places=12)  # 5 s at 2 m/s
        self.assertEqual(ref.at(10.0, 0.0), 0.0)  # standing still: never starts

    def test_bad_reference_names_the_key(self):
        bad = [({"type": "circle"}, "reference/type"),
               ({"type": "lane_change", "width": 1.0}, "duration"),
               ({"type": "lane_change", "duration": 1.0, "length": 2.0}, "exactly one"),
               ({"type": "lane_change", "duration": -1.0}, "reference/duration"),
               ({"type": "lane_change", "length": float("nan")}, "reference/length"),
               ({"type": "lane_change", "duration": 1.0, "Y0": float("inf")}, "reference/Y0"),
               ({"width": "wide"}, "reference/width"),
               ("lane_change", "expected a map")]
        for raw, words in bad:
            with self.assertRaises(vm.ParamError, msg=str(raw)) as ctx:
                vm.reference_from_params(raw)
            self.assertIn(words, str(ctx.exception))

    def test_polyline_maps_x_to_passing_time(self):
        ref = vm.reference_from_params({"type": "lane_change", "width": 3.5, "start": 5.0,
                                        "duration": 20.0})
        # Reversing at 1 m/s from X = 2: the car passes X at t = (2 - X) / 1.
        pts = vm.reference_polyline(ref, -48.0, 2.0, 2.0, -1.0, 0.0, n=50)
        self.assertEqual(len(pts), 51)
        for x, y in pts:
            self.assertAlmostEqual(y, min_jerk(0.0, 3.5, 5.0, 20.0, 2.0 - x), places=12)
        straight = vm.reference_polyline(vm.Reference("straight", 0.3), -1.0, 1.0, 0.0, -1.0, 0.0)
        self.assertEqual(straight, [(-1.0, 0.3), (1.0, 0.3)])


if __name__ == "__main__":
    unittest.main()
