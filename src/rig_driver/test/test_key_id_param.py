#!/usr/bin/python3
"""The key id parameters stay text when they are all decimal digits (nosetests, no master).

emulator.launch sets /rig_rt/key_id, and rig_wrong_key.test also /other_key_id, from the output
of `rosrun rig_rt rig_keygen --force --out FILE` (8 hex digits: the first 4 bytes of SHA-256 of
the new key). Without type="str" roslaunch read an id made only of digits (about 1 key in 43)
as an int, dropping leading zeros: 01234567 became 1234567.

The launch files are loaded here with roslaunch's own loader (roslaunch.xmlloader, in-process)
while a stand-in `rosrun`, first on PATH, answers their command:
- fixed: it prints the id 01234567 (a leading zero), as rig_keygen prints an id;
- real keygen: it runs the real rig_keygen with the launch file's arguments until the id it
  prints is all digits (at most KEYGEN_TRIES keys, ~43 expected) and passes that line on; the
  key file left behind is the key of that id.
"""
import hashlib
import os
import stat
import tempfile
import unittest

import roslaunch.config
import roslaunch.xmlloader
import roslib.packages

PKG = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EMULATOR = os.path.join(PKG, "launch", "emulator.launch")
WRONG_KEY = os.path.join(PKG, "test", "rig_wrong_key.test")
KEYGEN_TRIES = 2000  # P(no all-digit id among them) = (1 - (10/16)^8)^2000 < 1e-20

STAND_IN = """#!/bin/sh
# rosrun stand-in of test_key_id_param.py: only "rosrun rig_rt rig_keygen ARGS".
if [ "$1" != rig_rt ] || [ "$2" != rig_keygen ]; then
  echo "stand-in rosrun: only rig_rt rig_keygen, got: $*" >&2
  exit 2
fi
shift 2
echo "$*" >>"$KEYGEN_CALLS"
if [ -n "$FIXED_KEY_ID" ]; then
  echo "$FIXED_KEY_ID"
  exit 0
fi
i=0
while [ "$i" -lt "$KEYGEN_TRIES" ]; do
  id=$("$RIG_KEYGEN" "$@" 2>/dev/null) || exit 1
  case "$id" in
    "" | *[!0-9]*) ;;
    *) echo "$id"; exit 0 ;;
  esac
  i=$((i + 1))
done
echo "stand-in rosrun: no all-digit key id in $KEYGEN_TRIES keys" >&2
exit 3
"""


def key_id_of(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()[:8]


class KeyIdParamTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        bin_dir = os.path.join(self.tmp.name, "bin")
        os.mkdir(bin_dir)
        rosrun = os.path.join(bin_dir, "rosrun")
        with open(rosrun, "w") as f:
            f.write(STAND_IN)
        os.chmod(rosrun, 0o755)
        keygen = roslib.packages.find_node("rig_rt", "rig_keygen")
        self.assertTrue(keygen, "rig_rt's rig_keygen not found (is the workspace built?)")
        self.calls = os.path.join(self.tmp.name, "calls")
        self.saved = dict(os.environ)
        os.environ.update(PATH=bin_dir + os.pathsep + os.environ.get("PATH", ""),
                          RIG_KEYGEN=keygen[0], KEYGEN_CALLS=self.calls,
                          KEYGEN_TRIES=str(KEYGEN_TRIES), FIXED_KEY_ID="")

    def tearDown(self):
        os.environ.clear()
        os.environ.update(self.saved)
        self.tmp.cleanup()

    def load(self, path, *args):
        """The parameters {name: value} of the launch file as roslaunch loads it."""
        cfg = roslaunch.config.ROSLaunchConfig()
        roslaunch.xmlloader.XmlLoader().load(path, cfg, argv=list(args), verbose=False)
        return {name: p.value for name, p in cfg.params.items()}

    def calls_made(self):
        with open(self.calls) as f:
            return f.read().splitlines()

    def assertIsLine(self, value, key_id, name):
        self.assertIsInstance(value, str, "%s = %r is not text" % (name, value))
        self.assertEqual(value, key_id + "\n", name)  # rig_keygen's line, as printed

    def test_emulator_fixed_id_with_a_leading_zero(self):
        os.environ["FIXED_KEY_ID"] = "01234567"
        key = os.path.join(self.tmp.name, "link.key")
        params = self.load(EMULATOR, "key_file:=" + key)
        self.assertIsLine(params["/rig_rt/key_id"], "01234567", "/rig_rt/key_id")
        self.assertEqual(self.calls_made(), ["--force --out " + key])

    def test_emulator_real_keygen_all_digit_id(self):
        key = os.path.join(self.tmp.name, "link.key")
        params = self.load(EMULATOR, "key_file:=" + key)
        value = params["/rig_rt/key_id"]
        self.assertIsLine(value, key_id_of(key), "/rig_rt/key_id")
        self.assertTrue(value.strip().isdigit() and len(value.strip()) == 8, value)
        self.assertEqual(stat.S_IMODE(os.stat(key).st_mode), 0o600)

    def test_wrong_key_fixed_ids(self):
        os.environ["FIXED_KEY_ID"] = "00012345"
        port_file = os.path.join(self.tmp.name, "rig.port")
        params = self.load(WRONG_KEY, "port_file:=" + port_file)
        for name in ("/rig_rt/key_id", "/other_key_id"):
            self.assertIsLine(params[name], "00012345", name)
        self.assertEqual(sorted(self.calls_made()), ["--force --out %s.%s" % (port_file, k)
                                                     for k in ("key", "other.key")])

    def test_wrong_key_real_keygen_all_digit_ids(self):
        port_file = os.path.join(self.tmp.name, "rig.port")
        params = self.load(WRONG_KEY, "port_file:=" + port_file)
        rig, other = params["/rig_rt/key_id"], params["/other_key_id"]
        self.assertIsLine(rig, key_id_of(port_file + ".key"), "/rig_rt/key_id")
        self.assertIsLine(other, key_id_of(port_file + ".other.key"), "/other_key_id")
        self.assertTrue(rig.strip().isdigit() and other.strip().isdigit(), (rig, other))
        self.assertNotEqual(rig, other)


if __name__ == "__main__":
    unittest.main()
