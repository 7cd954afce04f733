#!/usr/bin/python3
"""Generates the car-trailer URDF from the vehicle parameter YAML (paper 000, Tables 1 and 2).

The vehicle file (trailer_dynamics/config/*.yaml, keys of doc/interfaces.md) is the single source
of truth for the physics: masses, yaw inertias, axle and hitch positions. A small visual file
(trailer_description/config/visual_*.yaml) adds the sizes that only matter for the picture.
Link and joint names and origins follow doc/architecture.md, section "URDF structure"; the
plant reads them back through urdfdom (trailer_dynamics/urdf_geometry.h).

  generate_urdf.py --vehicle V.yaml --visual VIS.yaml --out OUT.urdf [--name NAME]
  generate_urdf.py --all [--check]     # the two committed files of this package

Numbers read back by the plant are written with repr(), the shortest text that parses to the
same double, so the URDF path gives bit-identical parameters to the YAML path. Exit status:
0 success, 1 --check found a difference, 2 bad arguments or parameters.
"""

import argparse
import math
import os
import sys

import yaml

PKG_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Keys of doc/interfaces.md that the URDF carries; the tyre stiffnesses stay in the YAML.
VEHICLE_KEYS = ("m1", "m2", "J1", "J2", "e_f", "e_r", "b", "l_c", "l_2")
OTHER_VEHICLE_KEYS = ("C_F", "C_R", "C_T")
VISUAL_KEYS = (
    "track", "wheel_radius", "wheel_width", "body_front_overhang", "body_rear_overhang",
    "body_width", "body_height", "ground_clearance", "trailer_track", "trailer_wheel_radius",
    "trailer_body_front", "trailer_body_rear", "trailer_body_width", "trailer_body_height",
    "drawbar_width", "hitch_radius", "steer_limit", "hitch_limit")

# Materials (rgba). The screenshot test looks for the car and trailer colours in the picture.
MATERIALS = (
    ("car_red", (0.85, 0.1, 0.1, 1.0)),
    ("trailer_blue", (0.1, 0.35, 0.9, 1.0)),
    ("tyre_black", (0.08, 0.08, 0.08, 1.0)),
    ("steel_grey", (0.6, 0.6, 0.6, 1.0)),
)

# (vehicle file in trailer_dynamics/config, visual file in config, output in urdf, robot name)
COMMITTED = (
    ("car_trailer_full.yaml", "visual_full.yaml", "car_trailer_full.urdf", "car_trailer_full"),
    ("rig_1to10.yaml", "visual_rig.yaml", "rig_1to10.urdf", "rig_1to10"),
)


class ParamError(Exception):
    """A missing, non-numeric, non-finite or out-of-range parameter (names the key)."""


