#!/usr/bin/python3
"""Screenshot of rviz on a virtual X server (Debian's xvfb + ImageMagick's import).

  rviz_screenshot.py --config rviz/car_trailer_full.rviz --out shot.png [--wait 10]
                     [--until-topic state --until-time 4.0]

Needs a running ROS master (the rviz displays read topics and tf from it). Starts its own Xvfb
on a display number that Xvfb picks itself (-displayfd), so parallel runs do not collide, with
the screen size of the config's "Window Geometry"; starts rviz there; waits; grabs the whole
screen; stops both (only the processes it started). With --until-topic/--until-time it waits
until a trailer_msgs/CarTrailerState on that topic has a stamp >= the given time [s] instead
of a fixed time. Exit status 0 on success, 1 when rviz or the grab failed, 2 on bad arguments.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import yaml


def window_size(config):
    """(width, height) of the config's main window."""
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


class VirtualDisplay:
    """An Xvfb on a display number it picks itself; use as a context manager."""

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
        return dict(os.environ, DISPLAY=self.display, LIBGL_ALWAYS_SOFTWARE="1")

    def grab(self, path):
        """PNG of the whole screen (ImageMagick's import)."""
        subprocess.run(["import", "-display", self.display, "-window", "root", path],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       timeout=30)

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
                ["rviz", "-d", self.config, "__name:=" + self.rviz_name], env=self.xvfb.env(),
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


def wait_for_state_time(topic, t_min, timeout):
    import rospy
    from trailer_msgs.msg import CarTrailerState
    rospy.init_node("rviz_screenshot_wait", anonymous=True, disable_signals=True)
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            msg = rospy.wait_for_message(topic, CarTrailerState, timeout=1.0)
        except rospy.ROSException:
            continue
        if msg.header.stamp.to_sec() >= t_min:
            return True
    return False


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", required=True, help="rviz config file")
    ap.add_argument("--out", required=True, help="PNG to write")
    ap.add_argument("--wait", type=float, default=10.0, help="seconds before the grab")
    ap.add_argument("--until-topic", help="CarTrailerState topic to wait on")
    ap.add_argument("--until-time", type=float, help="state stamp to wait for [s]")
    ap.add_argument("--timeout", type=float, default=120.0, help="for --until-topic [s]")
    args = ap.parse_args(argv)
    if not os.path.isfile(args.config):
        ap.error("--config: no such file: %s" % args.config)
    if (args.until_topic is None) != (args.until_time is None):
        ap.error("--until-topic and --until-time go together")
    if args.wait < 0 or args.wait != args.wait:
        ap.error("--wait must be >= 0")
    with VirtualRviz(args.config) as v:
        sys.stderr.write("rviz_screenshot: rviz on %s\n" % v.display)
        time.sleep(args.wait)
        if args.until_topic and not wait_for_state_time(args.until_topic, args.until_time,
                                                        args.timeout):
            sys.stderr.write("rviz_screenshot: no state with stamp >= %g on %s\n"
                             % (args.until_time, args.until_topic))
            return 1
        if not v.alive():
            sys.stderr.write("rviz_screenshot: rviz exited, see %s/rviz.log\n" % v.log_dir)
            return 1
        v.grab(args.out)
    sys.stderr.write("rviz_screenshot: wrote %s\n" % args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
