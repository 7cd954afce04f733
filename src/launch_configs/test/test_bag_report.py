#!/usr/bin/python3
"""bag_report end to end on bags synthesised here with the rosbag API from analytic responses,
plus the bad-bag, bad-argument and no-overwrite cases. No ROS master needed.

The theory is exercised through a stand-in trailer_stability (test/fake_trailer_stability.py,
which checks the doc/interfaces.md command line it is called with and answers with fixed roots), and
through the real tool when it is built (rosrun trailer_control trailer_stability).
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import rosbag
import rospkg
import rospy
import yaml
from std_msgs.msg import Float64
from trailer_msgs.msg import CarTrailerState, RunInfo, SteeringCommand, VehicleState

HERE = os.path.dirname(os.path.abspath(__file__))
PKG = os.path.dirname(HERE)
DYNAMICS_CONFIG = os.path.join(rospkg.RosPack().get_path("trailer_dynamics"), "config")
BAG_REPORT = os.path.join(PKG, "scripts", "bag_report")
FAKE = os.path.join(HERE, "fake_trailer_stability.py")
PY = "/usr/bin/python3"
TABLE1 = {"m1": 1300.0, "m2": 400.0, "J1": 1500.0, "J2": 160.0, "e_f": 1.4, "e_r": 1.6,
          "b": 1.8, "l_c": 0.7, "l_2": 1.3, "C_F": 20000.0, "C_R": 20000.0, "C_T": 20000.0}


def run_info_msg(gains=(-0.6566, 6.182, 10.0), V=-1.0, tau=0.0, T_f=0.0, reference=None):
    plant = dict(TABLE1)
    plant.update(V=V, initial={"psi2": 0.05}, jackknife_limit=1.2)
    ctrl = {"P_Y": gains[0], "P_psi1": gains[1], "P_psi2": gains[2], "tau": tau, "T_f": T_f,
            "T_s": 0.0, "reference": reference or {"type": "straight"}}
    m = RunInfo()
    m.scenario = "synthetic"
    m.vehicle_file = "/nowhere/car_trailer_full.yaml"
    m.git_revision = "test"
    # stamps of these bags start at 1 s: as on the rig (wall time), reference times count from
    # the first state
    m.parameters_yaml = yaml.safe_dump({"/trailer_plant": plant, "/trailer_controller": ctrl,
                                        "/use_sim_time": False})
    return m


def write_bag(path, t, Y, psi1, psi2, delta=None, jk=None, info=None, state_topic="/state",
              state_as_float=False, with_cmd=True):
    delta = np.zeros_like(t) if delta is None else delta
    jk = np.zeros_like(t, dtype=bool) if jk is None else jk
    with rosbag.Bag(path, "w") as bag:
        if info is not None:
            info.header.stamp = rospy.Time(1e-3)
            bag.write("/run_info", info, rospy.Time(1e-3))
        for k in range(t.size):
            st = rospy.Time.from_sec(float(t[k]) + 1.0)  # stamps need not start at 0
            if state_as_float:
                bag.write(state_topic, Float64(float(psi2[k])), st)
                continue
            m = CarTrailerState()
            m.header.stamp = st
            m.header.frame_id = "odom"
            m.X = -1.0 * float(t[k])
            m.Y, m.psi1, m.psi2 = float(Y[k]), float(psi1[k]), float(psi2[k])
            m.delta = float(delta[k])
            m.V = -1.0
            m.jackknifed = bool(jk[k])
            bag.write(state_topic, m, st)
            if with_cmd:
                c = SteeringCommand()
                c.header.stamp = st
                c.steering_angle = float(delta[k])
                c.state_stamp = st
                bag.write("/steering_cmd", c, st)


def damped(zeta, omega, T=30.0, dt=0.01):
    t = np.arange(0.0, T, dt)
    e = np.exp(-zeta * t)
    psi2 = 0.05 * e * np.cos(omega * t)
    psi1 = -0.02 * e * np.sin(omega * t + 0.3)
    Y = 0.1 * e * np.cos(omega * t + 1.0)
    return t, Y, psi1, psi2


def bag_report_subprocess(*args, env=None):
    e = dict(os.environ)
    e.update(env or {})
    r = subprocess.run([PY, BAG_REPORT] + list(args), capture_output=True, text=True, env=e,
                       timeout=300)
    return r.returncode, r.stdout, r.stderr


_CLI = None


def bag_report(*args, env=None):
    """bag_report's main() in this process (the imports of rosbag and matplotlib once, not per
    call); returns (exit status, stdout, stderr) like the command."""
    global _CLI
    import contextlib
    import importlib.machinery
    import importlib.util
    import io

    if _CLI is None:
        loader = importlib.machinery.SourceFileLoader("bag_report_cli", BAG_REPORT)
        spec = importlib.util.spec_from_loader("bag_report_cli", loader)
        _CLI = importlib.util.module_from_spec(spec)
        loader.exec_module(_CLI)
    saved = dict(os.environ)
    os.environ.update(env or {})
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = _CLI.main(list(args))
    finally:
        os.environ.clear()
        os.environ.update(saved)
    return rc, out.getvalue(), err.getvalue()


class BagReportTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="bag_report_test_")
        self.fake = "%s %s" % (PY, FAKE)
        self.log = os.path.join(self.dir, "fake.log")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def p(self, name):
        return os.path.join(self.dir, name)

    # ------------------------------------------------------------------ analytic responses
    def test_decay_rate_of_a_damped_response(self):
        zeta, omega = 0.42, 1.1
        write_bag(self.p("run.bag"), *damped(zeta, omega), info=run_info_msg())
        rc, out, err = bag_report_subprocess(self.p("run.bag"), "--out", self.p("rep"), "--json",
                                  "--tool", self.fake, env={"FAKE_LOG": self.log})
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        self.assertEqual(out.count("\n"), 1)  # exactly one JSON object on stdout
        self.assertAlmostEqual(j["decay_rate"], zeta, delta=1e-5 * zeta)
        self.assertEqual(j["verdict"], "stable")
        self.assertEqual(j["jackknife_events"], 0)
        # settling of psi2 and Y: the envelope e^{-zeta t} enters the 2 % band near ln 50/zeta
        self.assertLess(abs(j["settling_time"] - math.log(50) / zeta), 2 * math.pi / omega)
        for f in ("report.md", "time_histories.png", "path.png", "decay.png", "chart.png",
                  "summary.json", "theory/vehicle.yaml", "theory/chart.csv"):
            self.assertTrue(os.path.isfile(self.p("rep/" + f)), f)
        md = open(self.p("rep/report.md")).read()
        self.assertIn("Verdict: stable", md)
        self.assertIn("time_histories.png", md)
        # the theory was asked with the run's parameters, as doc/interfaces.md writes them
        calls = [json.loads(l) for l in open(self.log)]
        roots = [c for c in calls if c[0] == "roots"][0]
        self.assertEqual(roots[roots.index("--speed") + 1], "-1.0")
        self.assertEqual(roots[roots.index("--gains") + 1], "-0.6566,6.182,10.0")
        self.assertEqual(float(roots[roots.index("--delay") + 1]), 0.0)
        self.assertIn("--json", roots)
        veh = yaml.safe_load(open(self.p("rep/theory/vehicle.yaml")))
        self.assertEqual(veh, TABLE1)
        chart = [c for c in calls if c[0] == "chart"][0]
        self.assertEqual(chart[chart.index("--ppsi2") + 1], "10.0")
        s = json.load(open(self.p("rep/summary.json")))
        self.assertAlmostEqual(s["theory"]["max_re"], -0.4)  # the stand-in's answer
        self.assertAlmostEqual(s["theory"]["relative_error"], (zeta - 0.4) / 0.4, delta=1e-3)

    def test_delay_and_filter_reach_the_theory(self):
        write_bag(self.p("run.bag"), *damped(0.3, 1.0), info=run_info_msg(tau=0.1, T_f=0.05))
        rc, out, err = bag_report(self.p("run.bag"), "--json", "--tool", self.fake,
                                  "--no-chart", env={"FAKE_LOG": self.log})
        self.assertEqual(rc, 0, err)
        roots = json.loads(open(self.log).readline())
        self.assertEqual(float(roots[roots.index("--delay") + 1]), 0.1)
        self.assertEqual(float(roots[roots.index("--filter") + 1]), 0.05)
        self.assertTrue(os.path.isfile(self.p("run_report/report.md")))  # default out dir

    def test_growing_response_is_unstable(self):
        t = np.arange(0.0, 20.0, 0.01)
        psi2 = 1e-3 * np.exp(0.15 * t) * np.sin(2.0 * t)
        write_bag(self.p("g.bag"), t, 0 * t, 0 * t, psi2, info=run_info_msg())
        rc, out, err = bag_report(self.p("g.bag"), "--json", "--no-theory")
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        self.assertEqual(j["verdict"], "unstable")
        self.assertAlmostEqual(j["decay_rate"], -0.15, delta=2e-3)

    def test_jackknife_is_reported(self):
        t = np.arange(0.0, 10.0, 0.01)
        psi2 = 0.01 * np.exp(0.5 * t)
        jk = np.abs(psi2) > 1.2
        write_bag(self.p("jk.bag"), t, 0 * t, 0 * t, psi2, jk=jk, info=run_info_msg())
        rc, out, err = bag_report(self.p("jk.bag"), "--json", "--no-theory")
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        self.assertEqual(j["verdict"], "unstable")
        self.assertEqual(j["jackknife_events"], 1)
        self.assertAlmostEqual(j["peak_hitch_angle"], 0.01 * math.exp(0.5 * 9.99), delta=1e-6)
        s = json.load(open(self.p("jk_report/summary.json")))
        self.assertAlmostEqual(s["jackknife_events"][0]["t"], 1.0 + math.log(120) / 0.5,
                               delta=0.011)

    def test_lane_change(self):
        # perturbation decays until t = 20, then Y goes to 3.5 m (cosine blend over 10 s)
        t = np.arange(0.0, 45.0, 0.01)
        e = np.exp(-0.5 * t)
        s = np.clip((t - 20.0) / 10.0, 0.0, 1.0)
        Y = 0.05 * e * np.cos(t) + 3.5 * 0.5 * (1 - np.cos(np.pi * s))
        psi2 = 0.05 * e * np.cos(t)
        ref = {"type": "lane_change", "Y0": 0.0, "width": 3.5, "start": 20.0, "duration": 10.0}
        write_bag(self.p("lc.bag"), t, Y, 0 * t, psi2, info=run_info_msg(reference=ref))
        rc, out, err = bag_report(self.p("lc.bag"), "--json", "--no-theory")
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        self.assertAlmostEqual(j["decay_rate"], 0.5, delta=5e-3)  # fitted before t = 20 only
        lc = j["lane_change"]
        self.assertAlmostEqual(lc["width"], 3.5)
        self.assertAlmostEqual(lc["final_error"], 0.0, delta=1e-6)
        self.assertLess(lc["overshoot"], 1e-6)
        # 2 % band of 3.5 m around the target: 0.5 (1 - cos(pi s)) = 0.98 at s = 0.9097
        self.assertAlmostEqual(lc["settling_time"], 10.0 * math.acos(1 - 2 * 0.98) / math.pi,
                               delta=0.02)

    # ------------------------------------------------------------------------- bad bags
    def assert_bad(self, args, *needles):
        rc, out, err = bag_report(*args)
        self.assertEqual(rc, 2, "exit %d, stderr %s" % (rc, err))
        for n in needles:
            self.assertIn(n, err)
        self.assertEqual(out, "")
        return err

    def test_truncated_bag(self):
        write_bag(self.p("full.bag"), *damped(0.4, 1.0), info=run_info_msg())
        data = open(self.p("full.bag"), "rb").read()
        with open(self.p("cut.bag"), "wb") as f:
            f.write(data[: len(data) // 2])
        self.assert_bad([self.p("cut.bag"), "--no-theory"], "cut.bag", "truncated",
                        "rosbag reindex")
        # and through the command line: exit status 2, nothing on stdout
        rc, out, err = bag_report_subprocess(self.p("cut.bag"), "--json")
        self.assertEqual((rc, out), (2, ""))
        self.assertIn("truncated", err)
        self.assertFalse(os.path.exists(self.p("cut_report")))

    def test_not_a_bag(self):
        with open(self.p("junk.bag"), "w") as f:
            f.write("this is not a bag\n" * 100)
        self.assert_bad([self.p("junk.bag")], "junk.bag", "not a readable bag")

    def test_missing_state_topic(self):
        with rosbag.Bag(self.p("nostate.bag"), "w") as bag:
            bag.write("/run_info", run_info_msg(), rospy.Time(1))
            bag.write("/other", Float64(1.0), rospy.Time(1))
        err = self.assert_bad([self.p("nostate.bag")], "no state topic",
                              "trailer_msgs/CarTrailerState", "/other [std_msgs/Float64")

    def test_wrong_type(self):
        write_bag(self.p("wrong.bag"), *damped(0.4, 1.0), info=run_info_msg(),
                  state_as_float=True)
        self.assert_bad([self.p("wrong.bag")], "/state has type std_msgs/Float64",
                        "trailer_msgs/CarTrailerState")
        self.assert_bad([self.p("wrong.bag"), "--state-topic", "/state"],
                        "state topic /state has type std_msgs/Float64")
        self.assert_bad([self.p("wrong.bag"), "--state-topic", "/nope"],
                        "state topic /nope is missing")

    def test_missing_states_are_reported(self):
        from launch_configs import bag_io
        t, Y, psi1, psi2 = damped(0.4, 1.0)
        write_bag(self.p("whole.bag"), t, Y, psi1, psi2, info=run_info_msg())
        self.assertEqual([w for w in bag_io.read_run(self.p("whole.bag"))["warnings"]
                          if "gaps" in w], [])
        keep = np.ones(t.size, dtype=bool)
        keep[500:700] = False  # 200 states lost in one gap,
        keep[1000:1003] = False  # 3 in another
        write_bag(self.p("gaps.bag"), t[keep], Y[keep], psi1[keep], psi2[keep],
                  info=run_info_msg())
        w = [w for w in bag_io.read_run(self.p("gaps.bag"))["warnings"] if "gaps" in w]
        self.assertEqual(len(w), 1)
        self.assertIn("2 gaps in the state stamps, about 203 states missing at the 0.01 s", w[0])
        self.assertIn("the longest 2.01 s after t = 5.99 s", w[0])
        rc, out, err = bag_report(self.p("gaps.bag"), "--json", "--tool", self.fake)
        self.assertEqual(rc, 0, err)
        self.assertIn("about 203 states missing", err)

    def test_too_few_states(self):
        t = np.arange(0.0, 0.05, 0.01)
        write_bag(self.p("short.bag"), t, 0 * t, 0 * t, 0 * t, info=run_info_msg())
        self.assert_bad([self.p("short.bag")], "has 5 messages", "at least 20")

    def test_missing_run_info_is_named(self):
        write_bag(self.p("noinfo.bag"), *damped(0.4, 1.0), info=None)
        rc, out, err = bag_report(self.p("noinfo.bag"), "--json", "--tool", self.fake)
        self.assertEqual(rc, 0, err)
        self.assertIn("no run_info topic", err)
        self.assertIn("theory not computed", err)
        self.assertIsNone(json.loads(out)["theory_max_re"])
        # the parameters can be given instead
        rc, out, err = bag_report(self.p("noinfo.bag"), "--json", "--tool", self.fake,
                                  "--force", "--no-chart", "--params",
                                  os.path.join(DYNAMICS_CONFIG, "car_trailer_full.yaml"),
                                  "--speed", "-1", "--gains", "-0.6566,6.182,10")
        self.assertEqual(rc, 0, err)
        self.assertAlmostEqual(json.loads(out)["theory_max_re"], -0.4)

    def test_missing_file_and_directory(self):
        self.assert_bad([self.p("none.bag")], "none.bag: no such file")
        self.assert_bad([self.dir], "is a directory")

    # ------------------------------------------------------------ arguments, overwriting
    def test_bad_arguments(self):
        write_bag(self.p("a.bag"), *damped(0.4, 1.0), info=run_info_msg())
        self.assert_bad([self.p("a.bag"), "--gains", "1,2"], "--gains")
        self.assert_bad([self.p("a.bag"), "--speed", "0"], "--speed")
        self.assert_bad([self.p("a.bag"), "--speed", "nan"], "--speed")
        self.assert_bad([self.p("a.bag"), "--delay", "-1"], "--delay")
        self.assert_bad([self.p("a.bag"), "--chart-py", "1:0:5", "--chart-ppsi1", "0:1:5"],
                        "--chart-py")
        self.assert_bad([], "either one BAG or --batch")
        bad = self.p("bad_vehicle.yaml")
        with open(bad, "w") as f:
            yaml.safe_dump(dict(TABLE1, m1=-5.0), f)
        self.assert_bad([self.p("a.bag"), "--params", bad], "--params", "m1")

    def test_nothing_overwritten_without_force(self):
        write_bag(self.p("a.bag"), *damped(0.4, 1.0), info=run_info_msg())
        rc, _, err = bag_report(self.p("a.bag"), "--no-theory", "--out", self.p("r"))
        self.assertEqual(rc, 0, err)
        before = open(self.p("r/report.md")).read()
        with open(self.p("r/notes.txt"), "w") as f:
            f.write("mine")
        err = self.assert_bad([self.p("a.bag"), "--no-theory", "--out", self.p("r")],
                              "exists", "--force")
        self.assertEqual(open(self.p("r/report.md")).read(), before)
        self.assertTrue(os.path.exists(self.p("r/notes.txt")))
        rc, _, err = bag_report(self.p("a.bag"), "--no-theory", "--out", self.p("r"), "--force")
        self.assertEqual(rc, 0, err)
        self.assertFalse(os.path.exists(self.p("r/notes.txt")))

    # ------------------------------------------------------------------------ batch mode
    def test_batch(self):
        os.makedirs(self.p("bags"))
        # (P_Y, P_psi1) -> response; the stand-in theory says stable iff P_Y < 0
        cases = [((-0.6, 6.0), 0.4), ((-0.3, 4.0), 0.2), ((0.2, 6.0), -0.1), ((0.4, 3.0), -0.2)]
        for k, ((py, p1), rate) in enumerate(cases):
            t = np.arange(0.0, 25.0, 0.01)
            psi2 = 0.01 * np.exp(-rate * t) * np.cos(1.5 * t)
            write_bag(self.p("bags/run%d.bag" % k), t, 0.5 * psi2, 0 * t, psi2,
                      info=run_info_msg(gains=(py, p1, 10.0)))
        with open(self.p("bags/broken.bag"), "w") as f:
            f.write("garbage")
        rc, out, err = bag_report("--batch", self.p("bags"), "--out", self.p("batch"), "--json",
                                  "--tool", self.fake)
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        self.assertEqual(j["runs"], 4)
        self.assertEqual(j["skipped"], 1)
        self.assertIn("broken.bag", err)
        self.assertEqual(j["charts"][0]["agree"], 4)
        rows = open(self.p("batch/points.csv")).read().splitlines()[1:]
        verdicts = sorted((float(r.split(",")[2]), r.split(",")[7]) for r in rows)
        self.assertEqual([v for _, v in verdicts], ["stable", "stable", "unstable", "unstable"])
        self.assertTrue(os.path.isfile(self.p("batch/chart_0.png")))
        md = open(self.p("batch/batch.md")).read()
        self.assertIn("4 runs analysed, 1 skipped", md)
        self.assertIn("broken.bag", md)
        self.assert_bad(["--batch", self.p("bags"), "--out", self.p("batch"), "--no-theory"],
                        "exists")

    # ------------------------------------------------------------- paper 003 vehicle runs
    def test_vehicle_run(self):
        # equilibrium (v0, r0) = (-0.3, 0.4), perturbation at t = 1 s decaying at 1.7 1/s
        zeta, omega, tp = 1.7, 4.0, 1.0
        t = np.arange(0.0, 8.0, 0.001)
        e = np.where(t >= tp, np.exp(-zeta * (t - tp)), 0.0)
        v = -0.3 + 0.05 * e * np.cos(omega * (t - tp) + 0.5)
        r = 0.4 - 0.168 * e * np.cos(omega * (t - tp))
        veh = {"m": 1475.0, "I_z": 2400.0, "a": 1.206, "b": 1.434, "C_f": 121778.0,
               "C_r": 105810.0, "mu_f": 0.9, "mu_r": 1.0, "g": 9.81, "u": 15.0, "delta": 0.2,
               "tyre_model": "linear", "perturb": {"time": tp, "dr": -0.168}}
        info = RunInfo(scenario="vsc_understeer_linear", vehicle_file="/x/understeer.yaml",
                       git_revision="test", parameters_yaml=yaml.safe_dump({
                           "/vsc_plant": veh,
                           "/vsc_controller": {"k_v": -0.27, "k_r": 1.29, "tau": 0.2}}))
        with rosbag.Bag(self.p("vsc.bag"), "w") as bag:
            bag.write("/run_info", info, rospy.Time(1e-3))
            for k in range(t.size):
                m = VehicleState(v=v[k], r=r[k], beta=math.atan(v[k] / 15.0), u=15.0,
                                 delta=0.2, M_z=100.0 * (r[k] - 0.4))
                m.header.stamp = rospy.Time.from_sec(t[k])
                bag.write("/vsc/state", m, m.header.stamp)
        rc, out, err = bag_report(self.p("vsc.bag"), "--json", "--tool", self.fake,
                                  env={"FAKE_LOG": self.log})
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        self.assertEqual(j["kind"], "vehicle")
        self.assertEqual(j["verdict"], "stable")
        self.assertAlmostEqual(j["decay_rate"], zeta, delta=1e-3 * zeta)
        self.assertAlmostEqual(j["theory_max_re"], -0.4)
        call = json.loads(open(self.log).readline())
        self.assertEqual(call[:1], ["roots"])
        self.assertIn("--linear", call)
        self.assertEqual(call[call.index("--gains") + 1], "-0.27,1.29")
        self.assertEqual(float(call[call.index("--delay") + 1]), 0.2)
        self.assertEqual(float(call[call.index("--steer") + 1]), 0.2)
        self.assertTrue(os.path.isfile(self.p("vsc_report/time_histories.png")))

    # --------------------------------------------------------------- the real stability tool
    def test_real_trailer_stability_when_built(self):
        try:
            found = subprocess.run(["rosrun", "--prefix", "true", "trailer_control",
                                    "trailer_stability"], capture_output=True,
                                   timeout=30).returncode == 0
        except (OSError, subprocess.TimeoutExpired):
            found = False
        if not found:
            self.skipTest("trailer_stability is not built in this workspace")
        write_bag(self.p("run.bag"), *damped(0.4, 1.0), info=run_info_msg())
        rc, out, err = bag_report(self.p("run.bag"), "--json", "--no-chart")
        self.assertEqual(rc, 0, err)
        j = json.loads(out)
        self.assertTrue(math.isfinite(j["theory_max_re"]))
        self.assertIn(j["theory_verdict"], ("stable", "unstable"))


if __name__ == "__main__":
    import rosunit

    rosunit.unitrun("launch_configs", "test_bag_report", BagReportTest)
