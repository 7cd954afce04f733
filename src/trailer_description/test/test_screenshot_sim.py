#!/usr/bin/python3
"""rostest (test/screenshot_sim.test): rviz with rviz/car_trailer_full.rviz on a running plant.

The plant starts paused; once rviz is up (subscribed to driven_path and drawing), this node
runs it. It reverses without control from a small hitch angle. At --stop-at [s] of sim time
this node pauses the plant (trailer_plant/pause), lets rviz settle, grabs the screen and checks that
- the car and trailer are drawn and the trailer's long axis is turned by the paused state's
  hitch angle relative to the car's (within 2 degrees);
- in the 3D view (the area of rviz's background colour; the panels are left out) the driven
  path (green, as configured for DrivenPath) and the reference lane's centre line (yellow) and
  edges (white) are drawn, and the hitch-angle text (white) where viz_markers puts it: at
  (text_x, text_y) in base_link, found from the car blob's centre and the car's body geometry.
"""

import argparse
import math
import os
import shutil
import sys
import tempfile
import time
import unittest

import numpy
import rospkg
import rospy
import rostest
import yaml
from PIL import Image
from std_srvs.srv import SetBool
from trailer_msgs.msg import CarTrailerState

from trailer_description.screenshot import (VirtualRviz, axis_error, blob, count, material_rgb,
                                             render_area, wait_for_view)

PKG = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

ARGS = None


def text_window(car_centre, psi1):
    """(x, y, half width, half height) [px] of the window where viz_markers puts the hitch-angle
    text: (text_x, text_y) of base_link, from the car blob's centre (car_centre, px) and the car
    body's geometry, at yaw psi1 [rad]."""
    with open(os.path.join(PKG, "config", "visual_full.yaml")) as f:
        vis = yaml.safe_load(f)
    with open(os.path.join(rospkg.RosPack().get_path("trailer_dynamics"), "config",
                           "car_trailer_full.yaml")) as f:
        veh = yaml.safe_load(f)
    with open(os.path.join(PKG, "config", "viz_car_trailer_full.yaml")) as f:
        viz = yaml.safe_load(f)
    scale = 100.0  # rviz/car_trailer_full.rviz, TopDownOrtho
    body_cx = (veh["e_f"] + vis["body_front_overhang"] - veh["e_r"] -
               vis["body_rear_overhang"]) / 2.0  # car body centre ahead of C1 [m]
    c, s_ = math.cos(psi1), math.sin(psi1)
    dx, dy = viz["text_x"] - body_cx, viz["text_y"]
    tx = car_centre[0] + scale * (c * dx - s_ * dy)
    ty = car_centre[1] - scale * (s_ * dx + c * dy)
    return tx, ty, 200, int(0.6 * viz["text_height"] * scale)


