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
        self.assertEqual(p["hitch_frame"], "hitch_link")

    def test_bad_values_name_the_key(self):
        bad = [("lane_width", -1.0), ("lane_width", 0.0), ("lane_length", float("nan")),
               ("Y_ref", float("inf")), ("path_spacing", -0.1), ("max_path_points", 1),
               ("max_path_points", 2.5), ("text_height", "big"), ("publish_period", True),
               ("frame_id", ""), ("hitch_frame", 3)]
        for key, value in bad:
            with self.assertRaises(vm.ParamError, msg="%s=%r" % (key, value)) as ctx:
                vm.validate_params({key: value})
            self.assertIn("~" + key, str(ctx.exception))

    def test_good_values(self):
        p = vm.validate_params({"Y_ref": -1, "lane_width": 0.3, "max_path_points": 100.0})
        self.assertEqual(p["Y_ref"], -1.0)
        self.assertEqual(p["max_path_points"], 100)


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


if __name__ == "__main__":
    unittest.main()
