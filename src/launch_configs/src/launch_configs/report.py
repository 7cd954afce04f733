"""Report of one run: analysis of the bag, the theory for its parameters, Markdown + PNGs."""
import json
import os
import shutil
import sys

import numpy as np
from trailer_dynamics.kinematics import hitch_and_axle

from . import analysis, theory
from .bag_io import run_parameters


class OutputExists(RuntimeError):
    pass


def prepare_output(out_dir, force, what="report directory"):
    """Creates out_dir. An existing non-empty one is replaced only with force=True, or after
    asking on a terminal; otherwise OutputExists is raised."""
    if os.path.exists(out_dir) and (not os.path.isdir(out_dir) or os.listdir(out_dir)):
        if not force:
            if sys.stdin is not None and sys.stdin.isatty() and sys.stderr.isatty():
                sys.stderr.write("%s %s exists; overwrite it? [y/N] " % (what, out_dir))
                sys.stderr.flush()
                answer = sys.stdin.readline().strip().lower()
                if answer not in ("y", "yes"):
                    raise OutputExists("%s %s exists; not overwritten" % (what, out_dir))
            else:
                raise OutputExists("%s %s exists; pass --force to overwrite it" % (what, out_dir))
        if os.path.isdir(out_dir):
            shutil.rmtree(out_dir)
        else:
            os.remove(out_dir)
    os.makedirs(out_dir, exist_ok=True)


def apply_overrides(params, overrides):
    """Command-line values (--speed, --gains, --delay, --filter, --sample, vehicle) win over the
    run_info values; each override is noted in params['sources']."""
    for k, v in (overrides or {}).items():
        if v is None:
            continue
        params[k] = v
        params["sources"][k] = "command line"
    return params


def _peak_fits(run, lane, events, t_fit_end):
    """(fits per signal, headline signal, window): the peak fits of psi2, psi1, Y on the initial
    perturbation, or after the lane change when the perturbation gives no rate."""
    t = run["t"]
    t0, t1 = float(t[0]), float(t[-1])
    fits = {}
    for s in ("psi2", "psi1", "Y"):
        fits[s] = analysis.fit_decay_rate(t, run[s], t_start=t0, t_end=t_fit_end, name=s)
    head = next((s for s in ("psi2", "Y", "psi1") if fits[s]["rate"] is not None), "psi2")
    window = "perturbation"
    post = None
    if lane and lane.get("duration") and fits[head]["rate"] is None:
        # no initial perturbation: use the decay after the manoeuvre
        tp = lane["start"] + lane["duration"]
        if tp < t1:
            post = {s: analysis.fit_decay_rate(t, run[s] - (lane["width"] if s == "Y" else 0.0),
                                               t_start=tp, t_end=t1 if not events
                                               else min(t1, events[0]["t"]), name=s)
                    for s in ("psi2", "psi1", "Y")}
            h2 = next((s for s in ("psi2", "Y", "psi1") if post[s]["rate"] is not None), None)
            if h2:
                fits, head, window = post, h2, "after the lane change"
    return fits, head, window


def _headline_modal(run, lane, events, t_fit_end, window):
    """The headline rate: poles of the free response by the matrix pencil (all three signals),
    cross-checked by the peak fits; the peak fit stands in when the pencil finds nothing."""
    t = run["t"]
    t0, t1 = float(t[0]), float(t[-1])
    if window == "perturbation":
        mw = (t0, t_fit_end)
        sig = [run[s] for s in ("psi2", "psi1", "Y")]
    else:
        mw = (lane["start"] + lane["duration"], t1 if not events else min(t1, events[0]["t"]))
        sig = [run["psi2"], run["psi1"], run["Y"] - lane["width"]]
    return analysis.modal_fit_auto(t, sig, mw[0], mw[1])


