"""Report of a paper-003 run (vsc_delay: single vehicle, delayed yaw-moment control): time
histories of v, r, M_z, beta (like paper 003 Fig. 8), the decay of the perturbation about the
equilibrium, and the theory from `vsc_stability roots` for the same parameters."""
import json
import os
import shlex
import subprocess

import numpy as np

from . import analysis
from .bag_io import _num, _walk

VSC_KEYS = ("m", "I_z", "a", "b", "C_f", "C_r", "mu_f", "mu_r")
TYRE_KEYS = ("p_Cy1", "p_Dy1", "p_Dy2", "p_Dy3", "p_Ey1", "p_Ey2", "p_Ey3", "p_Ey4", "p_Ky1",
             "p_Ky2", "p_Ky3", "F_z0", "gamma")


def vehicle_parameters(run):
    """From run_info: vehicle (dict of VSC_KEYS, g, tyre), u, delta, tyre_model, k_v, k_r, tau,
    perturb_time."""
    out = {"vehicle": None, "u": None, "delta": None, "tyre_model": "pac2002", "k_v": None,
           "k_r": None, "tau": 0.0, "perturb_time": None, "scenario": "", "vehicle_file": ""}
    info = run.get("run_info") or {}
    out["scenario"] = info.get("scenario", "")
    out["vehicle_file"] = info.get("vehicle_file", "")
    for _, d in _walk(info.get("parameters") or {}):
        if all(k in d for k in VSC_KEYS) and "u" in d and out["vehicle"] is None:
            veh = {k: _num(d[k]) for k in VSC_KEYS}
            if all(v is not None for v in veh.values()):
                veh["g"] = _num(d.get("g")) or 9.81
                if isinstance(d.get("tyre"), dict):
                    veh["tyre"] = {k: _num(v) for k, v in d["tyre"].items() if k in TYRE_KEYS}
                out["vehicle"] = veh
                out["u"] = _num(d.get("u"))
                out["delta"] = _num(d.get("delta"))
                if isinstance(d.get("tyre_model"), str):
                    out["tyre_model"] = d["tyre_model"]
                p = d.get("perturb")
                if isinstance(p, dict) and _num(p.get("time")) is not None:
                    out["perturb_time"] = _num(p["time"])
        if "k_v" in d and "k_r" in d and out["k_v"] is None:
            out["k_v"], out["k_r"] = _num(d["k_v"]), _num(d["k_r"])
            out["tau"] = _num(d.get("tau")) or 0.0
    return out


def analyse(run, params):
    t = run["t"]
    t0, t1 = float(t[0]), float(t[-1])
    tp = params.get("perturb_time")
    start = t0 if tp is None or not (t0 <= tp < t1) else tp
    tail = t >= t1 - 0.05 * (t1 - t0)
    v0, r0 = float(np.mean(run["v"][tail])), float(np.mean(run["r"][tail]))
    dv, dr = run["v"] - v0, run["r"] - r0
    # the feedback acts from start + tau on; before that the response is open loop
    after = t > start + (params.get("tau") or 0.0) + 1e-9
    fits = {"v": analysis.fit_decay_rate(t[after], dv[after], name="v"),
            "r": analysis.fit_decay_rate(t[after], dr[after], name="r")}
    modal = analysis.modal_fit_auto(t[after], [dv[after], dr[after]])
    use_modal = modal["rate"] is not None and (modal["residual"] or 1.0) < 0.05
    head = {"rate": modal["rate"], "r2": 1 - modal["residual"] ** 2, "points": modal["order"]} \
        if use_modal else fits["r"]
    a0, a1 = analysis.edge_amplitudes(t[after], dr[after])
    verdict, reason = analysis.classify(head, [], a0, a1)
    return {
        "bag": os.path.abspath(run["path"]), "kind": "vehicle", "state_topic": run["state_topic"],
        "samples": int(t.size), "t_start": t0, "t_end": t1, "perturb_time": start,
        "equilibrium": {"v": v0, "r": r0},
        "parameters": {k: params.get(k) for k in ("u", "delta", "tyre_model", "k_v", "k_r",
                                                  "tau")},
        "scenario": params.get("scenario", ""), "vehicle_file": params.get("vehicle_file", ""),
        "git_revision": (run.get("run_info") or {}).get("git_revision", ""),
        "fits": fits, "modal": modal,
        "decay_rate": head.get("rate"),
        "settling_time": {"v": analysis.settling_time(t, dv, 0.0, start),
                          "r": analysis.settling_time(t, dr, 0.0, start)},
        "peak_yaw_moment": float(np.max(np.abs(run["M_z"]))),
        "verdict": verdict, "verdict_reason": reason, "warnings": list(run.get("warnings", [])),
        "theory": None,
    }


