#!/usr/bin/python3
"""Runs rviz with OpenGL that works on this display (the launch-prefix of rviz's <node>).

  rviz_gl.py [--software-gl auto|true|false] [--] COMMAND [ARG ...]
  rviz_gl.py --probe                  (prints what `auto` would choose here, exit 0)

software_gl (the launch argument of every launch file that starts rviz):
  auto   probe the display with `glxinfo -B` (Debian mesa-utils). A software renderer
         (llvmpipe, softpipe, swrast, ...), no renderer at all, no direct rendering, or a probe
         that cannot run: COMMAND gets software OpenGL, and this says so once.
  true   software OpenGL (the launch file sets LIBGL_ALWAYS_SOFTWARE=1 for rviz alone).
Software OpenGL: LIBGL_ALWAYS_SOFTWARE=1 and no LIBGL_ALWAYS_INDIRECT (indirect GLX, the old
advice for `ssh -X`, which most X servers refuse; Mesa's software renderer draws over any X
connection).
  false  COMMAND runs with the environment as it is (the display's own OpenGL).
When COMMAND dies (a signal or a non-zero exit that was not asked for), one line on stderr names
the likely cause and the launch argument to try. The exit status is COMMAND's; a COMMAND killed
by a signal makes this process die of the same signal, so roslaunch reports the same death.
Signals to this process (roslaunch's SIGINT/SIGTERM) are passed on to COMMAND.
Exit status 2 on bad arguments. Python standard library only, /usr/bin/python3.
"""

import argparse
import os
import re
import resource
import signal
import subprocess
import sys

MODES = ("auto", "true", "false")
SOFTWARE_RENDERERS = re.compile(
    r"llvmpipe|softpipe|swrast|software rasterizer|lavapipe|basic render driver", re.I)
PROBE_TIMEOUT = 10.0  # [s]
FORWARDED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT)


def say(text):
    sys.stderr.write("rviz_gl: %s\n" % text)
    sys.stderr.flush()


class Probe:
    """What `glxinfo -B` said about the display.

    kind: 'hardware' (an accelerated renderer), 'software' (a software renderer or no direct
    rendering), 'no_visual' (the display offers no OpenGL visual), 'no_display' (it cannot be
    opened), 'unavailable' (the probe could not run). software: whether `auto` chooses software
    GL. detail: for the messages."""

    def __init__(self, kind, detail, renderer=None):
        self.kind = kind
        self.detail = detail
        self.renderer = renderer

    @property
    def software(self):
        return self.kind != "hardware"

    def __repr__(self):
        return "Probe(%r, %r, %r)" % (self.kind, self.detail, self.renderer)


def decide(output, returncode):
    """The Probe of glxinfo -B's combined output and exit status (None: it did not run;
    `output` then says why)."""
    if returncode is None:
        return Probe("unavailable", "glxinfo could not run (%s)" % output.strip())
    text = output or ""
    if re.search(r"unable to open display|can't open display|cannot open display", text, re.I):
        return Probe("no_display", "glxinfo cannot open the X display")
    if re.search(r"couldn't find RGB GLX visual|no GLX visual|GLX extension missing|"
                 r"extension \"GLX\" missing", text, re.I):
        return Probe("no_visual", "the X display offers no OpenGL (GLX) visual")
    m = re.search(r"^[ \t]*OpenGL renderer string:[ \t]*(.*?)[ \t]*$", text, re.M)
    renderer = m.group(1) if m else None
    if not renderer:
        if returncode != 0:
            return Probe("unavailable", "glxinfo failed (exit status %d)" % returncode)
        return Probe("software", "glxinfo reports no OpenGL renderer")
    if returncode != 0:
        return Probe("unavailable", "glxinfo failed (exit status %d)" % returncode, renderer)
    if re.search(r"^[ \t]*direct rendering:[ \t]*no\b", text, re.M | re.I):
        return Probe("software", "no direct rendering (renderer %s)" % renderer, renderer)
    if SOFTWARE_RENDERERS.search(renderer):
        return Probe("software", "software renderer %s" % renderer, renderer)
    if re.search(r"^[ \t]*Accelerated:[ \t]*no\b", text, re.M | re.I):
        return Probe("software", "renderer %s is not accelerated" % renderer, renderer)
    return Probe("hardware", "renderer %s" % renderer, renderer)


def probe(env):
    """Runs glxinfo -B with `env` (the environment rviz would get)."""
    if not env.get("DISPLAY"):
        return Probe("no_display", "DISPLAY is not set")
    try:
        r = subprocess.run(["glxinfo", "-B"], env=env, stdin=subprocess.DEVNULL,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           timeout=PROBE_TIMEOUT, universal_newlines=True, errors="replace")
    except FileNotFoundError:
        return decide("glxinfo not found: Debian package mesa-utils", None)
    except subprocess.TimeoutExpired:
        return decide("no answer within %g s" % PROBE_TIMEOUT, None)
    except OSError as e:
        return decide(str(e), None)
    return decide(r.stdout, r.returncode)


def software_in(env):
    value = env.get("LIBGL_ALWAYS_SOFTWARE", "")
    return value not in ("", "0", "false")