def analyse(run, params):
    """Decay-rate fits, settling times, jackknife events, verdict. Returns a summary dict."""
    t = run["t"]
    t0, t1 = float(t[0]), float(t[-1])
    lane = params.get("lane_change")
    if lane:
        # the controller counts reference times from the first state it received, which is the
        # first state of the bag (run_info starts the plant once controller and recorder listen)
        # (in sim time that is t = 0 even if the recorder missed the very first states)
        origin = 0.0 if params.get("sim_time") else t0
        lane = dict(lane, start=origin + lane["start"])
    t_pert_end = t1
    if lane and t0 < lane["start"] < t1:
        t_pert_end = lane["start"]
    events = analysis.jackknife_events(t, run["psi2"], run["jackknifed"],
                                       params.get("jackknife_limit") or 1.2)
    t_fit_end = t_pert_end
    if events:
        t_fit_end = min(t_fit_end, events[0]["t"])
    fits, head, window = _peak_fits(run, lane, events, t_fit_end)
    modal = _headline_modal(run, lane, events, t_fit_end, window)
    use_modal = modal["rate"] is not None and modal["residual"] is not None and \
        modal["residual"] < 0.05
    head_fit = fits[head]
    if use_modal:
        head_fit = {"rate": modal["rate"], "r2": 1.0 - modal["residual"] ** 2,
                    "points": modal["order"], "message": ""}
    a0, a1 = analysis.edge_amplitudes(t, run[head], t0, t_fit_end)
    verdict, reason = analysis.classify(head_fit, events, a0, a1)
    i_pk = int(np.argmax(np.abs(run["psi2"])))
    summary = {
        "bag": os.path.abspath(run["path"]),
        "state_topic": run["state_topic"],
        "samples": int(t.size),
        "t_start": t0, "t_end": t1,
        "sample_period": float(np.median(np.diff(t))),
        "scenario": params.get("scenario", ""),
        "parameters": {k: params.get(k) for k in ("V", "P_Y", "P_psi1", "P_psi2", "tau", "T_f",
                                                  "T_s", "jackknife_limit")},
        "vehicle": params.get("vehicle"),
        "vehicle_file": params.get("vehicle_file", ""),
        "git_revision": (run.get("run_info") or {}).get("git_revision", ""),
        "fit_window": window,
        "fit_signal": "psi2, psi1, Y (matrix pencil)" if use_modal else head,
        "fits": fits,
        "modal": modal,
        "decay_rate": modal["rate"] if use_modal else fits[head]["rate"],
        "oscillation": (modal["omega"] if use_modal else fits[head]["omega"]),
        "settling_time": {
            s: analysis.settling_time(t, run[s], 0.0, t0, t_pert_end) for s in ("psi2", "Y")},
        "verdict": verdict,
        "verdict_reason": reason,
        "peak_hitch_angle": float(abs(run["psi2"][i_pk])),
        "peak_hitch_time": float(t[i_pk]),
        "jackknife_events": events,
        "lane_change": None,
        "warnings": list(run.get("warnings", [])),
    }
    st = [v for v in summary["settling_time"].values()]
    summary["settling_time_overall"] = None if any(v is None for v in st) else max(st)
    # perturbation events (rig runs: pushes at any time): the headline becomes theirs unless the
    # run is one perturbation at the start of the bag (simulation) or a lane change
    from . import rig_report

    rig_report.add_events(summary, run, params, lane)
    if lane:
        m = analysis.lane_change_metrics(t, run["Y"], lane["width"], lane["start"])
        if m:
            m.update({k: lane.get(k) for k in ("start", "duration", "length") if k in lane})
            summary["lane_change"] = m
    return summary