def add_theory(summary, params, out_dir, tool=None, timeout=300):
    missing = [k for k in ("vehicle", "u", "delta", "k_v", "k_r") if params.get(k) is None]
    if missing:
        summary["theory_error"] = "theory not computed: %s unknown" % ", ".join(missing)
        return summary
    tdir = os.path.join(out_dir, "theory")
    os.makedirs(tdir, exist_ok=True)
    pf = os.path.join(tdir, "vehicle.yaml")
    veh = params["vehicle"]
    with open(pf, "w") as f:
        f.write("# Vehicle parameters the run was made with (from its run_info topic).\n")
        for k in VSC_KEYS + ("g",):
            f.write("%s: %r\n" % (k, float(veh[k])))
        if veh.get("tyre"):
            f.write("tyre:\n")
            for k, v in veh["tyre"].items():
                f.write("  %s: %r\n" % (k, float(v)))
    base = shlex.split(tool or os.environ.get("VSC_STABILITY") or "rosrun vsc_delay vsc_stability")
    cmd = base + ["roots", "--params", pf, "--speed", repr(params["u"]), "--steer",
                  repr(params["delta"]), "--gains", "%r,%r" % (params["k_v"], params["k_r"]),
                  "--delay", repr(params["tau"] or 0.0), "--count", "6"]
    if params.get("tyre_model") == "linear":
        cmd.append("--linear")
    cmd.append("--json")
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        if r.returncode != 0:
            raise RuntimeError("exited with %d: %s" % (r.returncode, (r.stderr or r.stdout)
                                                       .strip().splitlines()[-1:]))
        j = json.loads(r.stdout)
        th = {"roots": [(float(z["re"]), float(z["im"])) for z in j["roots"]],
              "max_re": float(j["max_re"]), "stable": bool(j["stable"]),
              "command": " ".join(shlex.quote(c) for c in cmd)}
    except (OSError, subprocess.TimeoutExpired, RuntimeError, ValueError, KeyError) as e:
        summary["theory_error"] = "%s: %s" % (" ".join(cmd[:3]), e)
        return summary
    th["decay_rate"] = -th["max_re"]
    th["verdict"] = "stable" if th["stable"] else "unstable"
    th["agrees"] = th["verdict"] == summary["verdict"]
    if summary["decay_rate"] is not None and th["max_re"] != 0:
        th["relative_error"] = (summary["decay_rate"] - th["decay_rate"]) / abs(th["decay_rate"])
    summary["theory"] = th
    return summary


def plot(run, summary, out_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = run["t"]
    fig, axs = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    eq = summary["equilibrium"]
    for ax, (k, lab) in zip(axs, (("v", "v [m/s]"), ("r", "r [rad/s]"), ("M_z", "M_z [N m]"),
                                  ("beta", "beta [rad]"))):
        ax.plot(t, run[k], lw=1.0)
        if k in eq:
            ax.axhline(eq[k], color="0.5", ls="--", lw=0.8)
        ax.axvline(summary["perturb_time"], color="0.5", ls=":", lw=0.8)
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axs[-1].set_xlabel("t [s]")
    axs[0].set_title("%s: %s" % (os.path.basename(run["path"]), summary["verdict"]))
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "time_histories.png"), dpi=110)
    plt.close(fig)


def make_report(run, out_dir, tool=None, theory_enabled=True):
    params = vehicle_parameters(run)
    s = analyse(run, params)
    if theory_enabled:
        add_theory(s, params, out_dir, tool)
    else:
        s["theory_error"] = "theory not requested (--no-theory)"
    plot(run, s, out_dir)
    f = lambda v, fmt="%.4g": "n/a" if v is None else fmt % v  # noqa: E731
    p = s["parameters"]
    L = ["# Run report (vehicle stability control): %s\n" % os.path.basename(s["bag"]),
         "- scenario %s, vehicle file `%s`, git %s" % (s["scenario"] or "unknown",
                                                      s["vehicle_file"] or "unknown",
                                                      s["git_revision"] or "unknown"),
         "- u = %s m/s, delta = %s rad, tyres %s, k_v = %s, k_r = %s, tau = %s s" % (
             f(p["u"]), f(p["delta"]), p["tyre_model"], f(p["k_v"]), f(p["k_r"]), f(p["tau"])),
         "- equilibrium (end of run): v0 = %.5g m/s, r0 = %.5g rad/s; perturbation at t = %.3f s"
         % (s["equilibrium"]["v"], s["equilibrium"]["r"], s["perturb_time"]),
         "\n**Verdict: %s** (%s).\n" % (s["verdict"], s["verdict_reason"]),
         "- decay rate of the perturbation: %s 1/s" % f(s["decay_rate"]),
         "- settling time (2 %%): v %s s, r %s s" % (f(s["settling_time"]["v"], "%.3f"),
                                                    f(s["settling_time"]["r"], "%.3f")),
         "- peak |M_z|: %.4g N m" % s["peak_yaw_moment"]]
    th = s.get("theory")
    if th:
        L.append("- theory: rightmost root %.6g%+.6gi -> %s, decay rate %.6g 1/s%s" % (
            th["roots"][0][0], th["roots"][0][1], th["verdict"], th["decay_rate"],
            "" if th.get("relative_error") is None else
            " (measured %+.2f %%)" % (100 * th["relative_error"])))
        L.append("- command: `%s`" % th["command"])
    else:
        L.append("- %s" % s.get("theory_error", "theory not computed"))
    L.append("\n![time histories](time_histories.png)\n")
    for w in s["warnings"]:
        L.append("- warning: %s" % w)
    with open(os.path.join(out_dir, "report.md"), "w") as fh:
        fh.write("\n".join(L) + "\n")
    from .report import _jsonable

    with open(os.path.join(out_dir, "summary.json"), "w") as fh:
        json.dump(_jsonable(s), fh, indent=1, sort_keys=True)
    return s
