#!/usr/bin/env python3
"""rviz helpers for the car-trailer: the driven path, the reference lane, a hitch-angle text.

Subscribes
  state         trailer_msgs/CarTrailerState  (plant or rig driver)
Publishes
  driven_path   nav_msgs/Path                  C1 of the car in ~frame_id (odom)
  trailer_path  nav_msgs/Path                  the trailer axle T in ~frame_id, with b, l_c,
                l_2 read from robot_description (the hitch_joint, trailer_joint and
                trailer_axle_joint origins); not published without robot_description
  viz_markers   visualization_msgs/MarkerArray ns "lane" (ids 0 left edge, 1 centre line at
                Y_ref, 2 right edge) in ~frame_id; ns "hitch_angle" (id 0, text beside the
                car at (~text_x, ~text_y, ~text_z) in ~text_frame, red once jackknifed)

The reference lane is the straight line Y = ~Y_ref, or, with ~reference_from set to the
controller's node name (e.g. trailer_controller), the controller's own reference
(<reference_from>/reference/{type,Y0,width,start,duration|length}, the keys of
trailer_control/control_law.h): a minimum-jerk lane change
  s = clamp((t - start) / duration, 0, 1),  Y_ref = Y0 + width (10 s^3 - 15 s^4 + 6 s^5),
t counted from the first state. It is drawn over X through X(t) = X_first + V (t - t_first),
which is where the car is when it holds the speed V along the road.

Private parameters (validated at start; a bad value stops the node with a message naming it)
  ~Y_ref         0.0    lateral position of the reference lane's centre line [m]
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
  ~reference_from ""    node whose reference/... parameters define the lane (empty: ~Y_ref)

dynamic_reconfigure (cfg/VizMarkers.cfg): Y_ref, lane_width, text_height, path_spacing and
clear_path (clears the driven path and resets itself); seeded with the loaded values, checked
like the parameters, applied at the next state message.

Times are the state's stamps (sim time under the plant), so output is deterministic. A state
with a non-finite field is dropped with a throttled warning; a stamp that goes backwards (a
reset or a restarted plant) clears the path.
"""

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


class Reference:
    """Y_ref(t) of the controller: straight, or a minimum-jerk lane change."""

    def __init__(self, kind="straight", Y0=0.0, width=0.0, start=0.0, duration=None,
                 length=None):
        self.kind, self.Y0, self.width, self.start = kind, Y0, width, start
        self.duration, self.length = duration, length

    def duration_at(self, speed):
        """Duration of the change [s]; from `length` [m] at |speed| when given that way."""
        if self.duration is not None:
            return self.duration
        return self.length / abs(speed) if speed != 0.0 else math.inf

    def at(self, t, speed):
        """Y_ref [m] at time t [s] since the first state."""
        if self.kind == "straight":
            return self.Y0
        d = self.duration_at(speed)
        s = 0.0 if math.isinf(d) else min(max((t - self.start) / d, 0.0), 1.0)
        return self.Y0 + self.width * s ** 3 * (10.0 - 15.0 * s + 6.0 * s * s)


def reference_from_params(raw):
    """A Reference from the controller's reference/... map; ParamError names the key."""
    if not isinstance(raw, dict):
        raise ParamError("reference: expected a map of reference/... parameters, got %r" % (raw,))
    kind = raw.get("type", "straight")
    if kind not in ("straight", "lane_change"):
        raise ParamError("reference/type = %r (allowed: 'straight', 'lane_change')" % (kind,))
    vals = {}
    for key, default in (("Y0", 0.0), ("width", 0.0), ("start", 0.0)):
        v = raw.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ParamError("reference/%s = %r is not a finite number" % (key, v))
        vals[key] = float(v)
    duration, length = raw.get("duration"), raw.get("length")
    if kind == "lane_change":
        if (duration is None) == (length is None):
            raise ParamError("reference: give exactly one of reference/duration [s] and "
                             "reference/length [m]")
        for key, v in (("duration", duration), ("length", length)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or
                                  not math.isfinite(v) or v <= 0.0):
                raise ParamError("reference/%s = %r is out of range (allowed: finite, > 0)"
                                 % (key, v))
    return Reference(kind, vals["Y0"], vals["width"], vals["start"],
                     None if duration is None else float(duration),
                     None if length is None else float(length))