def add_theory(summary, params, out_dir, tool=None, chart_ranges=None, chart=True):
    """Rightmost roots and the chart for the run's parameters, if they are known."""
    missing = [k for k in ("V", "P_Y", "P_psi1", "P_psi2") if params.get(k) is None]
    if params.get("vehicle") is None:
        missing.insert(0, "vehicle parameters")
    summary["theory"] = None
    if missing:
        summary["theory_error"] = ("theory not computed: %s unknown (no run_info in the bag, or "
                                   "pass them on the command line)" % ", ".join(missing))
        return summary
    pfile, gains = theory.run_inputs(params, out_dir)
    try:
        r = theory.roots(pfile, params["V"], gains, params.get("tau"), params.get("T_f"),
                         params.get("T_s"), tool=tool)
    except theory.TheoryError as e:
        summary["theory_error"] = str(e)
        return summary
    th = dict(r)
    th["decay_rate"] = -r["max_re"]
    meas = summary.get("decay_rate")
    if meas is not None and r["max_re"] != 0:
        th["relative_error"] = (meas - th["decay_rate"]) / abs(th["decay_rate"])
    th["verdict"] = "stable" if r["stable"] else "unstable"
    th["agrees"] = (th["verdict"] == summary["verdict"])
    if chart:
        py_r, p1_r = chart_ranges or theory.default_chart_ranges(params["P_Y"], params["P_psi1"])
        try:
            c = theory.chart(pfile, params["V"], params["P_psi2"], py_r, p1_r,
                             os.path.join(out_dir, "theory", "chart.csv"), params.get("tau"),
                             params.get("T_f"), params.get("T_s"), tool=tool)
            th["chart"] = c
            th["chart_command"] = c["command"]
        except theory.TheoryError as e:
            th["chart_error"] = str(e)
    summary["theory"] = th
    return summary


