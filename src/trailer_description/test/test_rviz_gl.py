#!/usr/bin/python3
"""scripts/rviz_gl.py, rviz's launch-prefix (software_gl:=auto|true|false).

- decide(): the probe's decision on glxinfo -B outputs. The llvmpipe, no-visual, no-display and
  indirect-GLX outputs were recorded on Debian 12 under Xvfb (24-bit, 8-bit, a display that does
  not exist, LIBGL_ALWAYS_INDIRECT=1); the hardware ones are typed after glxinfo's format.
- death_line(): one line, naming the cause and the launch argument to try.
- The wrapper as a process, around real child processes, with a fake glxinfo first on PATH:
  the child's environment per mode, the fallback said once, exit status and death signal passed
  on, signals passed to the child, bad arguments exit 2.
"""

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import importlib.util

PKG = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(PKG, "scripts", "rviz_gl.py")
_spec = importlib.util.spec_from_file_location("rviz_gl", SCRIPT)
rviz_gl = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rviz_gl)

XVFB_LLVMPIPE = """name of display: :0
display: :0  screen: 0
direct rendering: Yes
Extended renderer info (GLX_MESA_query_renderer):
    Vendor: Mesa/X.org (0xffffffff)
    Device: llvmpipe (LLVM 15.0.6, 256 bits) (0xffffffff)
    Version: 22.3.6
    Accelerated: no
    Video memory: 24104MB
    Unified memory: yes
    Preferred profile: core (0x1)
    Max core profile version: 4.5
    Max compat profile version: 4.5
    Max GLES1 profile version: 1.1
    Max GLES[23] profile version: 3.2
OpenGL vendor string: Mesa/X.org
OpenGL renderer string: llvmpipe (LLVM 15.0.6, 256 bits)
OpenGL core profile version string: 4.5 (Core Profile) Mesa 22.3.6
OpenGL core profile shading language version string: 4.50
OpenGL core profile context flags: (none)
OpenGL core profile profile mask: core profile

OpenGL version string: 4.5 (Compatibility Profile) Mesa 22.3.6
OpenGL shading language version string: 4.50
OpenGL context flags: (none)
OpenGL profile mask: compatibility profile

OpenGL ES profile version string: OpenGL ES 3.2 Mesa 22.3.6
OpenGL ES profile shading language version string: OpenGL ES GLSL ES 3.20
"""
XVFB_8BIT = "Error: couldn't find RGB GLX visual or fbconfig\nname of display: :2\n\n"
NO_DISPLAY = "Error: unable to open display :77\n"
INDIRECT_REFUSED = """X Error of failed request:  BadValue (integer parameter out of range for operation)
  Major opcode of failed request:  150 (GLX)
  Minor opcode of failed request:  24 (X_GLXCreateNewContext)
  Value in failed request:  0x0
  Serial number of failed request:  57
  Current serial number in output stream:  58
name of display: :1
"""


def hardware(renderer, direct="Yes", vendor="Vendor Inc.", extended=""):
    return ("name of display: :0\ndisplay: :0  screen: 0\ndirect rendering: %s\n%s"
            "OpenGL vendor string: %s\nOpenGL renderer string: %s\n"
            "OpenGL core profile version string: 4.6.0\n" % (direct, extended, vendor, renderer))


INTEL = hardware("Mesa Intel(R) UHD Graphics 620 (KBL GT2)", vendor="Intel",
                 extended="Extended renderer info (GLX_MESA_query_renderer):\n"
                          "    Vendor: Intel (0x8086)\n    Accelerated: yes\n")


