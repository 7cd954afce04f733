#!/usr/bin/python3
"""rostest (test/rviz_sim.test): `roslaunch launch_configs sim.launch rviz:=true` on a machine
without hardware OpenGL, as a new user runs it.

This node starts a fresh Xvfb (a display number Xvfb picks itself, -displayfd) and then
`roslaunch launch_configs sim.launch rviz:=true [software_gl:=...]` against the rostest's own
master (an OS-chosen port), in a clean environment: the ROS variables, PATH, HOME and the
locale, DISPLAY, no LIBGL_ALWAYS_SOFTWARE and no other Mesa variable (--indirect adds
LIBGL_ALWAYS_INDIRECT=1, the old advice for remote X that most X servers refuse: a remote
desktop).

--expect draws: rviz comes up (subscribed to driven_path, its 3D view drawn), its process has
LIBGL_ALWAYS_SOFTWARE=1 (auto fell back: Xvfb has only llvmpipe) and, for auto, the wrapper
said so exactly once. The plant runs; this node pauses it, lets rviz settle and grabs the
screen: the car and trailer bodies (URDF colours) cover their areas from the YAML geometry at
the view's scale (within 8 %), their long axes lie at psi1 and psi1 + psi2 of the paused state
(within 2 degrees), and the reference lane's white edges cross the view (viz_markers). rviz is still the same running process at the
end (at least --stay s after it came up), and roslaunch reported no death.
--expect dies: rviz dies, roslaunch reports it, and the wrapper's one line names the cause and
software_gl:=true.
"""

import argparse
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import xmlrpc.client

import numpy
import rosgraph
import rospkg
import rospy
import rostest
import yaml
from PIL import Image
from std_srvs.srv import SetBool
from trailer_msgs.msg import CarTrailerState

from trailer_description.screenshot import (VirtualDisplay, axis_error, blob, body_areas, count,
                                             material_rgb, render_area, stop, wait_for_view,
                                             window_size)

ARGS = None
KEEP = ("PATH", "HOME", "USER", "LOGNAME", "LANG", "LANGUAGE", "TMPDIR", "CMAKE_PREFIX_PATH",
        "LD_LIBRARY_PATH", "PYTHONPATH", "PKG_CONFIG_PATH", "PYTHONNOUSERSITE")


def clean_env(display, ros_home):
    """What a user's shell has after sourcing setup.bash, with this display."""
    env = {k: v for k, v in os.environ.items()
           if k in KEEP or k.startswith("ROS_") or k.startswith("LC_")}
    env.update(DISPLAY=display, ROS_HOME=ros_home, ROS_LOG_DIR=os.path.join(ros_home, "log"))
    if ARGS.indirect:
        env["LIBGL_ALWAYS_INDIRECT"] = "1"
    return env


def node_pid(name):
    """pid of the node `name` (from its own XML-RPC API), or None."""
    try:
        uri = rosgraph.Master(rospy.get_name()).lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())
        return pid if code == 1 else None
    except Exception:  # not registered (yet), or gone
        return None


def process_env(pid):
    with open("/proc/%d/environ" % pid, "rb") as f:
        return dict(kv.split("=", 1) for kv in f.read().decode(errors="replace").split("\0")
                    if "=" in kv)


def running(pid):
    try:
        with open("/proc/%d/stat" % pid) as f:
            return f.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except OSError:
        return False


