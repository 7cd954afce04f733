"""The theory for a run's parameters: trailer_stability (package trailer_control) as a subprocess.

Interface (doc/interfaces.md):
  trailer_stability roots --params F --speed V --gains PY,Ppsi1,Ppsi2 [--delay TAU] --json
  trailer_stability chart --params F --speed V --ppsi2 P --py A:B:N --ppsi1 A:B:N [--delay TAU]
                          --out chart.csv
plus the extension flags --filter T_f, --sample T_s (issue 4) and --lag T_a (actuator lag),
passed only when non-zero.
The tool is found with `rosrun trailer_control trailer_stability` unless $TRAILER_STABILITY or
the tool argument names an executable.
"""
import csv
import json
import os
import shlex
import subprocess

import numpy as np

from .bag_io import VEHICLE_KEYS


class TheoryError(RuntimeError):
    pass


def tool_command(tool=None):
    tool = tool or os.environ.get("TRAILER_STABILITY")
    if tool:
        return shlex.split(tool)
    return ["rosrun", "trailer_control", "trailer_stability"]


def write_vehicle_file(vehicle, path):
    with open(path, "w") as f:
        f.write("# Vehicle parameters the run was made with (from its run_info topic).\n")
        for k in VEHICLE_KEYS:
            f.write("%s: %r\n" % (k, float(vehicle[k])))
    return path


def run_inputs(params, out_dir):
    """The vehicle file (out_dir/theory/vehicle.yaml, written from params['vehicle']) and the
    gains (P_Y, P_psi1, P_psi2) of a run, for the commands below."""
    tdir = os.path.join(out_dir, "theory")
    os.makedirs(tdir, exist_ok=True)
    pfile = write_vehicle_file(params["vehicle"], os.path.join(tdir, "vehicle.yaml"))
    return pfile, (params["P_Y"], params["P_psi1"], params["P_psi2"])


def _loop_flags(tau, T_f, T_s, T_a=0.0):
    flags = ["--delay", repr(float(tau or 0.0))]
    if T_f:
        flags += ["--filter", repr(float(T_f))]
    if T_s:
        flags += ["--sample", repr(float(T_s))]
    if T_a:
        flags += ["--lag", repr(float(T_a))]
    return flags


def _run(cmd, timeout):
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except FileNotFoundError as e:
        raise TheoryError("cannot start %s (%s)" % (cmd[0], e))
    except subprocess.TimeoutExpired:
        raise TheoryError("%s did not finish within %d s" % (" ".join(cmd), timeout))
    if r.returncode != 0:
        msg = (r.stderr.strip() or r.stdout.strip()).splitlines()
        raise TheoryError("%s exited with %d: %s" % (" ".join(cmd), r.returncode,
                                                     msg[-1] if msg else "(no message)"))
    return r


def roots(params_file, V, gains, tau=0.0, T_f=0.0, T_s=0.0, count=6, tool=None, timeout=120,
          T_a=0.0):
    """Rightmost roots: dict roots [(re, im)], max_re, stable, command."""
    cmd = tool_command(tool) + ["roots", "--params", params_file, "--speed", repr(float(V)),
                                "--gains", "%r,%r,%r" % tuple(float(g) for g in gains),
                                "--count", str(int(count)), "--json"] + _loop_flags(tau, T_f, T_s, T_a)
    r = _run(cmd, timeout)
    try:
        j = json.loads(r.stdout)
        rts = [(float(z["re"]), float(z["im"])) for z in j["roots"]]
        return {"roots": rts, "max_re": float(j["max_re"]), "stable": bool(j["stable"]),
                "command": " ".join(shlex.quote(c) for c in cmd)}
    except (ValueError, KeyError, TypeError) as e:
        raise TheoryError("unexpected output of %s (%s): %r" % (cmd[0], e, r.stdout[:200]))