def reference_polyline(ref, x0, x1, x_first, speed, t_now, n=200):
    """[(X, Y_ref)] over [x0, x1]: X is mapped to the time the car passes it at `speed`
    (t = (X - x_first) / speed since the first state); at standstill, Y_ref(t_now)."""
    pts = []
    for i in range(n + 1):
        x = x0 + (x1 - x0) * i / n
        t = (x - x_first) / speed if speed != 0.0 else t_now
        pts.append((x, ref.at(t, speed)))
    if ref.kind == "straight":
        pts = [pts[0], pts[-1]]
    return pts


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


def trailer_axle_position(X, Y, psi1, psi2, b, l_c, l_2):
    """Ground position of the trailer axle T: hitch b behind C1 along the car, T l_c + l_2
    behind the hitch along the trailer (yaw psi1 + psi2)."""
    psi_t = psi1 + psi2
    return (X - b * math.cos(psi1) - (l_c + l_2) * math.cos(psi_t),
            Y - b * math.sin(psi1) - (l_c + l_2) * math.sin(psi_t))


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


def main():
    import rospy
    from geometry_msgs.msg import Point, PoseStamped
    from nav_msgs.msg import Path
    from std_msgs.msg import ColorRGBA
    from trailer_msgs.msg import CarTrailerState
    from visualization_msgs.msg import Marker, MarkerArray

    rospy.init_node("viz_markers")
    raw = {}
    for name, default, _, _ in PARAM_SPECS:
        raw[name] = rospy.get_param("~" + name, default)
    for name, default in STRING_PARAMS:
        raw[name] = rospy.get_param("~" + name, default)
    try:
        p = validate_params(raw)
        source = rospy.get_param("~reference_from", "")
        if not isinstance(source, str):
            raise ParamError("~reference_from = %r must be a node name" % (source,))
        if source:
            name = rospy.resolve_name(source.rstrip("/") + "/reference")
            ref = reference_from_params(rospy.get_param(name, {}))
            rospy.loginfo("viz_markers: reference lane from %s (%s)", name, ref.kind)
        else:
            ref = Reference("straight", p["Y_ref"])
    except ParamError as e:
        rospy.logfatal("viz_markers: %s", e)
        raise SystemExit(2)

    import threading
    from dynamic_reconfigure.server import Server
    from trailer_description.cfg import VizMarkersConfig

    pending = {"params": None, "clear": False}
    lock = threading.Lock()

    def on_reconfigure(config, _level):
        try:
            new = apply_reconfigure(p, config)
        except ParamError as e:
            rospy.logwarn("viz_markers: reconfigure rejected: %s", e)
            for key in RECONFIGURABLE:
                config[key] = p[key]
            config["clear_path"] = False
            return config
        with lock:
            pending["params"] = new
            pending["clear"] = pending["clear"] or bool(config["clear_path"])
        config["clear_path"] = False
        return config

    path_pub = rospy.Publisher("driven_path", Path, queue_size=1, latch=True)
    trailer_geometry = None
    if rospy.has_param("robot_description"):
        try:
            trailer_geometry = urdf_trailer_geometry(rospy.get_param("robot_description"))
        except ParamError as e:
            rospy.logwarn("viz_markers: no trailer_path: %s", e)
    else:
        rospy.logwarn("viz_markers: no robot_description, so no trailer_path")
    trailer_pub = rospy.Publisher("trailer_path", Path, queue_size=1, latch=True)
    trailer_acc = PathAccumulator(p["path_spacing"], p["max_path_points"])
    marker_pub = rospy.Publisher("viz_markers", MarkerArray, queue_size=1, latch=True)
    acc = PathAccumulator(p["path_spacing"], p["max_path_points"])
    last = {"t": None}
    first = {"t": None, "X": None}  # first state (reference time origin)

    def color(r, g, b, a=1.0):
        return ColorRGBA(r, g, b, a)

    def lane_markers(state, x0, x1):
        markers = []
        half = p["lane_width"] / 2.0
        t_now = state.header.stamp.to_sec() - first["t"]
        centre = reference_polyline(ref, x0, x1, first["X"], state.V, t_now)
        for i, (dy, c) in enumerate(((half, color(1.0, 1.0, 1.0)),
                                     (0.0, color(1.0, 0.85, 0.0)),
                                     (-half, color(1.0, 1.0, 1.0)))):
            m = Marker()
            m.header.frame_id = p["frame_id"]
            m.ns = "lane"
            m.id = i
            m.type = Marker.LINE_STRIP
            m.action = Marker.ADD
            m.pose.orientation.w = 1.0
            m.scale.x = p["line_width"]
            m.color = c
            m.points = [Point(x, y + dy, 0.0) for x, y in centre]
            markers.append(m)
        return markers

    def text_marker(state):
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
        m.color = color(1.0, 0.2, 0.2) if state.jackknifed else color(1.0, 1.0, 1.0)
        m.text = hitch_text(state.psi2, state.jackknifed)
        return m

    def apply_pending():
        """At a message boundary: the reconfigured values and a path clear."""
        nonlocal ref
        with lock:
            new, clear = pending["params"], pending["clear"]
            pending["params"], pending["clear"] = None, False
        if new is not None:
            p.update(new)
            acc.spacing = p["path_spacing"]
            trailer_acc.spacing = p["path_spacing"]
            if not source:
                ref = Reference("straight", p["Y_ref"])
        if clear:
            acc.points = []
            trailer_acc.points = []

    def path_msg(points, stamp):
        msg = Path()
        msg.header.frame_id = p["frame_id"]
        msg.header.stamp = stamp
        for (pt, x, y, yaw) in points:
            ps = PoseStamped()
            ps.header.frame_id = p["frame_id"]
            ps.header.stamp = rospy.Time.from_sec(pt)
            ps.pose.position.x = x
            ps.pose.position.y = y
            ps.pose.orientation.z = math.sin(yaw / 2.0)
            ps.pose.orientation.w = math.cos(yaw / 2.0)
            msg.poses.append(ps)
        return msg

    def on_state(state):
        apply_pending()
        if not state_is_finite(state):
            rospy.logwarn_throttle(5.0, "viz_markers: dropping a state with a non-finite field")
            return
        t = state.header.stamp.to_sec()
        if last["t"] is not None and t < last["t"]:
            last["t"] = None  # time went back: start over
            first["t"] = None
        if first["t"] is None:
            first["t"], first["X"] = t, state.X
        changed = acc.add(t, state.X, state.Y, state.psi1)
        trailer_changed = False
        if trailer_geometry is not None:
            tx, ty = trailer_axle_position(state.X, state.Y, state.psi1, state.psi2,
                                           *trailer_geometry)
            trailer_changed = trailer_acc.add(t, tx, ty, state.psi1 + state.psi2)
        if last["t"] is not None and t - last["t"] < p["publish_period"]:
            return
        last["t"] = t
        if changed or len(acc.points) <= 1:
            path_pub.publish(path_msg(acc.points, state.header.stamp))
        if trailer_geometry is not None and (trailer_changed or len(trailer_acc.points) <= 1):
            trailer_pub.publish(path_msg(trailer_acc.points, state.header.stamp))
        # Lane and text together in every (latched) array, so a late rviz gets both.
        array = MarkerArray()
        array.markers.extend(lane_markers(state, *lane_span(state.X, p["lane_length"])))
        array.markers.append(text_marker(state))
        marker_pub.publish(array)

    # Seed the server with the loaded values (it reads them from the parameter server).
    for key in RECONFIGURABLE:
        rospy.set_param("~" + key, p[key])
    Server(VizMarkersConfig, on_reconfigure)
    rospy.Subscriber("state", CarTrailerState, on_state, queue_size=10)
    rospy.spin()


if __name__ == "__main__":
    main()