class RvizSimTest(unittest.TestCase):

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="launch_configs_rviz_sim_")
        self.log = os.path.join(self.tmp, "roslaunch.log")
        self.launch = None

    def tearDown(self):
        if self.launch is not None and self.launch.poll() is None:
            self.launch.send_signal(signal.SIGINT)  # roslaunch stops its nodes
            try:
                self.launch.wait(timeout=40)
            except subprocess.TimeoutExpired:
                stop([self.launch])
        if os.path.exists(self.log):
            with open(self.log, errors="replace") as f:
                sys.stderr.write("---- roslaunch output (tail) ----\n%s\n" % f.read()[-4000:])
        shutil.rmtree(self.tmp, ignore_errors=True)

    def output(self):
        with open(self.log, errors="replace") as f:
            return f.read()

    def start_sim(self, display):
        env = clean_env(display, os.path.join(self.tmp, "ros_home"))
        self.assertNotIn("LIBGL_ALWAYS_SOFTWARE", env)
        cmd = [shutil.which("roslaunch", path=env["PATH"]), "launch_configs", "sim.launch",
               "rviz:=true", "duration:=0", "real_time_factor:=1"]
        if ARGS.software_gl:
            cmd.append("software_gl:=" + ARGS.software_gl)
        sys.stderr.write("rviz_sim: DISPLAY=%s %s\n" % (display, " ".join(cmd)))
        self.launch = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL,
                                       stdout=open(self.log, "w"), stderr=subprocess.STDOUT)

    def test_sim_with_rviz(self):
        rospy.init_node("test_rviz_sim", anonymous=True)
        pkg = rospkg.RosPack()
        desc = pkg.get_path("trailer_description")
        config = os.path.join(desc, "rviz", "car_trailer_full.rviz")
        latest = {}
        rospy.Subscriber("state", CarTrailerState, lambda m: latest.update(s=m))
        with VirtualDisplay(*window_size(config), log_dir=self.tmp) as xvfb:
            self.start_sim(xvfb.display)
            if ARGS.expect == "dies":
                return self.check_death()
            error = wait_for_view(xvfb.grab, lambda: self.launch.poll() is None and
                                  "process has died" not in self.output(),
                                  os.path.join(self.tmp, "probe.png"), "/rviz", "driven_path",
                                  timeout=90.0)
            self.assertIsNone(error, error)
            up = time.time()
            pid = node_pid("/rviz")
            self.assertIsNotNone(pid, "no pid from /rviz")
            self.assertEqual(process_env(pid).get("LIBGL_ALWAYS_SOFTWARE"), "1")
            if ARGS.indirect:
                self.assertNotIn("LIBGL_ALWAYS_INDIRECT", process_env(pid))
            said = [ln for ln in self.output().splitlines() if ln.startswith("rviz_gl:")]
            sys.stderr.write("rviz_sim: rviz up (pid %d, LIBGL_ALWAYS_SOFTWARE=1); wrapper: %s\n"
                             % (pid, said))
            if ARGS.software_gl in ("", "auto"):
                self.assertEqual(len(said), 1, said)
                self.assertIn("software OpenGL", said[0])
            else:
                self.assertEqual(said, [])

            # The plant runs (run_info started it); pause it, let rviz catch up, grab.
            rospy.wait_for_service("trailer_plant/pause", timeout=30.0)
            deadline = time.time() + 60.0
            while time.time() < deadline and not (
                    "s" in latest and latest["s"].header.stamp.to_sec() >= 3.0):
                time.sleep(0.05)
            self.assertIn("s", latest, "no state from the plant")
            pause = rospy.ServiceProxy("trailer_plant/pause", SetBool)
            self.assertTrue(pause(True).success)
            time.sleep(0.5)
            state = latest["s"]
            time.sleep(max(4.0, ARGS.stay - (time.time() - up)))
            shot = os.path.join(self.tmp, "shot.png")
            xvfb.grab(shot)
            if ARGS.out:
                os.makedirs(os.path.dirname(os.path.abspath(ARGS.out)), exist_ok=True)
                shutil.copyfile(shot, ARGS.out)
            # rviz stayed up: the same process, still registered, no death reported.
            self.assertTrue(running(pid), "rviz (pid %d) is gone" % pid)
            self.assertEqual(node_pid("/rviz"), pid)
            self.assertIsNone(self.launch.poll(), "roslaunch ended")
            self.assertNotIn("process has died", self.output())
            self.assertGreaterEqual(time.time() - up, ARGS.stay)
        self.check_picture(shot, state, desc, pkg.get_path("trailer_dynamics"), config)

    def check_death(self):
        deadline = time.time() + 90.0
        while time.time() < deadline and "process has died" not in self.output():
            time.sleep(0.5)
        out = self.output()
        died = [ln for ln in out.splitlines() if "process has died" in ln]
        self.assertEqual(len(died), 1, "rviz did not die (or more died): %s" % died)
        self.assertIn("rviz", died[0])
        said = [ln for ln in out.splitlines() if ln.startswith("rviz_gl:")]
        self.assertEqual(len(said), 1, said)
        self.assertIn("rviz died", said[0])
        self.assertIn("software_gl:=true", said[0])
        sys.stderr.write("rviz_sim: %s\nrviz_sim: %s\n" % (died[0].strip(), said[0]))

    def check_picture(self, shot, state, desc, dyn, config):
        img = numpy.asarray(Image.open(shot).convert("RGB"))
        r0, r1, c0, c1 = render_area(img)
        self.assertGreater((r1 - r0) * (c1 - c0), 0.4 * img.shape[0] * img.shape[1])
        view = img[r0:r1, c0:c1]
        urdf = os.path.join(desc, "urdf", "car_trailer_full.urdf")
        car = blob(view, material_rgb(urdf, "car_red"))
        trailer = blob(view, material_rgb(urdf, "trailer_blue"))
        white_px = count(view, (255, 255, 255), tol=20.0)  # lane edges (and the text)
        with open(os.path.join(dyn, "config", "car_trailer_full.yaml")) as f:
            vehicle = yaml.safe_load(f)
        with open(os.path.join(desc, "config", "visual_full.yaml")) as f:
            visual = yaml.safe_load(f)
        with open(config) as f:
            scale = float(yaml.safe_load(f)["Visualization Manager"]["Views"]["Current"]["Scale"])
        car_area, trailer_area = body_areas(vehicle, visual, scale)
        sys.stderr.write("rviz_sim: t %.2f s psi1 %.3f psi2 %.3f; car %d px (expected %.0f) axis "
                         "%.2f deg, trailer %d px (expected %.0f) axis %.2f deg; white %d px\n"
                         % (state.header.stamp.to_sec(), state.psi1, state.psi2, car[0],
                            car_area, math.degrees(car[2] or 0), trailer[0], trailer_area,
                            math.degrees(trailer[2] or 0), white_px))
        self.assertIsNotNone(car[1], "car not drawn")
        self.assertIsNotNone(trailer[1], "trailer not drawn")
        self.assertAlmostEqual(car[0] / car_area, 1.0, delta=0.08)
        self.assertAlmostEqual(trailer[0] / trailer_area, 1.0, delta=0.08)
        self.assertLess(axis_error(car[2], state.psi1), math.radians(2.0))
        self.assertLess(axis_error(trailer[2], state.psi1 + state.psi2), math.radians(2.0))
        # viz_markers' lane edges (white, 0.05 m wide at 100 px/m) across most of the view.
        self.assertGreater(white_px, 2 * 0.8 * (c1 - c0) * 3, "lane edges not drawn")


def main():
    global ARGS
    ap = argparse.ArgumentParser()
    ap.add_argument("--software-gl", default="", help="empty: sim.launch's default")
    ap.add_argument("--indirect", choices=("true", "false"), default="false",
                    help="true: LIBGL_ALWAYS_INDIRECT=1 in the environment")
    ap.add_argument("--expect", choices=("draws", "dies"), default="draws")
    ap.add_argument("--stay", type=float, default=15.0,
                    help="rviz must run at least this long after coming up [s]")
    ap.add_argument("--out", default="", help="PNG of the screen (expect draws)")
    ARGS, _ = ap.parse_known_args([a for a in sys.argv[1:] if not a.startswith("__")])
    ARGS.indirect = ARGS.indirect == "true"
    rostest.rosrun("launch_configs", "rviz_sim", RvizSimTest, sys.argv)


if __name__ == "__main__":
    main()
