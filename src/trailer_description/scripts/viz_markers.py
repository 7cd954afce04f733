#!/usr/bin/python3
"""rviz helpers for the car-trailer: the driven path, the reference lane, a hitch-angle text.

Subscribes
  state           trailer_msgs/CarTrailerState  (plant or rig driver)
  reference_path  nav_msgs/Path (latched)       the controller's reference over the run
                  (trailer_control/trailer_controller publishes it at its first state)
Publishes
  driven_path   nav_msgs/Path                  C1 of the car in ~frame_id (odom)
  trailer_path  nav_msgs/Path                  the trailer axle T in ~frame_id, with b, l_c,
                l_2 read from robot_description (the hitch_joint, trailer_joint and
                trailer_axle_joint origins); not published without robot_description
  viz_markers   visualization_msgs/MarkerArray ns "lane" (ids 0 left edge, 1 centre line,
                2 right edge) in ~frame_id; ns "hitch_angle" (id 0, text beside the car at
                (~text_x, ~text_y, ~text_z) in ~text_frame, red once jackknifed)

The lane's centre line is the controller's reference_path: its poses are the reference Y_ref at
the X where the car is when it passes (so the lane is drawn where the controller steers to),
continued straight beyond the first and the last pose. Until a reference_path arrives (no
controller, e.g. next to the rig with another controller) it is the straight line Y = ~Y_ref.
The lane change itself is computed once, in the controller (trailer_control/control_law.h).

Private parameters (validated at start; a bad value stops the node with a message naming it)
  ~Y_ref         0.0    centre of the straight lane drawn without a reference_path [m]
  ~lane_width    3.5    distance between the lane edges [m]
  ~lane_length   100.0  length of the drawn lane, centred near the car [m]
  ~line_width    0.05   width of the lane lines and the path [m]
  ~path_spacing  0.05   minimum distance between stored path points [m]
  ~max_path_points 20000  oldest points are dropped beyond this
  ~text_height   0.5    height of the hitch-angle text [m]
  ~text_x, ~text_y 0.0, 2.5  text position in ~text_frame (beside the car, so that a top
                        view does not hide the model under it) [m]
  ~text_z        2.0    height of the text above the ground [m]
  ~publish_period 0.1   minimum state-time between two publications [s]
  ~frame_id      odom   ground frame
  ~text_frame    base_link

dynamic_reconfigure (cfg/VizMarkers.cfg): Y_ref, lane_width, text_height, path_spacing and
clear_path (clears the driven path and resets itself); seeded with the loaded values, checked
like the parameters, applied at the next state message.

Times are the state's stamps (sim time under the plant), so output is deterministic. A state
with a non-finite field is dropped with a throttled warning; a stamp that goes backwards (a
reset or a restarted plant) clears the path.
"""


import bisect
import math

# ROS-free part (tested without a master) -----------------------------------------------------


class ParamError(ValueError):
    pass


PARAM_SPECS = (
    # name, default, check, allowed (text)
    ("Y_ref", 0.0, lambda v: True, "finite"),
    ("lane_width", 3.5, lambda v: v > 0.0, "finite, > 0"),
    ("lane_length", 100.0, lambda v: v > 0.0, "finite, > 0"),
    ("line_width", 0.05, lambda v: v > 0.0, "finite, > 0"),
    ("path_spacing", 0.05, lambda v: v >= 0.0, "finite, >= 0"),
    ("max_path_points", 20000, lambda v: v >= 2 and v == int(v), "integer >= 2"),
    ("text_height", 0.5, lambda v: v > 0.0, "finite, > 0"),
    ("text_x", 0.0, lambda v: True, "finite"),
    ("text_y", 2.5, lambda v: True, "finite"),
    ("text_z", 2.0, lambda v: True, "finite"),
    ("publish_period", 0.1, lambda v: v >= 0.0, "finite, >= 0"),
)
STRING_PARAMS = (("frame_id", "odom"), ("text_frame", "base_link"))


def reference_points(path_msg):
    """[(t, X, Y)] of a nav_msgs/Path's poses (t [s] their stamps); a non-finite pose raises
    ParamError (the path is then ignored)."""
    pts = []
    for ps in path_msg.poses:
        t, x, y = ps.header.stamp.to_sec(), ps.pose.position.x, ps.pose.position.y
        if not all(math.isfinite(v) for v in (t, x, y)):
            raise ParamError("reference_path: non-finite pose (t, X, Y) = (%r, %r, %r)"
                             % (t, x, y))
        pts.append((t, x, y))
    return pts


