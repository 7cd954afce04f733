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
import sys
import time

from trailer_description.screenshot import VirtualRviz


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