# ----------------------------------------------------------------------------------- figures
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_time_histories(run, summary, path):
    plt = _plt()
    t0 = summary.get("time_origin", 0.0)
    t = run["t"] - t0
    fig, axs = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    lane = summary.get("lane_change")
    for ax, (key, label) in zip(axs, (("Y", "Y [m]"), ("psi1", "psi1 [rad]"),
                                      ("psi2", "psi2 [rad]"), ("delta", "delta [rad]"))):
        ax.plot(t, run[key], lw=1.0, label=key)
        if key == "Y" and lane:
            ax.axhline(lane["width"], color="0.5", ls="--", lw=0.8, label="target lane")
            ax.axvline(lane["start"] - t0, color="0.5", ls=":", lw=0.8)
        if key == "delta" and run.get("command") is not None:
            c = run["command"]
            ax.plot(c["t"] - t0, c["steering_angle"], lw=0.6, alpha=0.7, label="command")
            ax.legend(loc="upper right", fontsize=8)
        for e in summary["jackknife_events"]:
            ax.axvline(e["t"] - t0, color="r", lw=0.8)
        for e in summary.get("events") or [] if summary.get("analysis_mode") == "events" else []:
            ax.axvline(e["onset"] - t0, color="g", lw=0.6, ls="--")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    start = summary.get("t_start_utc")
    axs[-1].set_xlabel("t [s] from the start of the recording" +
                       (" (%s)" % start if start else ""))
    axs[0].set_title("%s: %s" % (os.path.basename(run["path"]), summary["verdict"]))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_path(run, params, path):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(run["X"], run["Y"], lw=1.2, label="car C1")
    veh = params.get("vehicle")
    if veh:
        _, (tx, ty) = hitch_and_axle(run["X"], run["Y"], run["psi1"], run["psi2"], veh["b"],
                                     veh["l_c"], veh["l_2"])
        ax.plot(tx, ty, lw=1.0, label="trailer axle T")
    ax.plot(run["X"][0], run["Y"][0], "go", label="start")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("path in the plane")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_decay(run, summary, path):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    t0 = summary.get("time_origin", 0.0)
    t = run["t"] - t0
    for s in ("psi2", "psi1", "Y"):
        f = summary["fits"][s]
        y = np.abs(run[s] - ((summary["lane_change"] or {}).get("width", 0.0)
                             if (s == "Y" and summary["fit_window"] != "perturbation") else 0.0))
        y = np.where(y > 0, y, np.nan)
        line, = ax.semilogy(t, y, lw=0.8, label="|%s|" % s)
        if f["rate"] is not None:
            tt = np.linspace(f["t_from"], f["t_to"], 50) - t0
            ax.semilogy(tt, f["amplitude"] * np.exp(-f["rate"] * (tt + t0 - f["t_from"])), "--",
                        color=line.get_color(), lw=1.5,
                        label="fit %s: %.4g 1/s" % (s, f["rate"]))
    th = summary.get("theory")
    ax.set_title("decay: fitted rate %s%s" % (
        "n/a" if summary["decay_rate"] is None else "%.4g 1/s" % summary["decay_rate"],
        "" if not th else ", theory %.4g 1/s" % th["decay_rate"]))
    ax.set_xlabel("t [s] from the start of the recording")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_chart(ax, chart, title=""):
    """Stable domain (max_re < 0, shaded) and its boundary max_re = 0 on (P_Y, P_psi1): the
    exact D-subdivision curves and regions when the chart has them, else the grid's."""
    PY, P1, M = chart["PY"], chart["Ppsi1"], chart["max_re"]
    if chart.get("boundary") is not None and chart.get("regions") is not None:
        from matplotlib.path import Path
        from matplotlib.patches import PathPatch
        for n, rings in chart["regions"]:
            if n != 0 or not rings or not rings[0]:
                continue
            verts, codes = [], []
            for ring in rings:
                pts = [tuple(v) for v in ring]
                verts += pts + [pts[0]]
                codes += [Path.MOVETO] + [Path.LINETO] * (len(pts) - 1) + [Path.CLOSEPOLY]
            ax.add_patch(PathPatch(Path(verts, codes), facecolor="#cfe3ff", edgecolor="none"))
        for kind, xs, ys in chart["boundary"]:
            if kind == "static":
                ax.plot(xs, ys, color="r", lw=0.8, ls="--")
            else:
                ax.plot(xs, ys, color="b", lw=1.5)
        ax.set_xlim(PY.min(), PY.max())
        ax.set_ylim(P1.min(), P1.max())
        ax.set_xlabel("P_Y [rad/m]")
        ax.set_ylabel("P_psi1 [-]")
        ax.set_title(title)
        return
    X, Yg = np.meshgrid(PY, P1)
    stable = np.where(np.isfinite(M), (M < 0).astype(float), np.nan)
    ax.contourf(X, Yg, stable, levels=[0.5, 1.5], colors=["#cfe3ff"])
    if np.nanmin(M) < 0 < np.nanmax(M):
        ax.contour(X, Yg, M, levels=[0.0], colors=["b"], linewidths=1.5)
    ax.axvline(0.0, color="r", lw=0.8, ls="--")  # static boundary P_Y = 0
    ax.set_xlabel("P_Y [rad/m]")
    ax.set_ylabel("P_psi1 [-]")
    ax.set_title(title)


def plot_chart_point(summary, path):
    th = summary.get("theory") or {}
    if "chart" not in th:
        return False
    plt = _plt()
    p = summary["parameters"]
    fig, ax = plt.subplots(figsize=(6, 5))
    draw_chart(ax, th["chart"], "P_psi2 = %g, V = %g m/s, tau = %g s, T_f = %g s"
               % (p["P_psi2"], p["V"], p["tau"] or 0, p["T_f"] or 0))
    ok = summary["verdict"] == "stable"
    ax.plot([p["P_Y"]], [p["P_psi1"]], "o" if ok else "x", ms=9, mew=2,
            color="g" if ok else "r", label="this run: %s" % summary["verdict"])
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


# ---------------------------------------------------------------------------------- markdown
def _f(v, fmt="%.4g"):
    return "n/a" if v is None else fmt % v


