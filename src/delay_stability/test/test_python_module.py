#!/usr/bin/python3
"""The Python module delay_stability (issue 27) under /usr/bin/python3, against closed forms
worked out independently of the engine:
- x' = a x + b x(t - tau): lambda = a + W_k(b tau e^{-a tau}) / tau (scipy's Lambert W, every
  branch); its delay margin tau* = arccos(-a / b) / sqrt(b^2 - a^2) at omega = sqrt(b^2 - a^2)
  (|b| > |a|, a + b < 0); its D-subdivision curves in (a, b): the static line a + b = 0 and the
  Hopf curves a = w cot(w tau), b = -w / sin(w tau);
- the linearised Wright equation x' = -b x(t - tau): stable iff b tau < pi / 2.
Plus the factor form (B, C, tau), the chart's layout and bad input (ValueError naming it)."""
import math
import os
import unittest

import numpy as np
from scipy.special import lambertw

import delay_stability as ds

REL = 1e-10


def hayes_roots(a, b, tau, branches=12):
    out = []
    for k in range(-branches, branches + 1):
        out.append(a + complex(lambertw(b * tau * math.exp(-a * tau), k)) / tau)
    return sorted(out, key=lambda z: -z.real)


class PythonModule(unittest.TestCase):
    def assert_roots(self, got, want, count):
        # every returned root is a closed-form root, and the rightmost `count` are all there
        want = want[:count + 4]
        for z in got:
            d = min(abs(z - w) for w in want)
            self.assertLessEqual(d, REL * (1 + abs(z)) * 10, (z, want[:4]))
        for w in want[:count - 1]:  # the last may pair with its conjugate beyond count
            d = min(abs(z - w) for z in got)
            self.assertLessEqual(d, REL * (1 + abs(w)) * 10, (w, list(got)))

    def test_rightmost_roots_against_lambert_w(self):
        for a, b, tau in ((-0.5, -1.0, 1.0), (0.2, -1.5, 0.5), (-1.0, 0.5, 2.0), (0.0, -1.0, 20.0)):
            r = ds.rightmost_roots(np.array([[a]]), [(np.array([[b]]), tau)], count=6)
            self.assertTrue(r["converged"], (a, b, tau))
            self.assertEqual(r["roots"].dtype, np.complex128)
            self.assertEqual(len(r["roots"]), 6)
            self.assert_roots(r["roots"], hayes_roots(a, b, tau), 6)
            want = hayes_roots(a, b, tau)[0].real
            self.assertAlmostEqual(r["max_re"], want, delta=1e-9 * (1 + abs(want)))
            self.assertEqual(r["stable"], want < 0)

    def test_factor_form_equals_matrix_form(self):
        A0 = np.array([[-1.0, 0.5], [0.2, -0.8]])
        B = np.array([[1.0], [0.5]])
        C = np.array([[-0.4, 0.3]])
        r1 = ds.rightmost_roots(A0, [(B @ C, 0.3), (np.array([[0, 0.1], [0.0, 0]]), 0.7)])
        r2 = ds.rightmost_roots(A0, [(B, C, 0.3), (np.array([[0, 0.1], [0.0, 0]]), 0.7)])
        np.testing.assert_allclose(r1["roots"], r2["roots"], rtol=0, atol=1e-10)
        r3 = ds.rightmost_roots(A0, [[B, C, 0.3], [np.array([[0, 0.1], [0.0, 0]]), 0.7]])
        np.testing.assert_allclose(r1["roots"], r3["roots"], rtol=0, atol=1e-10)  # lists too

    def test_system_file_roots_and_overrides(self):
        s = ds.load_system(ds.system_path("scalar.yaml"))
        self.assertEqual(s.states, ["x"])
        self.assertEqual(s.parameters, ["a", "b"])
        self.assertEqual(s.delays, ["tau"])
        self.assertFalse(s.nonlinear)
        self.assertEqual(s.defaults["a"], -0.5)
        r = s.roots(count=6)
        self.assert_roots(r["roots"], hayes_roots(-0.5, -1.0, 1.0), 6)
        r = s.roots(count=6, a=0.1, tau=0.7)
        self.assert_roots(r["roots"], hayes_roots(0.1, -1.0, 0.7), 6)
        m = s.matrices(b=-2.0)
        self.assertEqual(m["A0"].shape, (1, 1))
        self.assertEqual(m["terms"][0][2], "tau")
        self.assertAlmostEqual(float(m["terms"][0][0][0, 0]), -2.0)

    def test_chart_layout_and_cells(self):
        s = ds.load_system(ds.system_path("scalar.yaml"))
        c = s.chart(x=("b", -3.0, -0.6, 5), y=("tau", 0.2, 2.0, 4), threads=2)
        self.assertEqual(c["max_re"].shape, (5, 4))
        self.assertEqual(c["unstable_roots"].shape, (5, 4))
        np.testing.assert_allclose(c["x"], np.linspace(-3.0, -0.6, 5))
        np.testing.assert_allclose(c["y"], np.linspace(0.2, 2.0, 4))
        for i, b in enumerate(c["x"]):
            for j, tau in enumerate(c["y"]):
                want = hayes_roots(-0.5, b, tau)
                self.assertAlmostEqual(c["max_re"][i, j], want[0].real,
                                       delta=1e-9 * (1 + abs(want[0])))
                self.assertEqual(c["unstable_roots"][i, j], sum(1 for z in want if z.real > 1e-9))

    def test_delay_margin_closed_form(self):
        s = ds.load_system(ds.system_path("scalar.yaml"))
        for a, b in ((-0.5, -1.0), (0.3, -2.0), (-1.0, -4.0)):
            m = s.delay_margin("tau", a=a, b=b)
            w = math.sqrt(b * b - a * a)
            self.assertAlmostEqual(m["tau_margin"], math.acos(-a / b) / w, delta=1e-9)
            self.assertAlmostEqual(m["omega"], w, delta=1e-8)
        w = ds.load_system(ds.system_path("wright.yaml"))
        for b in (0.5, 1.0, 3.0):
            m = w.delay_margin("tau", b=b)
            self.assertAlmostEqual(m["tau_margin"], math.pi / (2 * b), delta=1e-9)

    def test_boundary_on_the_closed_form_curves(self):
        s = ds.load_system(ds.system_path("scalar.yaml"))
        curves = s.boundary(x=("a", -3.0, 1.0), y=("b", -3.0, 1.0), tau=1.0)
        kinds = sorted(set(c["kind"] for c in curves))
        self.assertEqual(kinds, ["hopf", "static"])
        n = 0
        for c in curves:
            for w, a, b in zip(c["omega"], c["x"], c["y"]):
                n += 1
                if c["kind"] == "static":
                    self.assertAlmostEqual(a + b, 0.0, delta=1e-9)
                else:
                    self.assertAlmostEqual(a, w * math.cos(w) / math.sin(w), delta=1e-7 * (1 + w))
                    self.assertAlmostEqual(b, -w / math.sin(w), delta=1e-7 * (1 + w))
        self.assertGreater(n, 20)

    def test_bad_input(self):
        with self.assertRaises(ValueError) as e:
            ds.rightmost_roots(np.array([[-1.0]]), [(np.array([[1.0]]), -0.5)])
        self.assertIn("tau", str(e.exception))
        with self.assertRaises(ValueError) as e:
            ds.rightmost_roots(np.array([[-1.0]]), [(np.array([[1.0]]),)])
        self.assertIn("(A, tau) or (B, C, tau)", str(e.exception))
        for bad in (0.5, "ab", None):
            with self.assertRaises(ValueError) as e:
                ds.rightmost_roots(np.array([[-1.0]]), [bad])
            self.assertIn("terms[0]", str(e.exception))
        s = ds.load_system(ds.system_path("scalar.yaml"))
        with self.assertRaises(ValueError) as e:
            s.roots(kappa=1.0)
        self.assertIn("kappa", str(e.exception))
        with self.assertRaises(ValueError) as e:
            s.delay_margin("a")
        self.assertIn("tau", str(e.exception))
        with self.assertRaises(ValueError):
            ds.load_system("/nonexistent/system.yaml")
        with self.assertRaises(ValueError):
            s.chart(x=("b", -3.0, -0.6, 0), y=("tau", 0.2, 2.0, 4))
        with self.assertRaises(ValueError) as e:
            s.chart(x=("b", -3.0, -0.6, 3), y=("tau", 0.2, 2.0, 3), threads=0)
        self.assertIn("threads 0: allowed 1 to 256", str(e.exception))
        with self.assertRaises(ValueError) as e:
            s.boundary(x=("b", -3.0, -0.6), y=("b", -2.0, 2.0))
        self.assertIn("'b'", str(e.exception))

    def test_imported_from_where_it_is_installed(self):
        # the compiled part from the devel space, or (scripts/install_check.py) from the prefix
        f = os.path.realpath(ds._delay_stability.__file__)
        self.assertTrue(os.path.isfile(f), f)
        prefix = os.environ.get("DELAY_STABILITY_EXPECT_PREFIX")
        if prefix:
            self.assertTrue(f.startswith(os.path.realpath(prefix) + os.sep), (f, prefix))
            self.assertTrue(ds.system_path("scalar.yaml").startswith(os.path.realpath(prefix)))

    def test_paper003_fig3_example(self):
        # the example script: beyond the critical delay tau_cr = 0.691 s (paper 003, section 4)
        # no gains stabilise the oversteer vehicle; below it, some do
        import subprocess
        import tempfile

        with tempfile.TemporaryDirectory() as d:
            png = os.path.join(d, "fig3.png")
            r = subprocess.run(["rosrun", "delay_stability", "paper003_fig3.py", "--n", "24",
                                "--out", png], capture_output=True, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stderr[-2000:])
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        frac = {}
        for line in r.stdout.splitlines():
            if line.startswith("tau "):
                frac[float(line.split()[1])] = float(line.split()[-1])
        self.assertEqual(sorted(frac), [0.0, 0.1, 0.2, 0.3, 0.5, 0.7])
        self.assertEqual(frac[0.7], 0.0, r.stdout)
        for tau in (0.0, 0.1, 0.2, 0.3, 0.5):
            self.assertGreater(frac[tau], 0.0, r.stdout)
        # the stable region shrinks with the delay (paper 003, Fig. 3)
        self.assertGreaterEqual(frac[0.0], frac[0.1])
        self.assertGreater(frac[0.1], frac[0.3])
        self.assertGreater(frac[0.3], frac[0.5])


if __name__ == "__main__":
    import rosunit

    rosunit.unitrun("delay_stability", "test_python_module", PythonModule)