def _interp(q, qs, ys):
    """Piecewise-linear y(q) through (qs, ys) (qs increasing), constant beyond the ends."""
    if q <= qs[0]:
        return ys[0]
    if q >= qs[-1]:
        return ys[-1]
    i = bisect.bisect_right(qs, q)
    w = (q - qs[i - 1]) / (qs[i] - qs[i - 1])
    return ys[i - 1] + w * (ys[i] - ys[i - 1])


def reference_polyline(points, x0, x1, t_now):
    """[(X, Y)] of the lane's centre over [x0, x1] from the reference points [(t, X, Y)]: the
    points inside (x0, x1) and the ends, Y(X) piecewise linear and constant beyond the first and
    the last point. When the points do not move along X (standstill), the line is straight at
    the reference of time t_now."""
    xs_sorted = sorted(points, key=lambda p: p[1])
    xs = [p[1] for p in xs_sorted]
    if xs[-1] - xs[0] <= 1e-9:
        by_t = sorted(points)
        y = _interp(t_now, [p[0] for p in by_t], [p[2] for p in by_t])
        return [(x0, y), (x1, y)]
    ys = [p[2] for p in xs_sorted]
    inner = [(x, y) for x, y in zip(xs, ys) if x0 < x < x1]
    return [(x0, _interp(x0, xs, ys))] + inner + [(x1, _interp(x1, xs, ys))]