def _md_header(summary):
    """The report's title and its table of the run (bag, vehicle, parameters)."""
    p = summary["parameters"]
    L = []
    L.append("# Run report: %s\n" % os.path.basename(summary["bag"]))
    L.append("| | |\n|---|---|")
    L.append("| bag | `%s` |" % summary["bag"])
    L.append("| scenario | %s |" % (summary["scenario"] or "unknown"))
    L.append("| vehicle file | `%s` |" % (summary["vehicle_file"] or "unknown"))
    L.append("| git revision | %s |" % (summary["git_revision"] or "unknown"))
    L.append("| state topic | `%s`, %d samples, t = %.3f ... %.3f s, period %.4g s |" % (
        summary["state_topic"], summary["samples"], summary["t_start"], summary["t_end"],
        summary["sample_period"]))
    if summary.get("t_start_utc"):
        L.append("| recording start | %s (times below are from this start) |"
                 % summary["t_start_utc"])
    L.append("| V | %s m/s |" % _f(p["V"]))
    L.append("| gains P_Y, P_psi1, P_psi2 | %s, %s, %s |" % (_f(p["P_Y"]), _f(p["P_psi1"]),
                                                          _f(p["P_psi2"])))
    L.append("| delay tau, filter T_f, sample T_s | %s s, %s s, %s s |" % (
        _f(p["tau"]), _f(p["T_f"]), _f(p["T_s"])))
    L.append("")
    return L


def _md_result(summary):
    """The Result section: verdict, rate, settling, peak, jackknifes, lane change, poles, the rig
    events and the peak fits."""
    L = ["## Result\n"]
    L.append("**Verdict: %s** (%s).\n" % (summary["verdict"], summary["verdict_reason"]))
    L.append("- fitted decay rate (%s, %s window): %s 1/s" % (
        summary["fit_signal"], summary["fit_window"], _f(summary["decay_rate"])))
    st = summary["settling_time"]
    L.append("- settling time (2 %% band) of psi2: %s s, of Y: %s s" % (
        _f(st["psi2"], "%.3f") if st["psi2"] is not None else "not settled",
        _f(st["Y"], "%.3f") if st["Y"] is not None else "not settled"))
    L.append("- peak hitch angle |psi2|: %.4g rad (%.2f deg) at t = %.3f s" % (
        summary["peak_hitch_angle"], np.degrees(summary["peak_hitch_angle"]),
        summary["peak_hitch_time"] - (summary.get("time_origin") or 0.0)
        if summary.get("t_start_utc") else summary["peak_hitch_time"]))
    if summary["jackknife_events"]:
        L.append("- jackknife events: " + "; ".join(
            "t = %.3f s (psi2 = %.3f rad, %s)" % (e["t"], e["psi2"], e["source"])
            for e in summary["jackknife_events"]))
    else:
        L.append("- jackknife events: none")
    lc = summary.get("lane_change")
    if lc:
        L.append("- lane change to Y = %.3f m from t = %.2f s: final error %.4g m, overshoot "
                 "%.4g m, settling time %s" % (
                     lc["width"], lc["start"], lc["final_error"], lc["overshoot"],
                     "%.3f s" % lc["settling_time"] if lc["settling_time"] is not None
                     else "not settled"))
    m = summary.get("modal") or {}
    if m.get("rate") is not None and summary.get("analysis_mode") != "events":
        L.append("- poles of the free response (matrix pencil on psi2, psi1, Y over %.2f ... "
                 "%.2f s, order %d, relative residual %.2g): %s" % (
                     m["t_from"], m["t_to"], m["order"], m["residual"] or 0.0,
                     ", ".join("%.5g%+.5gi (share %.2g)" % p for p in m["poles"]
                               if p[2] >= 1e-2)))
    from . import rig_report

    L.extend(rig_report.markdown(summary))
    if summary.get("analysis_mode") != "events":
        L.append("\nPeak fits (log of the |x| peaks, one per half-cycle), per signal:")
        L.append("\n| signal | rate [1/s] | method | points | r^2 | window [s] | omega [rad/s] |")
        L.append("|---|---|---|---|---|---|---|")
    for s, f in (summary["fits"] if summary.get("analysis_mode") != "events" else {}).items():
        L.append("| %s | %s | %s | %d | %s | %s | %s |" % (
            s, _f(f["rate"]), f["method"] or f["message"], f["points"], _f(f["r2"], "%.6f"),
            "n/a" if f["t_from"] is None else "%.2f ... %.2f" % (f["t_from"], f["t_to"]),
            _f(f["omega"])))
    return L