def chart(params_file, V, P_psi2, py_range, ppsi1_range, out_csv, tau=0.0, T_f=0.0, T_s=0.0,
          tool=None, timeout=1800, T_a=0.0):
    """Stability chart over (P_Y, P_psi1): dict PY (1-D), Ppsi1 (1-D), max_re (2-D [i_psi1, i_py]),
    unstable (2-D), command. Ranges are (a, b, n)."""
    rng = lambda r: "%r:%r:%d" % (float(r[0]), float(r[1]), int(r[2]))  # noqa: E731
    cmd = tool_command(tool) + ["chart", "--params", params_file, "--speed", repr(float(V)),
                                "--ppsi2", repr(float(P_psi2)), "--py", rng(py_range),
                                "--ppsi1", rng(ppsi1_range), "--out", out_csv] + \
        _loop_flags(tau, T_f, T_s, T_a)
    _run(cmd, timeout)
    res = read_chart_csv(out_csv)
    res["command"] = " ".join(shlex.quote(c) for c in cmd)
    # The exact boundaries of the same window (D-subdivision); the grid stays for the levels.
    win = lambda r: "%r:%r" % (float(r[0]), float(r[1]))  # noqa: E731
    bcsv = (out_csv[:-4] if out_csv.endswith(".csv") else out_csv) + "_boundary.csv"
    bcmd = tool_command(tool) + ["boundary", "--params", params_file, "--speed", repr(float(V)),
                                 "--ppsi2", repr(float(P_psi2)), "--py", win(py_range),
                                 "--ppsi1", win(ppsi1_range), "--out", bcsv, "--json"] + \
        _loop_flags(tau, T_f, T_s, T_a)
    try:
        j = json.loads(_run(bcmd, timeout).stdout)
        res["regions"] = [(int(g["unstable_roots"]), [g["vertices"]] + list(g["holes"]))
                          for g in j["regions"]]
        res["boundary"] = read_boundary_csv(bcsv)
    except (TheoryError, ValueError, KeyError, TypeError) as e:
        res["boundary_error"] = str(e)
    return res


def read_boundary_csv(path):
    """Curves of a `trailer_stability boundary` CSV: list of (kind, [PY...], [Ppsi1...])
    (delay_stability's reader of the tools' boundary CSV)."""
    from delay_stability.boundary_csv import read_boundary

    xn, yn, curves = read_boundary(path)
    if (xn, yn) != ("PY", "Ppsi1"):
        raise TheoryError("boundary %s: axes %s, %s (allowed: PY, Ppsi1)" % (path, xn, yn))
    return curves


def read_chart_csv(path):
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise TheoryError("cannot read chart %s (%s)" % (path, e))
    if not rows or not {"PY", "Ppsi1", "max_re"} <= set(rows[0].keys()):
        raise TheoryError("chart %s lacks the columns PY,Ppsi1,max_re" % path)
    py = np.array([float(r["PY"]) for r in rows])
    p1 = np.array([float(r["Ppsi1"]) for r in rows])
    mr = np.array([float(r["max_re"]) for r in rows])
    un = np.array([float(r.get("unstable_roots", "nan") or "nan") for r in rows])
    PY = np.unique(py)
    P1 = np.unique(p1)
    M = np.full((P1.size, PY.size), np.nan)
    U = np.full((P1.size, PY.size), np.nan)
    iy = np.searchsorted(PY, py)
    i1 = np.searchsorted(P1, p1)
    M[i1, iy] = mr
    U[i1, iy] = un
    return {"PY": PY, "Ppsi1": P1, "max_re": M, "unstable": U}


def default_chart_ranges(P_Y, P_psi1, n=41):
    """A window around the run's gain point that includes the static boundary P_Y = 0."""
    a = abs(P_Y) if P_Y else 1.0
    c = abs(P_psi1) if P_psi1 else 1.0
    return ((-4.0 * a - 0.3, 0.5 * a + 0.1, n), (-0.5 * c - 1.0, 2.5 * c + 1.0, n))