class DecideTest(unittest.TestCase):

    def check(self, output, rc, kind, software):
        p = rviz_gl.decide(output, rc)
        self.assertEqual((p.kind, p.software), (kind, software), "%r -> %r" % (output[:60], p))
        return p

    def test_xvfb_llvmpipe_is_software(self):
        p = self.check(XVFB_LLVMPIPE, 0, "software", True)
        self.assertEqual(p.renderer, "llvmpipe (LLVM 15.0.6, 256 bits)")
        self.assertIn("llvmpipe", p.detail)

    def test_other_software_renderers(self):
        for r in ("softpipe", "Software Rasterizer", "swrast", "llvmpipe (LLVM 11.0.1, 128 bits)",
                  "D3D12 (Microsoft Basic Render Driver)", "zink (llvmpipe (LLVM 15.0.6))"):
            self.check(hardware(r), 0, "software", True)

    def test_hardware_renderers(self):
        for r in ("NVIDIA GeForce RTX 3070/PCIe/SSE2", "AMD Radeon RX 6600 (navi23, LLVM 15.0.6)",
                  "SVGA3D; build: RELEASE;  LLVM;", "virgl (Intel(R) UHD Graphics)",
                  "D3D12 (NVIDIA GeForce GTX 1650)"):
            p = self.check(hardware(r), 0, "hardware", False)
            self.assertEqual(p.renderer, r)
        self.check(INTEL, 0, "hardware", False)

    def test_no_direct_rendering_is_software(self):
        # ssh -X to a machine with a GPU: indirect GLX names the remote renderer.
        p = self.check(hardware("NVIDIA GeForce RTX 3070/PCIe/SSE2", direct="No"), 0,
                       "software", True)
        self.assertIn("no direct rendering", p.detail)

    def test_not_accelerated_is_software(self):
        self.check(hardware("Some GPU", extended="    Accelerated: no\n"), 0, "software", True)

    def test_missing_renderer_is_software(self):
        self.check("name of display: :0\ndisplay: :0  screen: 0\ndirect rendering: Yes\n", 0,
                   "software", True)
        self.check(hardware(""), 0, "software", True)

    def test_no_visual(self):
        # Xvfb with an 8-bit screen, or without the GLX extension (same output, exit 0).
        p = self.check(XVFB_8BIT, 0, "no_visual", True)
        self.assertIn("no OpenGL (GLX) visual", p.detail)

    def test_no_display(self):
        self.check(NO_DISPLAY, 255, "no_display", True)

    def test_failed_or_not_run_probe_chooses_software(self):
        self.check(INDIRECT_REFUSED, 1, "unavailable", True)
        self.check(XVFB_LLVMPIPE.replace("llvmpipe", "NVIDIA"), 1, "unavailable", True)
        p = self.check("glxinfo not found", None, "unavailable", True)
        self.assertIn("glxinfo not found", p.detail)


class DeathLineTest(unittest.TestCase):

    def line(self, status, env, found):
        text = rviz_gl.death_line(status, "auto", env, found)
        self.assertNotIn("\n", text)
        return text

    def test_hardware_gl_suggests_software(self):
        found = rviz_gl.decide(hardware("NVIDIA GeForce RTX 3070/PCIe/SSE2"), 0)
        text = self.line(-11, {"DISPLAY": ":0"}, found)
        self.assertIn("SIGSEGV", text)
        self.assertIn("NVIDIA", text)
        self.assertIn("software_gl:=true", text)
        text = self.line(-6, {"DISPLAY": ":0", "LIBGL_ALWAYS_INDIRECT": "1"}, None)
        self.assertIn("SIGABRT", text)
        self.assertIn("indirect GLX", text)
        self.assertIn("software_gl:=true", text)

    def test_software_gl_suggests_hardware(self):
        text = self.line(3, {"DISPLAY": ":0", "LIBGL_ALWAYS_SOFTWARE": "1"}, None)
        self.assertIn("exit status 3", text)
        self.assertIn("software OpenGL", text)
        self.assertIn("software_gl:=false", text)

    def test_display_problems_suggest_no_rviz(self):
        self.assertIn("DISPLAY is not set", self.line(-6, {}, None))
        self.assertIn("rviz:=false", self.line(-6, {}, None))
        found = rviz_gl.decide(XVFB_8BIT, 0)
        text = self.line(-11, {"DISPLAY": ":2", "LIBGL_ALWAYS_SOFTWARE": "1"}, found)
        self.assertIn("no OpenGL visual", text)
        self.assertIn("24-bit", text)
        self.assertIn("rviz:=false", text)
        found = rviz_gl.decide(NO_DISPLAY, 255)
        self.assertIn("cannot be opened", self.line(1, {"DISPLAY": ":77"}, found))


