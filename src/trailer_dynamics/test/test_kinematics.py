#!/usr/bin/python3
"""trailer_dynamics.kinematics: hitch and trailer-axle positions from hand-worked poses."""
import math
import unittest

import numpy as np

from trailer_dynamics.kinematics import hitch_and_axle


class HitchAndAxleTest(unittest.TestCase):

    def test_straight_and_aligned(self):
        # hitch b behind C1, axle l_c + l_2 behind the hitch, all on the car's line
        (hx, hy), (tx, ty) = hitch_and_axle(5.0, 1.0, 0.0, 0.0, 1.8, 0.7, 1.3)
        self.assertAlmostEqual(float(hx), 3.2)
        self.assertAlmostEqual(float(hy), 1.0)
        self.assertAlmostEqual(float(tx), 5.0 - 1.8 - 2.0)
        self.assertAlmostEqual(float(ty), 1.0)

    def test_trailer_at_right_angle(self):
        # car along +x, trailer heading psi1 + psi2 = 90 deg: the axle lies l_c + l_2 in -y
        (_, _), (tx, ty) = hitch_and_axle(0.0, 0.0, 0.0, math.pi / 2, 1.0, 0.5, 0.5)
        self.assertAlmostEqual(float(tx), -1.0)
        self.assertAlmostEqual(float(ty), -1.0)
        # car heading +y, trailer folded 90 deg to the left of it (heading 180 deg): the hitch is
        # b behind C1 (at -y), the axle 2 m along +x from it
        (hx, hy), (tx, ty) = hitch_and_axle(0.0, 0.0, math.pi / 2, math.pi / 2, 1.8, 0.7, 1.3)
        self.assertAlmostEqual(float(hx), 0.0)
        self.assertAlmostEqual(float(hy), -1.8)
        self.assertAlmostEqual(float(tx), 2.0)
        self.assertAlmostEqual(float(ty), -1.8)

    def test_arrays_and_distances(self):
        # for any pose the hitch is b from C1 and the axle l_c + l_2 from the hitch
        rng = np.random.default_rng(3)
        X, Y = rng.normal(size=50), rng.normal(size=50)
        psi1, psi2 = rng.uniform(-3, 3, 50), rng.uniform(-1.5, 1.5, 50)
        (hx, hy), (tx, ty) = hitch_and_axle(X, Y, psi1, psi2, 1.8, 0.7, 1.3)
        self.assertEqual(hx.shape, (50,))
        np.testing.assert_allclose(np.hypot(hx - X, hy - Y), 1.8)
        np.testing.assert_allclose(np.hypot(tx - hx, ty - hy), 2.0)


if __name__ == "__main__":
    unittest.main()
