#!/usr/bin/python3
"""Screenshot test: rviz with the package's config under Xvfb draws the car and the trailer.

Started by test/screenshot.test (robot_description, joint_state_publisher at fixed angles,
robot_state_publisher, odom -> base_link at the origin). Through scripts/rviz_screenshot.py this node
starts its own Xvfb (a free display chosen by Xvfb itself through -displayfd, so parallel runs
do not collide) and rviz with rviz/<vehicle>.rviz, grabs the screen with ImageMagick's
`import -window root`, and checks the picture against the geometry, which it computes from the vehicle and visual YAML (not from the
URDF): the view is TopDownOrtho at `Scale` pixels per metre, x to the right and y up.

- pixels in the car's colour (material car_red) cover the car body's area, and those in the
  trailer's colour (trailer_blue) the trailer body's area (within 8 %);
- the trailer blob's long axis is turned by the hitch angle the joint state publisher holds
  (robot_state_publisher moved the model), the car's is not turned;
- the offset from the car blob's centre to the trailer blob's centre equals the one from the
  geometry (hitch b behind C1, C2 l_c behind the hitch, the bodies' extents), within 3 pixels.
The PNG is kept as a test artifact (argument --out).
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
import yaml
from PIL import Image

PKG = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
from trailer_description.screenshot import (VirtualRviz, blob, body_areas, material_rgb,
                                             window_size)

ARGS = None


def load_yaml(path):
    with open(path) as f:
        return {k: v for k, v in yaml.safe_load(f).items()}


def rviz_view(config):
    with open(config) as f:
        cfg = yaml.safe_load(f)
    view = cfg["Visualization Manager"]["Views"]["Current"]
    assert view["Class"] == "rviz/TopDownOrtho", "the test expects a TopDownOrtho view"
    assert float(view["Angle"]) == 0.0, "the test expects Angle 0 (x right, y up)"
    return (float(view["Scale"]),) + window_size(config)


class ScreenshotTest(unittest.TestCase):

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="trailer_screenshot_")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_model_is_drawn(self):
        vehicle = load_yaml(ARGS.vehicle_yaml)
        visual = load_yaml(ARGS.visual_yaml)
        scale, width, height = rviz_view(ARGS.rviz_config)
        car_rgb = material_rgb(ARGS.urdf, "car_red")
        trailer_rgb = material_rgb(ARGS.urdf, "trailer_blue")

        # Expected picture, from the YAML geometry.
        e_f, e_r, b, l_c, l_2 = (float(vehicle[k]) for k in ("e_f", "e_r", "b", "l_c", "l_2"))
        psi2 = ARGS.hitch_angle
        car_cx = (e_f + visual["body_front_overhang"] - e_r - visual["body_rear_overhang"]) / 2
        tr_cx = (visual["trailer_body_front"] - l_2 - visual["trailer_body_rear"]) / 2  # from C2
        r = tr_cx - l_c  # trailer body centre, from the hitch, along the trailer axis
        trailer_centre = (-b + r * math.cos(psi2), r * math.sin(psi2))
        car_area, trailer_area = body_areas(vehicle, visual, scale)
        offset = ((trailer_centre[0] - car_cx) * scale, trailer_centre[1] * scale)

        # rviz needs a few seconds under software GL; wait until both bodies are drawn and the
        # picture has settled (two equal analyses in a row).
        shot = os.path.join(self.tmp, "shot.png")
        previous, result = None, None
        with VirtualRviz(ARGS.rviz_config, log_dir=self.tmp) as v:
            deadline = time.time() + ARGS.timeout
            while time.time() < deadline:
                time.sleep(1.0)
                self.assertTrue(v.alive(), "rviz exited early, see its log")
                v.grab(shot)
                img = numpy.asarray(Image.open(shot).convert("RGB"))
                car = blob(img, car_rgb)
                trailer = blob(img, trailer_rgb)
                current = (car[0], trailer[0])
                if car[1] is not None and trailer[1] is not None and current == previous:
                    result = (img, car, trailer)
                    break
                previous = current
        if ARGS.out:
            os.makedirs(os.path.dirname(os.path.abspath(ARGS.out)), exist_ok=True)
            shutil.copyfile(shot, ARGS.out)
        self.assertIsNotNone(result, "rviz did not draw the car (%d px) and the trailer (%d px) "
                                     "within %g s" % (previous[0] if previous else 0,
                                                      previous[1] if previous else 0,
                                                      ARGS.timeout))
        img, car, trailer = result
        self.assertEqual(img.shape[:2], (height, width))
        sys.stderr.write("screenshot: car %d px (expected %.0f), axis %.2f deg; trailer %d px "
                         "(expected %.0f), axis %.2f deg (expected %.2f); offset (%.1f, %.1f) px "
                         "(expected (%.1f, %.1f))\n"
                         % (car[0], car_area, math.degrees(car[2]), trailer[0], trailer_area,
                            math.degrees(trailer[2]), math.degrees(psi2),
                            trailer[1][0] - car[1][0], car[1][1] - trailer[1][1],
                            offset[0], offset[1]))

        # Areas (the bodies are not occluded in a top view: wheels, axes and the drawbar sit
        # lower; only the bodies' edge pixels are antialiased).
        self.assertAlmostEqual(car[0] / car_area, 1.0, delta=0.08,
                               msg="car: %d px, expected %.0f" % (car[0], car_area))
        self.assertAlmostEqual(trailer[0] / trailer_area, 1.0, delta=0.08,
                               msg="trailer: %d px, expected %.0f" % (trailer[0], trailer_area))
        # Orientation: the car is not turned, the trailer by the hitch angle.
        self.assertLess(abs(car[2]), math.radians(1.0))
        self.assertAlmostEqual(trailer[2], psi2, delta=math.radians(1.5))
        # Relative placement of the two bodies (pixels; image rows grow downwards).
        dcol = trailer[1][0] - car[1][0]
        drow = -(trailer[1][1] - car[1][1])
        self.assertAlmostEqual(dcol, offset[0], delta=3.0, msg="trailer offset along x [px]")
        self.assertAlmostEqual(drow, offset[1], delta=3.0, msg="trailer offset along y [px]")


def main():
    global ARGS
    ap = argparse.ArgumentParser()
    ap.add_argument("--vehicle", default="car_trailer_full")
    ap.add_argument("--hitch-angle", type=float, default=0.3,
                    help="the angle display.launch holds the hitch at [rad]")
    ap.add_argument("--timeout", type=float, default=45.0)
    ap.add_argument("--out", default="")
    args, _ = ap.parse_known_args([a for a in sys.argv[1:] if not a.startswith("__")])
    import rospkg
    dyn = rospkg.RosPack().get_path("trailer_dynamics")
    visual = {"car_trailer_full": "visual_full.yaml", "rig_1to10": "visual_rig.yaml"}
    args.vehicle_yaml = os.path.join(dyn, "config", args.vehicle + ".yaml")
    args.visual_yaml = os.path.join(PKG, "config", visual[args.vehicle])
    args.urdf = os.path.join(PKG, "urdf", args.vehicle + ".urdf")
    args.rviz_config = os.path.join(PKG, "rviz", args.vehicle + ".rviz")
    ARGS = args
    import rostest
    rostest.rosrun("trailer_description", "screenshot_" + args.vehicle, ScreenshotTest,
                   sys.argv)


if __name__ == "__main__":
    main()
