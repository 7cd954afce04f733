#!/usr/bin/python3
"""Test of the launch_param_types check of scripts/workspace_checks.py (nosetests): on a
workspace made here in a temporary directory it names file and line of every <param> with
value= or command= and no type= in a .launch or .test file under src/, and nothing else.

It lives in launch_configs, the package of the suite's launch files and of their other checks
(roslaunch_add_file_check); scripts/ is not a package, so catkin runs this test for it.
"""
import os
import sys
import tempfile
import unittest

WS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
sys.path.insert(0, os.path.join(WS, "scripts"))
from workspace_checks import check_launch_param_types  # noqa: E402

BAD_LAUNCH = """<?xml version="1.0"?>
<!-- <param name="in_a_comment" value="1"/> is no parameter -->
<launch>
  <arg name="x" default="01234567"/>
  <param name="typed" type="str" value="$(arg x)"/>
  <param name="untyped" value="$(arg x)"/>
  <node pkg="p" type="n" name="n">
    <param name="key_id" command="rosrun rig_rt rig_keygen --force --out /tmp/k"/>
    <param name="text" textfile="/tmp/t"/>
    <param name="multi"
           value="on its second line"/>
    <rosparam>yaml_value: 1</rosparam>
  </node>
</launch>
"""
BAD_TEST = """<launch>
  <test test-name="t" pkg="p" type="t.py">
    <param name="count" value="12"/>
    <param name="host" type="str" value="127.0.0.1"/>
  </test>
</launch>
"""


def tree(files):
    """A temporary workspace holding files {relative path: text}."""
    tmp = tempfile.TemporaryDirectory()
    for rel, text in files.items():
        path = os.path.join(tmp.name, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)
    return tmp


class LaunchParamTypesTest(unittest.TestCase):
    def test_names_file_and_line_of_every_untyped_param(self):
        with tree({"src/pkg/launch/sub/bad.launch": BAD_LAUNCH,
                   "src/pkg/test/bad.test": BAD_TEST,
                   "src/pkg/config/not_a_launch.xml": BAD_TEST}) as ws:
            [(name, msg)] = check_launch_param_types(ws)
        self.assertEqual(name, "launch_param_types_2_files")
        self.assertIsNotNone(msg, "untyped parameters not reported")
        lines = msg.splitlines()
        self.assertEqual(lines[0], "4 <param> without type= (roslaunch would guess it):")
        where = [l.split(": ", 1)[0] for l in lines[1:]]
        launch = "src/pkg/launch/sub/bad.launch:"
        self.assertEqual(where, [launch + "6", launch + "8", launch + "10",
                                 "src/pkg/test/bad.test:3"])
        self.assertIn('<param name="key_id"> has no type=', lines[2])

    def test_passes_when_every_param_is_typed(self):
        good = BAD_LAUNCH.replace('name="untyped"', 'name="untyped" type="str"')
        good = good.replace('name="key_id"', 'name="key_id" type="str"')
        good = good.replace('name="multi"', 'name="multi" type="str"')
        with tree({"src/pkg/launch/good.launch": good}) as ws:
            self.assertEqual(check_launch_param_types(ws), [("launch_param_types_1_files", None)])

    def test_a_file_that_is_not_xml_fails_naming_it(self):
        with tree({"src/pkg/test/broken.test": "<launch>\n  <param name='a' value='1'>\n"}) as ws:
            [(_, msg)] = check_launch_param_types(ws)
        self.assertIsNotNone(msg)
        self.assertIn("src/pkg/test/broken.test: not XML", msg)


if __name__ == "__main__":
    unittest.main()
