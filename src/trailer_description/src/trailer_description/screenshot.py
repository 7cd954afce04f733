"""rviz on a virtual X server, and the checks of its pictures.

Used by scripts/rviz_screenshot.py, this package's screenshot tests and launch_configs' rviz
test (lowest package that owns the model and its rviz configs).

- VirtualDisplay: an Xvfb on a display number Xvfb picks itself (-displayfd), so parallel runs
  do not collide; grab() writes a PNG of the screen (ImageMagick's import).
- VirtualRviz: VirtualDisplay + rviz with a config, through scripts/rviz_gl.py with software
  OpenGL (what software_gl:=true does in the launch files).
- Picture checks: material_rgb (URDF colour), blob (pixels of a colour: count, centre, long
  axis), count, render_area (rviz's 3D view), body_areas (the bodies' top-view areas from the
  YAML geometry), wait_for_view (rviz subscribed and drawing).
"""

import math
import os
import subprocess
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy
import yaml


def window_size(config):
    """(width, height) of the rviz config's main window."""
    with open(config) as f:
        cfg = yaml.safe_load(f)
    geo = cfg.get("Window Geometry", {})
    return int(geo.get("Width", 1280)), int(geo.get("Height", 720))


def stop(procs):
    """Terminates (then kills) the given processes, newest first."""
    for p in reversed(procs):
        if p.poll() is None:
            p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def grab(display, path):
    """PNG of the whole screen of X display `display` (ImageMagick's import)."""
    subprocess.run(["import", "-display", display, "-window", "root", path],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   timeout=30)


class VirtualDisplay:
    """An Xvfb (24-bit) on a display number it picks itself; use as a context manager."""

    def __init__(self, width=1280, height=720, log_dir=None):
        self.size = (width, height)
        self.log_dir = log_dir or tempfile.mkdtemp(prefix="xvfb_")
        self.display = None
        self.proc = None

    def __enter__(self):
        rfd, wfd = os.pipe()
        self.proc = subprocess.Popen(["Xvfb", "-displayfd", str(wfd), "-screen", "0",
                                      "%dx%dx24" % self.size, "-nolisten", "tcp"],
                                     pass_fds=(wfd,), stdout=subprocess.DEVNULL,
                                     stderr=open(os.path.join(self.log_dir, "xvfb.log"), "w"))
        os.close(wfd)
        with os.fdopen(rfd) as r:
            number = r.readline().strip()
        if not number.isdigit():
            stop([self.proc])
            raise RuntimeError("Xvfb did not report a display number (see %s/xvfb.log)"
                               % self.log_dir)
        self.display = ":" + number
        return self

    def env(self):
        """The environment with this display and software OpenGL (Xvfb has no other)."""
        return dict(os.environ, DISPLAY=self.display, LIBGL_ALWAYS_SOFTWARE="1")

    def grab(self, path):
        grab(self.display, path)

    def __exit__(self, *exc):
        stop([self.proc])
        return False


class VirtualRviz:
    """Xvfb + rviz with a config; use as a context manager. grab(path) writes a PNG."""

    def __init__(self, config, log_dir=None, rviz_name="screenshot_rviz"):
        self.config = config
        self.log_dir = log_dir or tempfile.mkdtemp(prefix="rviz_screenshot_")
        self.rviz_name = rviz_name
        self.xvfb = VirtualDisplay(*window_size(config), log_dir=self.log_dir)
        self.display = None
        self.rviz = None

    def __enter__(self):
        self.xvfb.__enter__()
        self.display = self.xvfb.display
        try:
            self.rviz = subprocess.Popen(
                ["rosrun", "trailer_description", "rviz_gl.py", "--software-gl", "true",
                 "rviz", "-d", self.config, "__name:=" + self.rviz_name], env=self.xvfb.env(),
                stdout=open(os.path.join(self.log_dir, "rviz.log"), "w"),
                stderr=subprocess.STDOUT)
        except Exception:
            self.xvfb.__exit__(None, None, None)
            raise
        return self

    def alive(self):
        return self.rviz is not None and self.rviz.poll() is None

    def grab(self, path):
        self.xvfb.grab(path)

    def __exit__(self, *exc):
        if self.rviz is not None:
            stop([self.rviz])
        self.xvfb.__exit__(None, None, None)
        return False