def death_line(status, mode, env, found):
    """The one line printed when COMMAND died: status (Popen.returncode, < 0: a signal), the
    mode, COMMAND's environment and the Probe (None if none was run)."""
    if status < 0:
        try:
            how = "signal %d (%s)" % (-status, signal.Signals(-status).name)
        except ValueError:
            how = "signal %d" % -status
    else:
        how = "exit status %d" % status
    display = env.get("DISPLAY", "")
    if not display:
        return ("rviz died (%s): no X display (DISPLAY is not set); run it from a desktop "
                "session, or try rviz:=false" % how)
    if found is not None and found.kind == "no_display":
        return ("rviz died (%s): X display %s cannot be opened (X server gone, or no "
                "permission: xhost / XAUTHORITY); try rviz:=false" % (how, display))
    if found is not None and found.kind == "no_visual":
        return ("rviz died (%s): X display %s offers no OpenGL visual (a 24-bit display is "
                "needed, e.g. Xvfb -screen 0 1280x720x24); software_gl cannot help, try "
                "rviz:=false" % (how, display))
    if software_in(env):
        return ("rviz died (%s) with software OpenGL (LIBGL_ALWAYS_SOFTWARE=1) on %s: likely "
                "Mesa's software driver is missing or broken (Debian libgl1-mesa-dri); with a "
                "working GPU driver try software_gl:=false" % (how, display))
    renderer = " (%s)" % found.renderer if found is not None and found.renderer else ""
    if env.get("LIBGL_ALWAYS_INDIRECT"):
        renderer += " through indirect GLX (LIBGL_ALWAYS_INDIRECT)"
    return ("rviz died (%s) with the display's OpenGL%s on %s: likely no working hardware "
            "OpenGL (virtual machine, remote desktop, WSL, GPU driver); try software_gl:=true"
            % (how, renderer, display))


def _die_like(status):
    """Exits with COMMAND's status; for a signal, dies of it (without a core dump)."""
    if status >= 0:
        sys.exit(status)
    sig = -status
    try:
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    except (ValueError, OSError):
        pass
    signal.signal(sig, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, [sig])
    os.kill(os.getpid(), sig)
    sys.exit(128 + sig)  # a signal that does not kill (e.g. SIGCHLD) ends up here


def _child_setup():
    """COMMAND dies with this process (if roslaunch kills it with SIGKILL)."""
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def use_software(env):
    """Software OpenGL in `env`; returns what changed (for the message)."""
    env["LIBGL_ALWAYS_SOFTWARE"] = "1"
    if env.pop("LIBGL_ALWAYS_INDIRECT", None) is not None:
        return "LIBGL_ALWAYS_SOFTWARE=1, LIBGL_ALWAYS_INDIRECT unset"
    return "LIBGL_ALWAYS_SOFTWARE=1"


def run(mode, command):
    env = dict(os.environ)
    found = None
    if mode == "true":
        use_software(env)
    elif mode == "auto" and not software_in(env):
        found = probe(env)
        if found.software:
            changed = use_software(env)
            say("%s on %s: rviz uses software OpenGL (%s); software_gl:=false keeps the "
                "display's OpenGL" % (found.detail, env.get("DISPLAY") or "no display", changed))
    elif mode == "auto":
        use_software(env)
    stopping = []
    pending = []  # signals that came before Popen returned, when there was no child to tell
    child = None

    def forward(sig, _frame):
        stopping.append(sig)
        if child is None:
            pending.append(sig)
        elif child.poll() is None:
            try:
                child.send_signal(sig)
            except OSError:
                pass

    for sig in FORWARDED:
        signal.signal(sig, forward)
    try:
        child = subprocess.Popen(command, env=env, preexec_fn=_child_setup)
    except OSError as e:
        say("cannot run %s: %s" % (command[0], e))
        return 127
    # The child may already run (and answer) before Popen returns: a stop asked for in that
    # moment is passed on now, or it would be lost and this process would wait forever.
    while pending:
        sig = pending.pop(0)
        if child.poll() is None:
            try:
                child.send_signal(sig)
            except OSError:
                pass
    while True:
        try:
            status = child.wait()
            break
        except InterruptedError:
            continue
    if status != 0 and not stopping:
        if found is None and mode != "auto":
            found = probe(env) if env.get("DISPLAY") else None
        say(death_line(status, mode, env, found))
    return status


def main(argv):
    ap = argparse.ArgumentParser(
        prog="rviz_gl.py", description=__doc__.split("\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n".join(__doc__.split("\n")[4:]))
    ap.add_argument("--software-gl", default="auto", metavar="MODE",
                    help="auto | true | false (default auto)")
    ap.add_argument("--probe", action="store_true",
                    help="print what auto chooses on this display and exit")
    ap.add_argument("command", nargs=argparse.REMAINDER, help="rviz and its arguments")
    args = ap.parse_args(argv)
    if args.software_gl not in MODES:
        ap.error("--software-gl must be auto, true or false, not %r" % args.software_gl)
    if args.probe:
        found = probe(dict(os.environ))
        print("%s: %s -> %s OpenGL" % (found.kind, found.detail,
                                       "software" if found.software else "hardware"))
        return 0
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        ap.error("no command given (e.g. rviz -d config.rviz)")
    return run(args.software_gl, command)


if __name__ == "__main__":
    _die_like(main(sys.argv[1:]))