def load_params(path, keys, optional=()):
    """Reads a flat YAML map and returns {key: float} for `keys` (all required, > 0, finite)."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise ParamError("%s: cannot read: %s" % (path, e.strerror))
    except yaml.YAMLError as e:
        raise ParamError("%s: not valid YAML: %s" % (path, e))
    if not isinstance(data, dict):
        raise ParamError("%s: expected a map of keys at the top level" % path)
    out = {}
    for key in keys:
        if key not in data:
            raise ParamError("%s: missing key '%s' (required: %s)" % (path, key, ", ".join(keys)))
        value = data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamError("%s: key '%s' = %r is not a number (allowed: finite, > 0)"
                             % (path, key, value))
        value = float(value)
        if not math.isfinite(value) or value <= 0.0:
            raise ParamError("%s: key '%s' = %r is out of range (allowed: finite, > 0)"
                             % (path, key, value))
        out[key] = value
    unknown = sorted(str(k) for k in data if k not in keys and k not in optional)
    if unknown:
        sys.stderr.write("generate_urdf: %s: ignoring unknown keys: %s\n"
                         % (path, ", ".join(unknown)))
    return out


def exact(x):
    """Text of a physics number: parses back to the very same double."""
    x = float(x)
    return repr(0.0 if x == 0.0 else x)


def vis(x):
    """Text of a visual-only number, rounded to the nanometre to hide floating-point noise."""
    x = round(float(x), 9)
    return repr(0.0 if x == 0.0 else x)


def xyz(x, y, z, fmt=vis):
    return "%s %s %s" % (fmt(x), fmt(y), fmt(z))


def box_visual(ind, name, x, y, z, sx, sy, sz, material):
    return ("%s<visual name=\"%s\">\n"
            "%s  <origin xyz=\"%s\" rpy=\"0.0 0.0 0.0\"/>\n"
            "%s  <geometry><box size=\"%s\"/></geometry>\n"
            "%s  <material name=\"%s\"/>\n"
            "%s</visual>\n"
            % (ind, name, ind, xyz(x, y, z), ind, xyz(sx, sy, sz), ind, material, ind))


def wheel_visual(ind, name, y, radius, width):
    """A tyre (cylinder with its axis along y) touching the ground below the link origin."""
    return ("%s<visual name=\"%s\">\n"
            "%s  <origin xyz=\"%s\" rpy=\"%s 0.0 0.0\"/>\n"
            "%s  <geometry><cylinder radius=\"%s\" length=\"%s\"/></geometry>\n"
            "%s  <material name=\"tyre_black\"/>\n"
            "%s</visual>\n"
            % (ind, name, ind, xyz(0.0, y, radius), repr(math.pi / 2), ind, vis(radius),
               vis(width), ind, ind))


def inertial(ind, mass, izz, length, width):
    """<inertial> at the link origin (C1 or C2) with the paper's mass and yaw inertia.

    The planar model only has izz; roll and pitch inertia are those of a thin plate of the
    body's length and width with that yaw inertia (ixx + iyy = izz), which keeps the tensor
    physically valid for any tool that checks it."""
    ixx = izz * width * width / (length * length + width * width)
    iyy = izz * length * length / (length * length + width * width)
    return ("%s<inertial>\n"
            "%s  <origin xyz=\"0.0 0.0 0.0\" rpy=\"0.0 0.0 0.0\"/>\n"
            "%s  <mass value=\"%s\"/>\n"
            "%s  <inertia ixx=\"%s\" ixy=\"0.0\" ixz=\"0.0\" iyy=\"%s\" iyz=\"0.0\" izz=\"%s\"/>\n"
            "%s</inertial>\n"
            % (ind, ind, ind, exact(mass), ind, vis(ixx), vis(iyy), exact(izz), ind))


def joint(name, kind, parent, child, x, y, limit=None):
    s = "  <joint name=\"%s\" type=\"%s\">\n" % (name, kind)
    s += "    <parent link=\"%s\"/>\n    <child link=\"%s\"/>\n" % (parent, child)
    s += "    <origin xyz=\"%s %s 0.0\" rpy=\"0.0 0.0 0.0\"/>\n" % (exact(x), vis(y))
    if kind == "revolute":
        s += "    <axis xyz=\"0.0 0.0 1.0\"/>\n"
        s += ("    <limit lower=\"%s\" upper=\"%s\" effort=\"0.0\" velocity=\"0.0\"/>\n"
              % (exact(-limit), exact(limit)))
    s += "  </joint>\n"
    return s


def check_layout(p, v):
    """Warnings (not errors) for visual sizes that make the picture overlap."""
    warnings = []
    if p["e_r"] + v["body_rear_overhang"] >= p["b"]:
        warnings.append("body_rear_overhang: the car body reaches past the hitch "
                        "(e_r + body_rear_overhang = %g >= b = %g)"
                        % (p["e_r"] + v["body_rear_overhang"], p["b"]))
    if v["trailer_body_front"] >= p["l_c"]:
        warnings.append("trailer_body_front: the trailer body reaches past the hitch "
                        "(trailer_body_front = %g >= l_c = %g)" % (v["trailer_body_front"], p["l_c"]))
    return warnings


def generate(p, v, name, sources):
    """URDF text for vehicle parameters `p` and visual sizes `v` (dicts of floats)."""
    e_f, e_r, b, l_c, l_2 = p["e_f"], p["e_r"], p["b"], p["l_c"], p["l_2"]
    gc = v["ground_clearance"]
    car_len = e_f + e_r + v["body_front_overhang"] + v["body_rear_overhang"]
    car_x = (e_f + v["body_front_overhang"] - e_r - v["body_rear_overhang"]) / 2.0
    tr_len = v["trailer_body_front"] + l_2 + v["trailer_body_rear"]
    tr_x = (v["trailer_body_front"] - l_2 - v["trailer_body_rear"]) / 2.0
    tr_front = v["trailer_body_front"]  # front face of the trailer body, ahead of C2 [m]
    bar_len = l_c - tr_front            # drawbar from the hitch to the body's front face [m]
    rw, ww = v["wheel_radius"], v["wheel_width"]
    trw = v["trailer_wheel_radius"]
    half = v["track"] / 2.0
    thalf = v["trailer_track"] / 2.0

    out = []
    out.append("<?xml version=\"1.0\"?>\n")
    # (No double dash inside an XML comment.)
    out.append("<!-- GENERATED by trailer_description/scripts/generate_urdf.py; do not edit.\n"
               "     Sources: %s.\n"
               "     Regenerate: scripts/generate_urdf.py in its all-files mode (see the README).\n"
               "     Structure: doc/architecture.md, section \"URDF structure\". -->\n"
               % ", ".join(sources))
    out.append("<robot name=\"%s\">\n" % name)
    for mat, rgba in MATERIALS:
        out.append("  <material name=\"%s\"><color rgba=\"%s\"/></material>\n"
                   % (mat, " ".join(repr(c) for c in rgba)))

    # Car body at C1 (x forward, z up, origin on the ground below C1).
    out.append("  <link name=\"base_link\">\n")
    out.append(inertial("    ", p["m1"], p["J1"], car_len, v["body_width"]))
    out.append(box_visual("    ", "car_body", car_x, 0.0, gc + v["body_height"] / 2.0, car_len,
                          v["body_width"], v["body_height"], "car_red"))
    out.append("  </link>\n")

    for side, sign in (("left", 1.0), ("right", -1.0)):
        out.append("  <link name=\"front_%s_wheel\">\n" % side)
        out.append(wheel_visual("    ", "front_%s_tyre" % side, 0.0, rw, ww))
        out.append("  </link>\n")
        out.append(joint("front_%s_steer_joint" % side, "revolute", "base_link",
                         "front_%s_wheel" % side, e_f, sign * half, v["steer_limit"]))

    out.append("  <link name=\"rear_axle\">\n")
    for side, sign in (("left", 1.0), ("right", -1.0)):
        out.append(wheel_visual("    ", "rear_%s_tyre" % side, sign * half, rw, ww))
    out.append("  </link>\n")
    out.append(joint("rear_axle_joint", "fixed", "base_link", "rear_axle", -e_r, 0.0))

    hr = v["hitch_radius"]
    out.append("  <link name=\"hitch_link\">\n"
               "    <visual name=\"hitch_ball\">\n"
               "      <origin xyz=\"%s\" rpy=\"0.0 0.0 0.0\"/>\n"
               "      <geometry><sphere radius=\"%s\"/></geometry>\n"
               "      <material name=\"steel_grey\"/>\n"
               "    </visual>\n"
               "  </link>\n" % (xyz(0.0, 0.0, gc + hr), vis(hr)))
    out.append(joint("hitch_joint", "revolute", "base_link", "hitch_link", -b, 0.0,
                     v["hitch_limit"]))

    dw = v["drawbar_width"]
    out.append("  <link name=\"trailer_link\">\n")
    out.append(inertial("    ", p["m2"], p["J2"], tr_len, v["trailer_body_width"]))
    out.append(box_visual("    ", "trailer_body", tr_x, 0.0, gc + v["trailer_body_height"] / 2.0,
                          tr_len, v["trailer_body_width"], v["trailer_body_height"],
                          "trailer_blue"))
    if bar_len > 0.0:
        out.append(box_visual("    ", "drawbar", tr_front + bar_len / 2.0, 0.0, gc + hr, bar_len,
                              dw, dw, "steel_grey"))
    out.append("  </link>\n")
    out.append(joint("trailer_joint", "fixed", "hitch_link", "trailer_link", -l_c, 0.0))

    out.append("  <link name=\"trailer_axle\">\n")
    for side, sign in (("left", 1.0), ("right", -1.0)):
        out.append(wheel_visual("    ", "trailer_%s_tyre" % side, sign * thalf, trw, ww))
    out.append("  </link>\n")
    out.append(joint("trailer_axle_joint", "fixed", "trailer_link", "trailer_axle", -l_2, 0.0))
    out.append("</robot>\n")
    return "".join(out)


def build(vehicle_path, visual_path, name, sources):
    p = load_params(vehicle_path, VEHICLE_KEYS, OTHER_VEHICLE_KEYS)
    v = load_params(visual_path, VISUAL_KEYS)
    for w in check_layout(p, v):
        sys.stderr.write("generate_urdf: warning: %s: %s\n" % (visual_path, w))
    return generate(p, v, name, sources)


def dynamics_config_dir(explicit):
    if explicit:
        return explicit
    sibling = os.path.join(os.path.dirname(PKG_DIR), "trailer_dynamics", "config")
    if os.path.isdir(sibling):
        return sibling
    try:
        import rospkg
        return os.path.join(rospkg.RosPack().get_path("trailer_dynamics"), "config")
    except Exception:  # rospkg missing or package not found
        return sibling


def committed_outputs(config_dir):
    """[(text, output path)] for the committed URDF files."""
    result = []
    for vehicle, visual, urdf, name in COMMITTED:
        sources = ["trailer_dynamics/config/" + vehicle, "trailer_description/config/" + visual]
        text = build(os.path.join(config_dir, vehicle), os.path.join(PKG_DIR, "config", visual),
                     name, sources)
        result.append((text, os.path.join(PKG_DIR, "urdf", urdf)))
    return result


class Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        sys.stderr.write("generate_urdf: error: %s\n" % message)
        sys.exit(2)


def main(argv):
    ap = Parser(description=__doc__.split("\n")[0])
    ap.add_argument("--vehicle", help="vehicle parameter YAML (keys m1 ... l_2 of doc/interfaces.md)")
    ap.add_argument("--visual", help="visual-size YAML (config/visual_*.yaml)")
    ap.add_argument("--out", help="output URDF file ('-' for stdout)")
    ap.add_argument("--name", default="car_trailer", help="robot name (default car_trailer)")
    ap.add_argument("--all", action="store_true", help="write the committed urdf/*.urdf files")
    ap.add_argument("--check", action="store_true",
                    help="with --all: compare instead of writing; exit 1 on a difference")
    ap.add_argument("--dynamics-config", help="trailer_dynamics/config directory (for --all)")
    args = ap.parse_args(argv)

    try:
        if args.all:
            if args.vehicle or args.visual or args.out:
                ap.error("--all cannot be combined with --vehicle/--visual/--out")
            stale = []
            for text, path in committed_outputs(dynamics_config_dir(args.dynamics_config)):
                if args.check:
                    try:
                        with open(path, "r", encoding="utf-8") as f:
                            same = f.read() == text
                    except OSError:
                        same = False
                    if not same:
                        stale.append(path)
                else:
                    with open(path, "w", encoding="utf-8") as f:
                        f.write(text)
                    sys.stderr.write("generate_urdf: wrote %s\n" % path)
            if stale:
                sys.stderr.write("generate_urdf: out of date (run generate_urdf.py --all): %s\n"
                                 % ", ".join(stale))
                return 1
            return 0
        if args.check:
            ap.error("--check needs --all")
        for flag in ("vehicle", "visual", "out"):
            if not getattr(args, flag):
                ap.error("--%s is required (or use --all)" % flag)
        text = build(args.vehicle, args.visual, args.name,
                     [os.path.basename(args.vehicle), os.path.basename(args.visual)])
        if args.out == "-":
            sys.stdout.write(text)
        else:
            with open(args.out, "w", encoding="utf-8") as f:
                f.write(text)
        return 0
    except ParamError as e:
        sys.stderr.write("generate_urdf: error: %s\n" % e)
        return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