def material_rgb(urdf_path, name):
    """[r, g, b] (0..255) of the URDF's material `name`."""
    robot = ET.parse(urdf_path).getroot()
    for m in robot.findall("material"):
        if m.get("name") == name:
            return [float(c) * 255.0 for c in m.find("color").get("rgba").split()[:3]]
    raise KeyError(name)


def blob(img, rgb, tol=30.0):
    """Pixels within `tol` (per channel) of `rgb`: (count, centre (col, row), long-axis angle
    in the ground frame [rad, y up], in (-pi/2, pi/2])."""
    diff = numpy.abs(img.astype(numpy.float64) - numpy.array(rgb)[None, None, :])
    mask = numpy.all(diff <= tol, axis=2)
    rows, cols = numpy.nonzero(mask)
    n = len(rows)
    if n < 10:
        return n, None, None
    cx, cy = cols.mean(), rows.mean()
    # Second moments in ground axes (x = col, y = -row).
    dx, dy = cols - cx, -(rows - cy)
    sxx, syy, sxy = (dx * dx).mean(), (dy * dy).mean(), (dx * dy).mean()
    angle = 0.5 * math.atan2(2.0 * sxy, sxx - syy)
    return n, (cx, cy), angle


def count(img, rgb, tol=40.0):
    """Number of pixels within `tol` (per channel) of `rgb`."""
    diff = numpy.abs(img.astype(numpy.float64) - numpy.array(rgb)[None, None, :])
    return int(numpy.count_nonzero(numpy.all(diff <= tol, axis=2)))


def render_area(img, background=(48, 48, 48)):
    """(row0, row1, col0, col1) of the 3D view: the columns, then the rows, that are mostly of
    rviz's background colour (dark text in the panels has it too, but only here and there)."""
    mask = numpy.all(numpy.abs(img.astype(int) - numpy.array(background)) <= 2, axis=2)
    cols = numpy.nonzero(mask.mean(axis=0) > 0.3)[0]
    if len(cols) == 0:
        raise ValueError("no 3D view")
    c0, c1 = cols.min(), cols.max() + 1
    rows = numpy.nonzero(mask[:, c0:c1].mean(axis=1) > 0.3)[0]
    if len(rows) == 0:
        raise ValueError("no 3D view")
    return rows.min(), rows.max() + 1, c0, c1


def wrap(a):
    """Angle in (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


def axis_error(measured, expected):
    """|measured - expected| of two long axes, which are defined modulo pi [rad]."""
    return abs(wrap(2.0 * (measured - expected))) / 2.0


def body_areas(vehicle, visual, scale):
    """(car, trailer) body areas in a top view at `scale` [px/m] [px], from the vehicle YAML
    (e_f, e_r, l_2) and the visual YAML (overhangs, widths)."""
    v = {k: float(vehicle[k]) for k in ("e_f", "e_r", "l_2")}
    g = {k: float(visual[k]) for k in ("body_front_overhang", "body_rear_overhang", "body_width",
                                       "trailer_body_front", "trailer_body_rear",
                                       "trailer_body_width")}
    car_len = v["e_f"] + v["e_r"] + g["body_front_overhang"] + g["body_rear_overhang"]
    tr_len = g["trailer_body_front"] + v["l_2"] + g["trailer_body_rear"]
    return (car_len * g["body_width"] * scale ** 2,
            tr_len * g["trailer_body_width"] * scale ** 2)


def wait_for_view(grab_png, alive, probe, rviz_node, topic, timeout=45.0):
    """Until the rviz node `rviz_node` (a name ending) subscribes to `topic` and its 3D view
    covers 40 % of the screen. grab_png(path) grabs the screen, alive() tells whether rviz
    runs. Needs rospy.init_node. Returns an error message, or None when rviz is up."""
    import rosgraph
    import rospy
    from PIL import Image
    master = rosgraph.Master(rospy.get_name())
    topic = rospy.resolve_name(topic)
    deadline = time.time() + timeout
    while time.time() < deadline:
        if not alive():
            return "rviz exited"
        subs = dict(master.getSystemState()[1])
        if any(n.endswith(rviz_node) for n in subs.get(topic, [])):
            grab_png(probe)
            img = numpy.asarray(Image.open(probe).convert("RGB"))
            try:
                r0, r1, c0, c1 = render_area(img)
                if (r1 - r0) * (c1 - c0) > 0.4 * img.shape[0] * img.shape[1]:
                    return None
            except ValueError:  # no background pixel yet
                pass
        time.sleep(0.5)
    return "rviz did not come up within %g s" % timeout