class WrapperProcessTest(unittest.TestCase):
    """rviz_gl.py as roslaunch runs it, around /bin/sh children."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="rviz_gl_test_")
        self.bin = os.path.join(self.tmp, "bin")
        os.mkdir(self.bin)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def fake_glxinfo(self, output, rc=0):
        with open(os.path.join(self.tmp, "glxinfo.out"), "w") as f:
            f.write(output)
        path = os.path.join(self.bin, "glxinfo")
        with open(path, "w") as f:
            f.write("#!/bin/sh\necho \"$@\" >> '%s/glxinfo.calls'\ncat '%s/glxinfo.out'\n"
                    "exit %d\n" % (self.tmp, self.tmp, rc))
        os.chmod(path, 0o755)

    def env(self, **extra):
        env = {"PATH": self.bin + ":/usr/bin:/bin", "DISPLAY": ":0"}
        env.update(extra)
        return {k: v for k, v in env.items() if v is not None}

    def run_wrapper(self, mode, script, env, timeout=30):
        r = subprocess.run([SCRIPT, "--software-gl", mode, "/bin/sh", "-c", script], env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout,
                           universal_newlines=True)
        return r.returncode, r.stdout, r.stderr

    def glxinfo_calls(self):
        try:
            with open(os.path.join(self.tmp, "glxinfo.calls")) as f:
                return f.read().split("\n")[:-1]
        except FileNotFoundError:
            return []

    SHOW = 'echo "S=${LIBGL_ALWAYS_SOFTWARE-unset} I=${LIBGL_ALWAYS_INDIRECT-unset}"'

    def test_auto_on_software_display_falls_back_and_says_so_once(self):
        self.fake_glxinfo(XVFB_LLVMPIPE)
        rc, out, err = self.run_wrapper("auto", self.SHOW, self.env(LIBGL_ALWAYS_INDIRECT="1"))
        self.assertEqual(rc, 0, err)
        self.assertEqual(out.strip(), "S=1 I=unset")
        self.assertEqual(self.glxinfo_calls(), ["-B"])
        lines = [ln for ln in err.splitlines() if ln.startswith("rviz_gl:")]
        self.assertEqual(len(lines), 1, err)
        self.assertIn("software OpenGL", lines[0])
        self.assertIn("llvmpipe", lines[0])
        self.assertIn("software_gl:=false", lines[0])

    def test_auto_on_hardware_display_keeps_the_environment(self):
        self.fake_glxinfo(INTEL)
        rc, out, err = self.run_wrapper("auto", self.SHOW, self.env())
        self.assertEqual((rc, out.strip(), err), (0, "S=unset I=unset", ""))
        self.assertEqual(self.glxinfo_calls(), ["-B"])

    def test_auto_without_probe_chooses_software(self):
        # No glxinfo on PATH (mesa-utils missing), then a glxinfo that fails.
        rc, out, err = self.run_wrapper("auto", self.SHOW, self.env(PATH="/nonexistent"))
        self.assertEqual((rc, out.strip()), (0, "S=1 I=unset"), err)
        self.assertIn("mesa-utils", err)
        self.fake_glxinfo(INDIRECT_REFUSED, rc=1)
        rc, out, err = self.run_wrapper("auto", self.SHOW, self.env())
        self.assertEqual((rc, out.strip()), (0, "S=1 I=unset"), err)
        self.assertIn("exit status 1", err)

    def test_auto_with_software_already_set_does_not_probe(self):
        self.fake_glxinfo(INTEL)
        rc, out, err = self.run_wrapper("auto", self.SHOW, self.env(LIBGL_ALWAYS_SOFTWARE="1"))
        self.assertEqual((rc, out.strip(), err), (0, "S=1 I=unset", ""))
        self.assertEqual(self.glxinfo_calls(), [])

    def test_true_and_false(self):
        self.fake_glxinfo(XVFB_LLVMPIPE)
        rc, out, err = self.run_wrapper("true", self.SHOW, self.env(LIBGL_ALWAYS_INDIRECT="1"))
        self.assertEqual((rc, out.strip(), err), (0, "S=1 I=unset", ""))
        rc, out, err = self.run_wrapper("false", self.SHOW, self.env(LIBGL_ALWAYS_INDIRECT="1"))
        self.assertEqual((rc, out.strip(), err), (0, "S=unset I=1", ""))
        self.assertEqual(self.glxinfo_calls(), [])  # neither probes while the child runs

    def test_exit_status_is_passed_on_with_one_line(self):
        self.fake_glxinfo(INTEL)
        rc, out, err = self.run_wrapper("false", "exit 3", self.env())
        self.assertEqual(rc, 3)
        self.assertEqual(len(err.splitlines()), 1, err)
        self.assertIn("exit status 3", err)
        self.assertIn("Intel", err)
        self.assertIn("software_gl:=true", err)

    def test_death_signal_is_passed_on(self):
        self.fake_glxinfo(XVFB_LLVMPIPE)
        rc, out, err = self.run_wrapper("auto", "kill -SEGV $$", self.env())
        self.assertEqual(rc, -signal.SIGSEGV)  # as roslaunch sees it: "exit code -11"
        lines = err.splitlines()
        self.assertEqual(len(lines), 2, err)  # the fallback, then the death
        self.assertIn("SIGSEGV", lines[1])
        self.assertIn("software_gl:=false", lines[1])
        rc, out, err = self.run_wrapper("false", "kill -ABRT $$", self.env(DISPLAY=None))
        self.assertEqual(rc, -signal.SIGABRT)
        self.assertIn("DISPLAY is not set", err)

    def test_signals_reach_the_child_and_stop_quietly(self):
        self.fake_glxinfo(INTEL)
        mark = os.path.join(self.tmp, "got_int")
        for script, expected in (
                ('trap "echo INT > %s; exit 0" INT; echo up; while :; do sleep 0.05; done'
                 % mark, 0),
                ('trap - INT; echo up; while :; do sleep 0.05; done', -signal.SIGINT)):
            p = subprocess.Popen([SCRIPT, "--software-gl", "false", "/bin/sh", "-c", script],
                                 env=self.env(), stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, universal_newlines=True)
            self.assertEqual(p.stdout.readline().strip(), "up")
            p.send_signal(signal.SIGINT)  # to the wrapper alone
            try:
                out, err = p.communicate(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.communicate()
                self.fail("the wrapper did not stop on SIGINT")
            self.assertEqual(p.returncode, expected, err)
            self.assertEqual(err, "")  # a stop that was asked for is no death
        with open(mark) as f:
            self.assertEqual(f.read().strip(), "INT")

    def test_a_stop_while_the_child_starts_is_not_lost(self):
        # The child may run before Popen has returned in the wrapper. A SIGINT in that moment
        # found no child to pass it on to, and the wrapper then waited forever (seen under
        # load). Here the SIGINT comes, deterministically, inside Popen, after the child exists.
        mark = os.path.join(self.tmp, "got_int")
        child = ('trap "echo INT > %s; exit 0" INT; while :; do sleep 0.05; done' % mark)
        driver = "\n".join([
            "import importlib.util, os, signal, subprocess, sys, time",
            "spec = importlib.util.spec_from_file_location('rviz_gl', %r)" % SCRIPT,
            "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)",
            "real = subprocess.Popen",
            "def late_popen(*a, **k):",
            "    p = real(*a, **k)",
            "    time.sleep(0.5)  # the child's shell has set its trap",
            "    os.kill(os.getpid(), signal.SIGINT)",
            "    return p",
            "m.subprocess.Popen = late_popen",
            "sys.exit(m.run('false', ['/bin/sh', '-c', %r]))" % child])
        p = subprocess.Popen([sys.executable, "-c", driver], env=self.env(),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             universal_newlines=True)
        try:
            out, err = p.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.communicate()
            self.fail("a SIGINT that came while Popen returned was lost")
        self.assertEqual(p.returncode, 0, err)
        with open(mark) as f:
            self.assertEqual(f.read().strip(), "INT")

    def test_child_dies_with_a_killed_wrapper(self):
        pidfile = os.path.join(self.tmp, "child.pid")
        p = subprocess.Popen([SCRIPT, "--software-gl", "false", "/bin/sh", "-c",
                              "echo $$ > %s; while :; do sleep 0.05; done" % pidfile],
                             env=self.env())
        deadline = time.time() + 20
        while not os.path.exists(pidfile) and time.time() < deadline:
            time.sleep(0.05)
        time.sleep(0.2)
        with open(pidfile) as f:
            child = int(f.read())
        p.kill()  # roslaunch's last resort
        p.wait()
        deadline = time.time() + 10
        while time.time() < deadline:
            try:
                os.kill(child, 0)
            except ProcessLookupError:
                break
            time.sleep(0.05)
        else:
            os.kill(child, signal.SIGKILL)
            self.fail("the child outlived the wrapper")

    def test_bad_arguments(self):
        for args, rc in (([], 2), (["--software-gl", "yes", "true"], 2),
                         (["--software-gl", "1", "true"], 2), (["-h"], 0),
                         (["--software-gl", "true"], 2)):
            r = subprocess.run([SCRIPT] + args, env=self.env(), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, universal_newlines=True, timeout=30)
            self.assertEqual(r.returncode, rc, (args, r.stderr))
            if rc == 2:
                self.assertTrue("auto, true or false" in r.stderr or "no command" in r.stderr,
                                r.stderr)
        r = subprocess.run([SCRIPT, "-h"], stdout=subprocess.PIPE, universal_newlines=True)
        self.assertIn("software_gl", r.stdout)

    def test_probe_option(self):
        self.fake_glxinfo(XVFB_LLVMPIPE)
        r = subprocess.run([SCRIPT, "--probe"], env=self.env(), stdout=subprocess.PIPE,
                           universal_newlines=True, timeout=30)
        self.assertEqual(r.returncode, 0)
        self.assertIn("software OpenGL", r.stdout)
        self.fake_glxinfo(INTEL)
        r = subprocess.run([SCRIPT, "--probe"], env=self.env(), stdout=subprocess.PIPE,
                           universal_newlines=True, timeout=30)
        self.assertIn("hardware OpenGL", r.stdout)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("trailer_description", "test_rviz_gl", sys.modules[__name__])
