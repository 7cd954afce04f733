#!/usr/bin/python3
"""Perturbation events (launch_configs.events) and the mode fit (free_response) on synthetic
rig-like recordings whose answer is known in closed form: wall-clock stamps, quantised sensors
with noise, several pushes at known times, decaying (or growing) modes of known rate. No ROS."""
import math
import unittest

import numpy as np

from launch_configs import analysis, events, free_response

Q = 2 * math.pi / 16384  # one count of the 14-bit angle sensors [rad]
EPOCH = 1.7974e9          # wall-clock stamps [s]


def response(t, t0, amp, rate, omega, phase=0.0, real=0.0, real_rate=0.5):
    """psi2-like free response from t0: a pair -rate +- i omega and a real root."""
    s = t - t0
    x = amp * np.exp(-rate * s) * np.cos(omega * s + phase) + real * np.exp(-real_rate * s)
    return np.where(s >= 0, x, 0.0)


def rig_run(pushes, rate=0.3, omega=3.2, seed=1, duration=40.0, period=0.004):
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration, period)
    # pushes: (time, amplitude); each response ends where the next starts (a reset)
    psi2, psi1, Y = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
    for k, (tp, a) in enumerate(pushes):
        end = pushes[k + 1][0] if k + 1 < len(pushes) else duration + 1
        sel = (t >= tp) & (t < end)
        psi2[sel] = response(t[sel], tp, a, rate, omega)
        psi1[sel] = response(t[sel], tp, 0.4 * a, rate, omega, 0.7)
        Y[sel] = response(t[sel], tp, 0.05 * a, rate, omega, 1.4)
    quant = lambda x: np.round((x + rng.normal(0, Q, x.size)) / Q) * Q  # noqa: E731
    return {"t": t + EPOCH, "psi2": quant(psi2), "psi1": quant(psi1),
            "Y": Y + rng.normal(0, 1e-5, t.size), "jackknifed": np.zeros(t.size, dtype=bool)}


class EventsTest(unittest.TestCase):
    def test_three_pushes_found_and_their_decay(self):
        pushes = [(3.0, 0.06), (15.0, -0.05), (27.0, 0.07)]
        r = events.analyse_events(rig_run(pushes))
        self.assertEqual(len(r["events"]), 3, r["onsets"])
        for e, (tp, _) in zip(r["events"], pushes):
            self.assertLess(abs(e["onset"] - EPOCH - tp), 0.05)
            self.assertEqual(e["verdict"], "stable", e["reason"])
            self.assertAlmostEqual(e["decay_rate"], 0.3, delta=0.3 * 0.02)
            self.assertAlmostEqual(e["omega"], 3.2, delta=3.2 * 0.01)
        s = r["summary"]
        self.assertEqual(s["verdict"], "stable")
        self.assertAlmostEqual(s["median_rate"], 0.3, delta=0.006)
        # the floor is the noise: about 4 counts' worth of spread, far below the pushes
        self.assertLess(r["floors"]["psi2"]["floor"], 10 * Q)
        self.assertGreater(r["floors"]["psi2"]["floor"], Q)

    def test_growing_response_is_unstable(self):
        r = events.analyse_events(rig_run([(5.0, 0.02)], rate=-0.15, duration=25.0))
        self.assertEqual(len(r["events"]), 1)
        e = r["events"][0]
        self.assertEqual(e["verdict"], "unstable", e["reason"])
        self.assertAlmostEqual(e["decay_rate"], -0.15, delta=0.15 * 0.05)

    def test_quiet_recording_says_so(self):
        r = events.analyse_events(rig_run([], duration=20.0))
        self.assertEqual(r["events"], [])
        self.assertEqual(r["summary"]["verdict"], "quiet")
        self.assertIn("no perturbation", r["summary"]["reason"])
        self.assertIsNone(r["summary"]["median_rate"])

    def test_small_push_is_inconclusive_with_a_reason(self):
        # a push of 12 counts: found (10 floors), but too small to fit -> push harder
        r = events.analyse_events(rig_run([(3.0, 30 * Q)], duration=15.0))
        for e in r["events"]:
            if e["verdict"] == "inconclusive":
                self.assertTrue("push harder" in e["reason"] or "record" in e["reason"],
                                e["reason"])

    def test_perturbation_at_the_start_is_one_start_event(self):
        t = np.arange(0.0, 20.0, 0.001)
        x = 0.05 * np.exp(-0.4 * t) * np.cos(2.0 * t)
        run = {"t": t, "psi2": x, "psi1": 0.3 * x, "Y": 0.01 * x,
               "jackknifed": np.zeros(t.size, dtype=bool)}
        r = events.analyse_events(run)
        self.assertEqual(len(r["events"]), 1)
        self.assertEqual(r["events"][0]["kind"], "start")

    def test_mode_fit_recovers_the_poles(self):
        t = np.arange(0.0, 10.0, 0.004)
        rng = np.random.default_rng(3)
        x = 0.05 * np.exp(-0.3 * t) * np.cos(3.2 * t + 0.3) + 0.02 * np.exp(-0.6 * t)
        y = 0.02 * np.exp(-0.3 * t) * np.sin(3.2 * t) - 0.01 * np.exp(-0.6 * t)
        f = free_response.fit_modes(t, [x + rng.normal(0, 1e-4, t.size),
                                        y + rng.normal(0, 1e-4, t.size)], [4e-4, 4e-4])
        self.assertEqual(f["model"], "real+pair")
        poles = sorted(f["poles"])
        self.assertAlmostEqual(poles[0][0], -0.6, delta=0.006)
        self.assertAlmostEqual(poles[1][0], -0.3, delta=0.003)
        self.assertAlmostEqual(poles[1][1], 3.2, delta=0.003)

    def test_peak_fit_on_wall_clock_stamps(self):
        # the "4e-9 1/s": a straight-line fit on stamps of 1.8e9 s lost the slope
        t = np.arange(0.0, 20.0, 0.004)
        x = 0.1 * np.exp(-0.5 * t) * np.cos(3.0 * t)
        a = analysis.fit_decay_rate(t, x)
        b = analysis.fit_decay_rate(t + EPOCH, x)
        self.assertAlmostEqual(a["rate"], 0.5, delta=0.005)
        self.assertAlmostEqual(b["rate"], a["rate"], delta=1e-6)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("launch_configs", "test_events", EventsTest)