class SimScreenshotTest(unittest.TestCase):

    def test_running_plant_is_drawn(self):
        rospy.init_node("test_screenshot_sim", anonymous=True)
        urdf = os.path.join(PKG, "urdf", "car_trailer_full.urdf")
        config = os.path.join(PKG, "rviz", "car_trailer_full.rviz")
        latest = {}
        rospy.Subscriber("state", CarTrailerState, lambda m: latest.update(s=m))
        tmp = tempfile.mkdtemp(prefix="trailer_screenshot_sim_")
        try:
            with VirtualRviz(config, log_dir=tmp) as v:
                error = wait_for_view(v.grab, v.alive, os.path.join(tmp, "probe.png"),
                                      "screenshot_rviz", "driven_path")
                self.assertIsNone(error, error)
                rospy.wait_for_service("trailer_plant/pause", timeout=10.0)
                pause = rospy.ServiceProxy("trailer_plant/pause", SetBool)
                self.assertTrue(pause(False).success)
                deadline = time.time() + 60.0
                while time.time() < deadline and not (
                        "s" in latest and latest["s"].header.stamp.to_sec() >= ARGS.stop_at):
                    time.sleep(0.02)
                self.assertIn("s", latest, "no state from the plant")
                self.assertTrue(pause(True).success)
                time.sleep(0.5)
                state = latest["s"]  # the last state before the pause
                time.sleep(4.0)       # rviz catches up with the paused tf and markers
                self.assertTrue(v.alive(), "rviz exited, see %s/rviz.log" % tmp)
                shot = os.path.join(tmp, "shot.png")
                v.grab(shot)
                if ARGS.out:
                    os.makedirs(os.path.dirname(os.path.abspath(ARGS.out)), exist_ok=True)
                    shutil.copyfile(shot, ARGS.out)
            img = numpy.asarray(Image.open(shot).convert("RGB"))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

        r0, r1, c0, c1 = render_area(img)
        self.assertGreater((r1 - r0) * (c1 - c0), 0.4 * img.shape[0] * img.shape[1])
        view = img[r0:r1, c0:c1]
        car = blob(view, material_rgb(urdf, "car_red"))
        trailer = blob(view, material_rgb(urdf, "trailer_blue"))
        path_px = count(view, (25, 255, 0))      # DrivenPath colour in the config
        lane_px = count(view, (255, 217, 0))     # centre line, viz_markers (1.0, 0.85, 0.0)
        white_px = count(view, (255, 255, 255), tol=20.0)
        sys.stderr.write("screenshot_sim: t %.2f s psi1 %.3f psi2 %.3f; car %d px axis %.2f deg, "
                         "trailer %d px axis %.2f deg; path %d px, lane %d px, white %d px; view %dx%d\n"
                         % (state.header.stamp.to_sec(), state.psi1, state.psi2, car[0],
                            math.degrees(car[2] or 0), trailer[0], math.degrees(trailer[2] or 0),
                            path_px, lane_px, white_px, c1 - c0, r1 - r0))
        self.assertIsNotNone(car[1], "car not drawn")
        self.assertIsNotNone(trailer[1], "trailer not drawn")
        self.assertGreater(abs(state.psi2), 0.2, "pick a later --stop-at: the trailer is straight")
        # Blob axes are modulo pi; the car's is psi1, the trailer's psi1 + psi2.
        self.assertLess(axis_error(car[2], state.psi1), math.radians(2.0))
        self.assertLess(axis_error(trailer[2], state.psi1 + state.psi2), math.radians(2.0))
        # Lines 0.05 m wide at 100 px/m: at least 3 px of exact colour across.
        # Path: at least 1 m in view (most of the 4 m driven lies under the car or beyond the
        # edge of the view).
        self.assertGreater(path_px, 1.0 * 100 * 3, "driven path not drawn")
        # Lane: the yellow centre line across at least half the view (the trailer covers
        # some), the two white edges across most of it.
        self.assertGreater(lane_px, 0.5 * (c1 - c0) * 3, "reference lane centre line not drawn")
        self.assertGreater(white_px, 2 * 0.8 * (c1 - c0) * 3, "lane edges not drawn")
        # Text: white pixels around (text_x, text_y) of base_link.
        tx, ty, half_w, half_h = text_window(car[1], state.psi1)
        window = view[max(0, int(ty) - half_h):int(ty) + half_h,
                      max(0, int(tx) - half_w):int(tx) + half_w]
        text_px = count(window, (255, 255, 255), tol=60.0)
        sys.stderr.write("screenshot_sim: text window at (%.0f, %.0f): %d px\n"
                         % (tx, ty, text_px))
        self.assertGreater(text_px, 300, "hitch-angle text not drawn beside the car")


def main():
    global ARGS
    ap = argparse.ArgumentParser()
    ap.add_argument("--stop-at", type=float, default=4.0)
    ap.add_argument("--out", default="")
    ARGS, _ = ap.parse_known_args([a for a in sys.argv[1:] if not a.startswith("__")])
    rostest.rosrun("trailer_description", "screenshot_sim", SimScreenshotTest, sys.argv)


if __name__ == "__main__":
    main()