def _md_theory(summary):
    """The Theory section: rightmost roots and the comparison with the measured rate."""
    L = ["\n## Theory (linearised closed loop, same parameters)\n"]
    th = summary.get("theory")
    if th:
        L.append("- rightmost root real part: %.6g 1/s -> %s; theoretical decay rate %.6g 1/s"
                 % (th["max_re"], th["verdict"], th["decay_rate"]))
        if th.get("relative_error") is not None:
            L.append("- measured vs theory: %+.2f %%" % (100 * th["relative_error"]))
        L.append("- verdicts %s" % ("agree" if th["agrees"] else "DISAGREE"))
        L.append("- command: `%s`\n" % th["command"])
        L.append("| # | re | im |\n|---|---|---|")
        for k, (re, im) in enumerate(th["roots"]):
            L.append("| %d | %.6g | %.6g |" % (k + 1, re, im))
        if th.get("chart_error"):
            L.append("\nchart not drawn: %s" % th["chart_error"])
    else:
        L.append(summary.get("theory_error", "theory not computed"))
    return L


def write_markdown(summary, path, figures):
    L = _md_header(summary) + _md_result(summary) + _md_theory(summary)
    L.append("\n## Figures\n")
    for title, fname in figures:
        L.append("### %s\n\n![%s](%s)\n" % (title, title, fname))
    if summary["warnings"]:
        L.append("## Warnings\n")
        for w in summary["warnings"]:
            L.append("- %s" % w)
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")


def _jsonable(o):
    if isinstance(o, dict):
        return {k: _jsonable(v) for k, v in o.items() if k != "chart"}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return o


def make_report(run, out_dir, overrides=None, tool=None, theory_enabled=True, chart=True,
                chart_ranges=None, figures=True, identify=True):
    """Analyses a run (from bag_io.read_run), writes out_dir/report.md, summary.json and PNGs.
    out_dir must exist (see prepare_output). Returns the summary."""
    params = apply_overrides(run_parameters(run), overrides)
    summary = analyse(run, params)
    if theory_enabled:
        add_theory(summary, params, out_dir, tool=tool, chart_ranges=chart_ranges, chart=chart)
    else:
        summary["theory"] = None
        summary["theory_error"] = "theory not requested (--no-theory)"
    from . import rig_report

    rig_report.add_link_and_identification(summary, run, params, out_dir, tool,
                                           identify and theory_enabled)
    figs = []
    if figures:
        plot_time_histories(run, summary, os.path.join(out_dir, "time_histories.png"))
        figs.append(("Time histories of Y, psi1, psi2, delta", "time_histories.png"))
        plot_path(run, params, os.path.join(out_dir, "path.png"))
        figs.append(("Path in the plane", "path.png"))
        plot_decay(run, summary, os.path.join(out_dir, "decay.png"))
        figs.append(("Decay-rate fit", "decay.png"))
        if plot_chart_point(summary, os.path.join(out_dir, "chart.png")):
            figs.append(("Gain point on the stability chart", "chart.png"))
        if rig_report.plot_events(run, summary, os.path.join(out_dir, "events.png")):
            figs.append(("Perturbation events from their onsets", "events.png"))
    write_markdown(summary, os.path.join(out_dir, "report.md"), figs)
    js = _jsonable(summary)
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(js, f, indent=1, sort_keys=True)
    return summary
