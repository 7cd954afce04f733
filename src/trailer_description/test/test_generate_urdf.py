#!/usr/bin/python3
"""Tests of scripts/generate_urdf.py and of the committed URDF files (nosetests).

- regenerating gives byte-identical files (the committed URDF is up to date with the YAML);
- every number the plant reads back equals the YAML value exactly (parsed with ElementTree,
  independent of the generator's own code and of urdfdom);
- the tree has the links, joints, parents and origins of doc/architecture.md;
- check_urdf (urdfdom) accepts both files;
- hostile input (missing key, NaN, negative, text, bad flags) exits 2 naming the problem.
"""

import os
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

import yaml

PKG = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GEN = os.path.join(PKG, "scripts", "generate_urdf.py")
DYN_CONFIG = os.path.join(os.path.dirname(PKG), "trailer_dynamics", "config")
PY = "/usr/bin/python3"

VEHICLES = (
    ("car_trailer_full.yaml", "visual_full.yaml", "car_trailer_full.urdf"),
    ("rig_1to10.yaml", "visual_rig.yaml", "rig_1to10.urdf"),
)


def run(*args):
    p = subprocess.run([PY, GEN] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       universal_newlines=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


def floats(text):
    return [float(t) for t in text.split()]


class CommittedFilesTest(unittest.TestCase):

    def test_check_mode_reports_up_to_date(self):
        rc, _, err = run("--all", "--check", "--dynamics-config", DYN_CONFIG)
        self.assertEqual(rc, 0, err)

    def test_regenerating_gives_identical_files(self):
        for vehicle, visual, urdf in VEHICLES:
            with tempfile.TemporaryDirectory() as tmp:
                out = os.path.join(tmp, urdf)
                rc, _, err = run("--vehicle", os.path.join(DYN_CONFIG, vehicle), "--visual",
                                 os.path.join(PKG, "config", visual), "--out", out,
                                 "--name", urdf[:-5])
                self.assertEqual(rc, 0, err)
                with open(out) as f:
                    fresh = f.read()
            with open(os.path.join(PKG, "urdf", urdf)) as f:
                committed = f.read()
            # Only the "Sources:" comment line differs (file names vs package paths).
            strip = lambda s: [l for l in s.splitlines() if "Sources:" not in l]
            self.assertEqual(strip(fresh), strip(committed), urdf)

    def test_check_mode_detects_a_stale_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            for vehicle, _, _ in VEHICLES:
                with open(os.path.join(DYN_CONFIG, vehicle)) as f:
                    data = yaml.safe_load(f)
                data["b"] = data["b"] * 1.01
                with open(os.path.join(tmp, vehicle), "w") as f:
                    yaml.safe_dump(data, f)
            rc, _, err = run("--all", "--check", "--dynamics-config", tmp)
            self.assertEqual(rc, 1)
            self.assertIn("out of date", err)

    def test_check_urdf_accepts_both(self):
        for _, _, urdf in VEHICLES:
            p = subprocess.run(["check_urdf", os.path.join(PKG, "urdf", urdf)],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               universal_newlines=True, timeout=30)
            self.assertEqual(p.returncode, 0, p.stdout)
            self.assertIn("Successfully Parsed XML", p.stdout)
            self.assertIn("root Link: base_link", p.stdout)


class NumbersEqualYamlTest(unittest.TestCase):

    def check(self, vehicle, visual, urdf):
        with open(os.path.join(DYN_CONFIG, vehicle)) as f:
            p = {k: float(v) for k, v in yaml.safe_load(f).items()}
        with open(os.path.join(PKG, "config", visual)) as f:
            v = {k: float(x) for k, x in yaml.safe_load(f).items()}
        robot = ET.parse(os.path.join(PKG, "urdf", urdf)).getroot()
        links = {l.get("name"): l for l in robot.findall("link")}
        joints = {j.get("name"): j for j in robot.findall("joint")}
        self.assertEqual(set(links), {"base_link", "front_left_wheel", "front_right_wheel",
                                      "rear_axle", "hitch_link", "trailer_link", "trailer_axle"})
        # name: (type, parent, child, x, y)
        expected = {
            "front_left_steer_joint": ("revolute", "base_link", "front_left_wheel", p["e_f"],
                                       v["track"] / 2),
            "front_right_steer_joint": ("revolute", "base_link", "front_right_wheel", p["e_f"],
                                        -v["track"] / 2),
            "rear_axle_joint": ("fixed", "base_link", "rear_axle", -p["e_r"], 0.0),
            "hitch_joint": ("revolute", "base_link", "hitch_link", -p["b"], 0.0),
            "trailer_joint": ("fixed", "hitch_link", "trailer_link", -p["l_c"], 0.0),
            "trailer_axle_joint": ("fixed", "trailer_link", "trailer_axle", -p["l_2"], 0.0),
        }
        self.assertEqual(set(joints), set(expected))
        for name, (kind, parent, child, x, y) in expected.items():
            j = joints[name]
            self.assertEqual(j.get("type"), kind, name)
            self.assertEqual(j.find("parent").get("link"), parent, name)
            self.assertEqual(j.find("child").get("link"), child, name)
            ox, oy, oz = floats(j.find("origin").get("xyz"))
            self.assertEqual(ox, x, name)  # exact: the same double as the YAML
            self.assertAlmostEqual(oy, y, places=12, msg=name)
            self.assertEqual(oz, 0.0, name)
            self.assertEqual(floats(j.find("origin").get("rpy")), [0.0, 0.0, 0.0], name)
            if kind == "revolute":
                self.assertEqual(floats(j.find("axis").get("xyz")), [0.0, 0.0, 1.0], name)
        # Masses and yaw inertias at C1 and C2.
        for link, m, J in (("base_link", "m1", "J1"), ("trailer_link", "m2", "J2")):
            inertial = links[link].find("inertial")
            self.assertEqual(float(inertial.find("mass").get("value")), p[m], link)
            self.assertEqual(float(inertial.find("inertia").get("izz")), p[J], link)
            self.assertEqual(floats(inertial.find("origin").get("xyz")), [0.0, 0.0, 0.0], link)
        # Visual scale: the car body spans the axles plus the overhangs; the tyres touch the
        # ground; the trailer body covers the trailer axle.
        box = links["base_link"].find("visual/geometry/box")
        self.assertAlmostEqual(floats(box.get("size"))[0],
                               p["e_f"] + p["e_r"] + v["body_front_overhang"] +
                               v["body_rear_overhang"], places=9)
        tyre = links["front_left_wheel"].find("visual")
        self.assertAlmostEqual(floats(tyre.find("origin").get("xyz"))[2],
                               float(tyre.find("geometry/cylinder").get("radius")), places=12)
        tb = links["trailer_link"].find("visual")
        cx = floats(tb.find("origin").get("xyz"))[0]
        length = floats(tb.find("geometry/box").get("size"))[0]
        self.assertLess(cx - length / 2, -p["l_2"])
        self.assertGreater(cx + length / 2, -p["l_2"])
        self.assertLess(cx + length / 2, p["l_c"], "trailer body reaches past the hitch")

    def test_full(self):
        self.check(*VEHICLES[0])

    def test_rig(self):
        self.check(*VEHICLES[1])

    def test_matches_the_paper_tables(self):
        # Table 1 and Table 2 of paper 000, typed in from the paper.
        tables = {
            "car_trailer_full.urdf": (1300.0, 1500.0, 400.0, 160.0, 1.4, 1.6, 1.8, 0.7, 1.3),
            "rig_1to10.urdf": (0.92, 0.009, 0.4, 0.0013, 0.1, 0.14, 0.19, 0.2, 0.02),
        }
        for urdf, (m1, J1, m2, J2, e_f, e_r, b, l_c, l_2) in tables.items():
            robot = ET.parse(os.path.join(PKG, "urdf", urdf)).getroot()
            link = {l.get("name"): l for l in robot.findall("link")}
            x = {j.get("name"): floats(j.find("origin").get("xyz"))[0]
                 for j in robot.findall("joint")}
            self.assertEqual(float(link["base_link"].find("inertial/mass").get("value")), m1)
            self.assertEqual(float(link["base_link"].find("inertial/inertia").get("izz")), J1)
            self.assertEqual(float(link["trailer_link"].find("inertial/mass").get("value")), m2)
            self.assertEqual(float(link["trailer_link"].find("inertial/inertia").get("izz")), J2)
            self.assertEqual(x["front_left_steer_joint"], e_f)
            self.assertEqual(x["rear_axle_joint"], -e_r)
            self.assertEqual(x["hitch_joint"], -b)
            self.assertEqual(x["trailer_joint"], -l_c)
            self.assertEqual(x["trailer_axle_joint"], -l_2)


class HostileInputTest(unittest.TestCase):

    def generate_with(self, change):
        """Runs the generator on the full-scale YAML with `change` applied to its text."""
        with open(os.path.join(DYN_CONFIG, "car_trailer_full.yaml")) as f:
            text = change(f.read())
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "v.yaml")
            with open(path, "w") as f:
                f.write(text)
            return run("--vehicle", path, "--visual",
                       os.path.join(PKG, "config", "visual_full.yaml"), "--out",
                       os.path.join(tmp, "out.urdf"))

    def replace_key(self, key, value):
        def change(text):
            lines = []
            for line in text.splitlines():
                if line.startswith(key + ":"):
                    line = "" if value is None else "%s: %s" % (key, value)
                lines.append(line)
            return "\n".join(lines) + "\n"
        return change

    def expect_error(self, result, *words):
        rc, out, err = result
        self.assertEqual(rc, 2, err)
        self.assertEqual(out, "")
        for w in words:
            self.assertIn(w, err)

    def test_missing_key(self):
        self.expect_error(self.generate_with(self.replace_key("l_c", None)), "missing key 'l_c'")

    def test_nan_and_inf(self):
        self.expect_error(self.generate_with(self.replace_key("m2", ".nan")), "'m2'", "finite")
        self.expect_error(self.generate_with(self.replace_key("J1", ".inf")), "'J1'", "finite")

    def test_non_positive(self):
        self.expect_error(self.generate_with(self.replace_key("b", "-1.8")), "'b'", "> 0")
        self.expect_error(self.generate_with(self.replace_key("e_f", "0")), "'e_f'", "> 0")

    def test_not_a_number(self):
        self.expect_error(self.generate_with(self.replace_key("l_2", "long")), "'l_2'", "number")
        self.expect_error(self.generate_with(self.replace_key("m1", "true")), "'m1'", "number")

    def test_not_a_map_and_unreadable(self):
        self.expect_error(self.generate_with(lambda t: "- 1\n- 2\n"), "map")
        self.expect_error(self.generate_with(lambda t: "m1: [1, 2\n"), "YAML")
        self.expect_error(run("--vehicle", "/nonexistent.yaml", "--visual", "/nonexistent2.yaml",
                              "--out", "-"), "/nonexistent.yaml", "cannot read")

    def test_bad_flags(self):
        self.expect_error(run("--bogus"), "--bogus")
        self.expect_error(run("--vehicle", "x.yaml"), "--visual")
        self.expect_error(run("--check"), "--check needs --all")
        self.expect_error(run("--all", "--out", "x"), "--all")

    def test_stdout_output_is_the_urdf(self):
        rc, out, err = run("--vehicle", os.path.join(DYN_CONFIG, "rig_1to10.yaml"), "--visual",
                           os.path.join(PKG, "config", "visual_rig.yaml"), "--out", "-",
                           "--name", "rig_1to10")
        self.assertEqual(rc, 0, err)
        self.assertEqual(ET.fromstring(out).get("name"), "rig_1to10")

    def test_layout_warning(self):
        # A rear overhang reaching past the hitch still generates, with a warning naming it.
        with tempfile.TemporaryDirectory() as tmp:
            with open(os.path.join(PKG, "config", "visual_full.yaml")) as f:
                data = yaml.safe_load(f)
            data["body_rear_overhang"] = 0.5
            path = os.path.join(tmp, "vis.yaml")
            with open(path, "w") as f:
                yaml.safe_dump(data, f)
            rc, _, err = run("--vehicle", os.path.join(DYN_CONFIG, "car_trailer_full.yaml"),
                             "--visual", path, "--out", os.path.join(tmp, "o.urdf"))
            self.assertEqual(rc, 0, err)
            self.assertIn("body_rear_overhang", err)


if __name__ == "__main__":
    unittest.main()