def validate_params(raw):
    """Returns a dict of checked values; raises ParamError naming the key, value and range."""
    out = {}
    for name, default, ok, allowed in PARAM_SPECS:
        value = raw.get(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamError("~%s = %r is not a number (allowed: %s)" % (name, value, allowed))
        value = float(value)
        if not math.isfinite(value) or not ok(value):
            raise ParamError("~%s = %r is out of range (allowed: %s)" % (name, value, allowed))
        out[name] = int(value) if name == "max_path_points" else value
    for name, default in STRING_PARAMS:
        value = raw.get(name, default)
        if not isinstance(value, str) or not value:
            raise ParamError("~%s = %r must be a non-empty frame name" % (name, value))
        out[name] = value
    return out


def urdf_trailer_geometry(xml_text):
    """(b, l_c, l_2) [m] from the URDF's joint origins (doc/architecture.md, "URDF
    structure"); raises ParamError naming a missing joint or a bad origin."""
    import xml.etree.ElementTree as ET
    try:
        robot = ET.fromstring(xml_text)
    except ET.ParseError as e:
        raise ParamError("robot_description is not valid XML: %s" % e)
    origins = {}
    for j in robot.findall("joint"):
        o = j.find("origin")
        origins[j.get("name")] = o.get("xyz", "0 0 0") if o is not None else "0 0 0"
    out = []
    for name in ("hitch_joint", "trailer_joint", "trailer_axle_joint"):
        if name not in origins:
            raise ParamError("robot_description has no joint '%s'" % name)
        try:
            x = float(origins[name].split()[0])
        except (ValueError, IndexError):
            raise ParamError("joint '%s': bad origin xyz=%r" % (name, origins[name]))
        if not math.isfinite(x) or x >= 0.0:
            raise ParamError("joint '%s': origin x = %r, expected < 0 (behind its parent)"
                             % (name, x))
        out.append(-x)
    return tuple(out)


STATE_FIELDS = ("X", "Y", "psi1", "psi2", "sigma1", "sigma2", "sigma3", "delta", "V")


RECONFIGURABLE = ("Y_ref", "lane_width", "text_height", "path_spacing")


def apply_reconfigure(params, config):
    """New parameter dict with the reconfigurable keys of `config` (validated like the start
    parameters; raises ParamError and leaves `params` unchanged on a bad value)."""
    merged = dict(params)
    for key in RECONFIGURABLE:
        if key in config:
            merged[key] = config[key]
    return validate_params(merged)


def state_is_finite(state):
    return all(math.isfinite(getattr(state, f)) for f in STATE_FIELDS)


class PathAccumulator:
    """Decimated, bounded history of (t, X, Y, psi1)."""

    def __init__(self, spacing, max_points):
        self.spacing = spacing
        self.max_points = max_points
        self.points = []

    def add(self, t, x, y, psi1):
        """Adds a point; returns True if the stored path changed. A time step back clears it."""
        if self.points and t < self.points[-1][0]:
            self.points = []
        if self.points:
            _, lx, ly, _ = self.points[-1]
            if math.hypot(x - lx, y - ly) < self.spacing:
                return False
        self.points.append((t, x, y, psi1))
        if len(self.points) > self.max_points:
            del self.points[: len(self.points) - self.max_points]
        return True


def lane_span(x, length):
    """[x0, x1] of the drawn lane: `length` long, its centre snapped to length/4 near x (the
    car is always at least length/4 from either end)."""
    step = length / 4.0
    centre = round(x / step) * step
    return centre - length / 2.0, centre + length / 2.0


def hitch_text(psi2, jackknifed):
    text = "hitch %+.1f deg" % math.degrees(psi2)
    return text + "  JACKKNIFED" if jackknifed else text



# ROS node -------------------------------------------------------------------------------------


def read_params():
    """The validated private parameters; a bad one stops the node (exit 2) naming it."""
    import rospy

    raw = {}
    for name, default, _, _ in PARAM_SPECS:
        raw[name] = rospy.get_param("~" + name, default)
    for name, default in STRING_PARAMS:
        raw[name] = rospy.get_param("~" + name, default)
    try:
        return validate_params(raw)
    except ParamError as e:
        rospy.logfatal("viz_markers: %s", e)
        raise SystemExit(2)


def read_trailer_geometry():
    """(b, l_c, l_2) from robot_description, or None (then no trailer_path)."""
    import rospy

    if not rospy.has_param("robot_description"):
        rospy.logwarn("viz_markers: no robot_description, so no trailer_path")
        return None
    try:
        return urdf_trailer_geometry(rospy.get_param("robot_description"))
    except ParamError as e:
        rospy.logwarn("viz_markers: no trailer_path: %s", e)
        return None


def line_marker(frame_id, marker_id, points, width, color):
    from geometry_msgs.msg import Point
    from visualization_msgs.msg import Marker

    m = Marker()
    m.header.frame_id = frame_id
    m.ns = "lane"
    m.id = marker_id
    m.type = Marker.LINE_STRIP
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x = width
    m.color = color
    m.points = [Point(x, y, 0.0) for x, y in points]
    return m


def rgba(r, g, b, a=1.0):
    from std_msgs.msg import ColorRGBA

    return ColorRGBA(r, g, b, a)


def lane_markers(p, centre):
    """Left edge, centre line, right edge (ids 0, 1, 2) along the centre polyline."""
    half = p["lane_width"] / 2.0
    white, yellow = rgba(1.0, 1.0, 1.0), rgba(1.0, 0.85, 0.0)
    return [line_marker(p["frame_id"], i, [(x, y + dy) for x, y in centre], p["line_width"], c)
            for i, (dy, c) in enumerate(((half, white), (0.0, yellow), (-half, white)))]


def text_marker(p, state):
    from visualization_msgs.msg import Marker

    m = Marker()
    m.header.frame_id = p["text_frame"]
    m.ns = "hitch_angle"
    m.id = 0
    m.type = Marker.TEXT_VIEW_FACING
    m.action = Marker.ADD
    m.frame_locked = True
    m.pose.position.x = p["text_x"]
    m.pose.position.y = p["text_y"]
    m.pose.position.z = p["text_z"]
    m.pose.orientation.w = 1.0
    m.scale.z = p["text_height"]
    m.color = rgba(1.0, 0.2, 0.2) if state.jackknifed else rgba(1.0, 1.0, 1.0)
    m.text = hitch_text(state.psi2, state.jackknifed)
    return m


def path_msg(frame_id, points, stamp):
    """nav_msgs/Path of [(t, X, Y, yaw)]."""
    import rospy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    for (pt, x, y, yaw) in points:
        ps = PoseStamped()
        ps.header.frame_id = frame_id
        ps.header.stamp = rospy.Time.from_sec(pt)
        ps.pose.position.x = x
        ps.pose.position.y = y
        ps.pose.orientation.z = math.sin(yaw / 2.0)
        ps.pose.orientation.w = math.cos(yaw / 2.0)
        msg.poses.append(ps)
    return msg


class VizMarkers:
    """The node: state -> paths and markers; reference_path -> the lane; reconfigure."""

    def __init__(self, params, trailer_geometry):
        import threading

        import rospy
        from nav_msgs.msg import Path
        from visualization_msgs.msg import MarkerArray

        self.p = params
        self.trailer_geometry = trailer_geometry
        self.lock = threading.Lock()  # guards pending and reference (callback threads)
        self.pending = {"params": None, "clear": False}
        self.reference = None  # [(t, X, Y)] of the controller's reference_path
        self.acc = PathAccumulator(params["path_spacing"], params["max_path_points"])
        self.trailer_acc = PathAccumulator(params["path_spacing"], params["max_path_points"])
        self.last_t = None
        self.path_pub = rospy.Publisher("driven_path", Path, queue_size=1, latch=True)
        self.trailer_pub = rospy.Publisher("trailer_path", Path, queue_size=1, latch=True)
        self.marker_pub = rospy.Publisher("viz_markers", MarkerArray, queue_size=1, latch=True)

    def start(self):
        import rospy
        from dynamic_reconfigure.server import Server
        from nav_msgs.msg import Path
        from trailer_description.cfg import VizMarkersConfig
        from trailer_msgs.msg import CarTrailerState

        # Seed the server with the loaded values (it reads them from the parameter server).
        for key in RECONFIGURABLE:
            rospy.set_param("~" + key, self.p[key])
        Server(VizMarkersConfig, self.on_reconfigure)
        rospy.Subscriber("reference_path", Path, self.on_reference, queue_size=1)
        rospy.Subscriber("state", CarTrailerState, self.on_state, queue_size=10)

    def on_reconfigure(self, config, _level):
        import rospy

        try:
            new = apply_reconfigure(self.p, config)
        except ParamError as e:
            rospy.logwarn("viz_markers: reconfigure rejected: %s", e)
            for key in RECONFIGURABLE:
                config[key] = self.p[key]
            config["clear_path"] = False
            return config
        with self.lock:
            self.pending["params"] = new
            self.pending["clear"] = self.pending["clear"] or bool(config["clear_path"])
        config["clear_path"] = False
        return config

    def on_reference(self, msg):
        import rospy

        try:
            points = reference_points(msg)
        except ParamError as e:
            rospy.logwarn("viz_markers: %s; reference ignored", e)
            return
        with self.lock:
            self.reference = points or None
        rospy.loginfo("viz_markers: reference lane from the controller (%d poses)", len(points))

    def apply_pending(self):
        """At a message boundary: the reconfigured values and a path clear."""
        with self.lock:
            new, clear = self.pending["params"], self.pending["clear"]
            self.pending["params"], self.pending["clear"] = None, False
        if new is not None:
            self.p.update(new)
            self.acc.spacing = self.trailer_acc.spacing = self.p["path_spacing"]
        if clear:
            self.acc.points = []
            self.trailer_acc.points = []

    def track(self, state, t):
        """Adds the state to the paths; returns (driven changed, trailer changed)."""
        from trailer_dynamics.kinematics import hitch_and_axle

        changed = self.acc.add(t, state.X, state.Y, state.psi1)
        if self.trailer_geometry is None:
            return changed, False
        _, (tx, ty) = hitch_and_axle(state.X, state.Y, state.psi1, state.psi2,
                                     *self.trailer_geometry)
        return changed, self.trailer_acc.add(t, float(tx), float(ty), state.psi1 + state.psi2)

    def centre_line(self, state):
        x0, x1 = lane_span(state.X, self.p["lane_length"])
        with self.lock:
            ref = self.reference
        if ref is None:
            return [(x0, self.p["Y_ref"]), (x1, self.p["Y_ref"])]
        return reference_polyline(ref, x0, x1, state.header.stamp.to_sec())

    def publish(self, state, changed, trailer_changed):
        from visualization_msgs.msg import MarkerArray

        frame, stamp = self.p["frame_id"], state.header.stamp
        if changed or len(self.acc.points) <= 1:
            self.path_pub.publish(path_msg(frame, self.acc.points, stamp))
        if self.trailer_geometry is not None and (trailer_changed or
                                                  len(self.trailer_acc.points) <= 1):
            self.trailer_pub.publish(path_msg(frame, self.trailer_acc.points, stamp))
        # Lane and text together in every (latched) array, so a late rviz gets both.
        array = MarkerArray()
        array.markers.extend(lane_markers(self.p, self.centre_line(state)))
        array.markers.append(text_marker(self.p, state))
        self.marker_pub.publish(array)

    def on_state(self, state):
        import rospy

        self.apply_pending()
        if not state_is_finite(state):
            rospy.logwarn_throttle(5.0, "viz_markers: dropping a state with a non-finite field")
            return
        t = state.header.stamp.to_sec()
        if self.last_t is not None and t < self.last_t:
            self.last_t = None  # time went back: start over
        changed, trailer_changed = self.track(state, t)
        if self.last_t is not None and t - self.last_t < self.p["publish_period"]:
            return
        self.last_t = t
        self.publish(state, changed, trailer_changed)


def main():
    import sys

    import rospy

    if {"-h", "--help"} & set(rospy.myargv(sys.argv)[1:]):
        sys.stdout.write(__doc__)
        return
    rospy.init_node("viz_markers")
    node = VizMarkers(read_params(), read_trailer_geometry())
    node.start()
    rospy.spin()


if __name__ == "__main__":
    main()
