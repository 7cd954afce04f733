#!/usr/bin/python3
"""Unit tests of launch_configs.analysis on analytic responses (expectations from closed forms)."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))
from launch_configs import analysis  # noqa: E402


class DecayRateTest(unittest.TestCase):
    def test_damped_cosine(self):
        # x = A e^{-zeta t} cos(omega t + phi): the extrema lie on A' e^{-zeta t} exactly
        zeta, omega = 0.37, 1.3
        t = np.arange(0.0, 30.0, 0.001)
        x = 0.05 * np.exp(-zeta * t) * np.cos(omega * t + 0.4)
        f = analysis.fit_decay_rate(t, x)
        self.assertEqual(f["method"], "peaks")
        self.assertAlmostEqual(f["rate"], zeta, delta=1e-4 * zeta)
        self.assertAlmostEqual(f["omega"], omega, delta=1e-3 * omega)
        self.assertGreater(f["r2"], 0.999999)

    def test_dominant_root_behind_a_fast_mode(self):
        # a faster mode (rate 2) must not bias the rate of the dominant one (0.37)
        t = np.arange(0.0, 30.0, 0.001)
        x = 0.05 * np.exp(-0.37 * t) * np.cos(1.3 * t + 0.4) + 0.04 * np.exp(-2.0 * t)
        f = analysis.fit_decay_rate(t, x)
        self.assertAlmostEqual(f["rate"], 0.37, delta=1e-3)

    def test_real_roots_log_linear(self):
        # overdamped: two real roots -0.5 and -3; the tail decays at 0.5
        t = np.arange(0.0, 25.0, 0.002)
        x = 0.05 * np.exp(-0.5 * t) - 0.03 * np.exp(-3.0 * t)
        f = analysis.fit_decay_rate(t, x)
        self.assertEqual(f["method"], "log-linear")
        self.assertAlmostEqual(f["rate"], 0.5, delta=5e-3)

    def test_growing_oscillation_is_negative(self):
        t = np.arange(0.0, 20.0, 0.001)
        x = 1e-3 * np.exp(0.2 * t) * np.sin(2.0 * t)
        f = analysis.fit_decay_rate(t, x)
        self.assertAlmostEqual(f["rate"], -0.2, delta=1e-3)

    def test_noise_floor(self):
        # white noise of 1e-4 on a 0.1 amplitude: the fit stays within 5 % over 5 seeds
        t = np.arange(0.0, 20.0, 0.01)
        for seed in range(5):
            rng = np.random.default_rng(seed)
            x = 0.1 * np.exp(-0.5 * t) * np.cos(3.0 * t) + rng.normal(0.0, 1e-4, t.size)
            f = analysis.fit_decay_rate(t, x)
            self.assertAlmostEqual(f["rate"], 0.5, delta=0.05 * 0.5, msg="seed %d" % seed)
            self.assertAlmostEqual(analysis.noise_level(x), 1e-4, delta=3e-5)

    def test_window(self):
        # decays at 0.4 before t = 20, then something else: the window excludes it
        t = np.arange(0.0, 40.0, 0.001)
        x = np.where(t < 20, 0.05 * np.exp(-0.4 * t) * np.cos(2 * t), 0.3 * np.sin(t))
        f = analysis.fit_decay_rate(t, x, t_start=0.0, t_end=19.99)
        self.assertAlmostEqual(f["rate"], 0.4, delta=1e-3)
        self.assertLess(f["t_to"], 20.0)

    def test_zero_signal_has_no_rate(self):
        t = np.arange(0.0, 1.0, 0.01)
        f = analysis.fit_decay_rate(t, np.zeros_like(t))
        self.assertIsNone(f["rate"])
        self.assertIn("zero", f["message"])

    def test_bad_input(self):
        t = np.arange(0.0, 1.0, 0.01)
        x = np.ones_like(t)
        x[3] = float("nan")
        with self.assertRaises(analysis.AnalysisError):
            analysis.fit_decay_rate(t, x)
        with self.assertRaises(analysis.AnalysisError):
            analysis.fit_decay_rate(t[::-1], np.ones_like(t))
        with self.assertRaises(analysis.AnalysisError):
            analysis.fit_decay_rate(t[:5], np.ones(5))


class ModalFitTest(unittest.TestCase):
    """Matrix pencil on three signals sharing the poles of one linear system."""

    POLES = (complex(-0.3255, 0.2054), -0.737, -29.2)

    def response(self, t, coefs):
        s1, s2, s3 = self.POLES
        c1, c2, c3 = coefs
        return 2 * (c1 * np.exp(s1 * t)).real + c2 * np.exp(s2 * t) + c3 * np.exp(s3 * t)

    def signals(self, t):
        return [self.response(t, c) for c in ((0.02 + 0.01j, 0.01, 0.03),
                                              (-0.01 + 0.02j, -0.02, 0.01),
                                              (0.05j, 0.03, -0.05))]

    def test_poles_recovered(self):
        t = np.arange(0.0, 60.0, 0.001)
        m = analysis.modal_fit(t, self.signals(t))
        self.assertAlmostEqual(m["rate"], 0.3255, delta=1e-6)
        self.assertAlmostEqual(m["omega"], 0.2054, delta=1e-6)
        reals = sorted(p[0] for p in m["poles"])
        self.assertTrue(any(abs(r + 0.737) < 1e-5 for r in reals), m["poles"])
        self.assertLess(m["residual"], 1e-6)

    def test_dominant_is_rightmost_significant(self):
        # a tiny (1e-6 share) slower mode must not be taken for the dominant one
        t = np.arange(0.0, 60.0, 0.001)
        sig = [x + 1e-8 * np.exp(-0.01 * t) * np.cos(3 * t) for x in self.signals(t)]
        m = analysis.modal_fit(t, sig)
        self.assertAlmostEqual(m["rate"], 0.3255, delta=1e-4)

    def test_noisy_and_auto_window(self):
        t = np.arange(0.0, 60.0, 0.01)
        rng = np.random.default_rng(3)
        sig = [x + rng.normal(0.0, 1e-4, t.size) for x in self.signals(t)]
        m = analysis.modal_fit_auto(t, sig)
        self.assertAlmostEqual(m["rate"], 0.3255, delta=0.02 * 0.3255)
        self.assertAlmostEqual(m["omega"], 0.2054, delta=0.02 * 0.2054)

    def test_growing(self):
        t = np.arange(0.0, 20.0, 0.001)
        m = analysis.modal_fit(t, [1e-3 * np.exp(0.2 * t) * np.sin(2.0 * t)])
        self.assertAlmostEqual(m["rate"], -0.2, delta=1e-6)
        self.assertAlmostEqual(m["omega"], 2.0, delta=1e-6)

    def test_zero(self):
        t = np.arange(0.0, 1.0, 0.01)
        self.assertIsNone(analysis.modal_fit(t, [0 * t])["rate"])


class OtherMetricsTest(unittest.TestCase):
    def test_settling_time_of_an_exponential(self):
        # |x| = e^{-zeta t} enters the 2 % band at ln(50) / zeta
        zeta = 0.5
        t = np.arange(0.0, 20.0, 0.001)
        st = analysis.settling_time(t, 0.1 * np.exp(-zeta * t))
        self.assertAlmostEqual(st, math.log(50.0) / zeta, delta=0.0011)

    def test_not_settled(self):
        t = np.arange(0.0, 10.0, 0.01)
        self.assertIsNone(analysis.settling_time(t, np.sin(t)))

    def test_jackknife_events(self):
        t = np.arange(0.0, 10.0, 0.01)
        psi2 = 0.2 * t
        flag = np.abs(psi2) > 1.2
        ev = analysis.jackknife_events(t, psi2, flag, 1.2)
        self.assertEqual(len(ev), 1)
        self.assertAlmostEqual(ev[0]["t"], 6.01, delta=0.011)
        ev = analysis.jackknife_events(t, -psi2, None, 1.0)
        self.assertAlmostEqual(ev[0]["t"], 5.01, delta=0.011)
        self.assertEqual(analysis.jackknife_events(t, 0 * t, None, 1.0), [])

    def test_classify(self):
        ok = {"rate": 0.3, "r2": 0.999}
        self.assertEqual(analysis.classify(ok, [], 0.05, 1e-4)[0], "stable")
        self.assertEqual(analysis.classify({"rate": -0.3, "r2": 0.999}, [], 0.01, 0.1)[0],
                         "unstable")
        self.assertEqual(analysis.classify(ok, [{"t": 3.0}], 0.05, 1e-4)[0], "unstable")
        self.assertEqual(analysis.classify({"rate": None, "message": "x"}, [], 0.0, 0.0)[0],
                         "inconclusive")

    def test_lane_change_metrics(self):
        t = np.arange(0.0, 30.0, 0.01)
        W = 3.5
        # a step response with a known overshoot of 0.2 m, settling afterwards
        s = np.clip((t - 5.0) / 10.0, 0, 1)
        Y = W * s + 0.2 * np.sin(np.pi * np.clip((t - 12.0) / 6.0, 0, 1))
        m = analysis.lane_change_metrics(t, Y, W, 5.0)
        self.assertAlmostEqual(m["overshoot"], 0.2, delta=2e-3)
        self.assertAlmostEqual(m["final_error"], 0.0, delta=1e-9)
        self.assertIsNotNone(m["settling_time"])


if __name__ == "__main__":
    unittest.main()
