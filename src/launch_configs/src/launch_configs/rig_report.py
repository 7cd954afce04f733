"""The event part of bag_report (rig runs: pushes at any time, noise, wall-clock stamps): the
event analysis in the summary, the identified delay and lag with their theory, the event table
and the event plots. report.py calls these hooks; the analysis itself is events.py and
rig_ident.py."""
import datetime

import numpy as np

from . import events as ev_mod
from . import rig_ident, theory


def utc(t):
    """ISO 8601 UTC of a stamp [s], or '' for sim time near 0."""
    if t is None or t < 1e8:
        return ""
    return datetime.datetime.fromtimestamp(t, datetime.timezone.utc).isoformat(
        timespec="milliseconds")


def add_events(summary, run, params, lane):
    """Adds events, event_summary, noise_floor, time origin; for a run that is not a single
    perturbation at the start of the bag (a rig run) the headline (verdict, decay_rate,
    settling time, peak) becomes the events'. Lane-change runs keep the old headline."""
    t = run["t"]
    summary["time_origin"] = float(t[0])
    summary["t_start_utc"] = utc(float(t[0]))
    if lane:  # a lane change: the whole-run analysis as before, no events
        summary.update(analysis_mode="whole run", events=[], event_summary=None,
                       noise_floor=None, quiet_fraction=None)
        return summary
    res = ev_mod.analyse_events(run, params.get("jackknife_limit") or 1.2,
                                skip_single_start=True)
    summary["noise_floor"] = {k: {"floor": v["floor"], "sigma": v["sigma"], "base": v["base"]}
                              for k, v in res["floors"].items()}
    summary["quiet_fraction"] = res["quiet_fraction"]
    summary["events"] = res["events"]
    summary["event_summary"] = res["summary"]
    legacy = res["single_start"]
    summary["analysis_mode"] = "whole run" if legacy else "events"
    if legacy:
        return summary
    es = res["summary"]
    summary["verdict"] = es["verdict"]
    summary["verdict_reason"] = es["reason"]
    summary["decay_rate"] = es["median_rate"]
    summary["oscillation"] = es["median_omega"]
    summary["fit_window"] = "events"
    summary["fit_signal"] = "per event (matrix pencil on psi2, psi1, Y; peak fit on psi2)"
    summary["settling_time_overall"] = es["median_settling_time"]
    if res["events"]:
        k = int(np.argmax([abs(e["peak_psi2"]) for e in res["events"]]))
        summary["peak_hitch_angle"] = float(abs(res["events"][k]["peak_psi2"]))
        summary["peak_hitch_time"] = float(res["events"][k]["onset"] +
                                           res["events"][k]["peak_time"])
    return summary


def add_link_and_identification(summary, run, params, out_dir, tool=None, identify=True,
                                progress=True):
    """Latency from the bag; for event runs with stable events and known parameters the
    identified delay and lag and the theory for them (summary theory_identified)."""
    summary["latency"] = rig_ident.read_link(run["path"])
    summary["identification"] = None
    summary["theory_identified"] = None
    if summary.get("analysis_mode") != "events" or not identify:
        return summary
    if params.get("vehicle") is None or any(params.get(k) is None for k in
                                            ("V", "P_Y", "P_psi1", "P_psi2")):
        summary["identification"] = {"message": "parameters unknown: no identification"}
        return summary
    pfile, gains = theory.run_inputs(params, out_dir)
    try:
        idf = rig_ident.identify([{"params_file": pfile, "V": params["V"], "gains": gains,
                                   "T_f": params.get("T_f") or 0.0,
                                   "T_s": params.get("T_s") or 0.0, "bag": run["path"],
                                   "events": summary["events"]}], tool=tool,
                                 progress=progress)
    except theory.TheoryError as e:
        summary["identification"] = {"message": "identification failed: %s" % e}
        return summary
    idf.pop("grids", None)
    summary["identification"] = idf
    if idf.get("tau") is None:
        return summary
    summary["theory_identified"] = theory_for(pfile, params, gains, idf["tau"], idf["lag"],
                                              summary, tool)
    return summary


def theory_for(pfile, params, gains, tau, lag, summary, tool=None):
    """Roots of the run's gains with delay tau + the run's own tau, lag T_a; relative error of
    the measured per-event rates against it."""
    r = theory.roots(pfile, params["V"], gains, (params.get("tau") or 0.0) + tau,
                     params.get("T_f"), params.get("T_s"), tool=rig_ident.default_tool(tool),
                     T_a=lag)
    th = {"tau": tau, "lag": lag, "roots": r["roots"], "max_re": r["max_re"],
          "decay_rate": -r["max_re"], "verdict": "stable" if r["stable"] else "unstable",
          "command": r["command"]}
    meas = summary.get("decay_rate")
    if meas is not None and r["max_re"] != 0:
        th["relative_error"] = (meas - th["decay_rate"]) / abs(th["decay_rate"])
    for e in summary.get("events", []):
        if e["decay_rate"] is not None and r["max_re"] != 0:
            e["theory_identified_error"] = (e["decay_rate"] + r["max_re"]) / abs(r["max_re"])
    return th


# ------------------------------------------------------------------------------------ output
def _f(v, fmt="%.4g"):
    return "n/a" if v is None else fmt % v


def markdown(summary):
    """Lines of the report's event, latency and identification sections."""
    L = []
    if summary.get("analysis_mode") != "events":
        return L
    t0 = summary["time_origin"]
    es = summary["event_summary"]
    L.append("\n## Perturbation events\n")
    fl = summary["noise_floor"]
    L.append("Noise floors from the quiet parts (%.0f %% of the recording): psi2 %.3g rad, psi1 "
             "%.3g rad, Y %.3g m (4 x the robust spread). Amplitudes are compared above them; "
             "peaks at the floor are not fitted.\n" % (
                 100 * summary["quiet_fraction"], fl["psi2"]["floor"], fl["psi1"]["floor"],
                 fl["Y"]["floor"]))
    if not summary["events"]:
        L.append("**%s**\n" % es["reason"])
        return L
    L.append("%d events: %s. Median decay rate %s 1/s (min %s, max %s, std %s), median peak "
             "|psi2| %s rad, median settling time %s s.\n" % (
                 es["events"], ", ".join("%d %s" % (n, v) for v, n in
                                         sorted(es["verdicts"].items())),
                 _f(es["median_rate"]), _f(es["rate_min"]), _f(es["rate_max"]),
                 _f(es["rate_spread"]), _f(es["median_peak_psi2"], "%.3g"),
                 _f(es["median_settling_time"], "%.2f")))
    th = summary.get("theory")
    L.append("| # | onset [s] | kind | verdict | decay rate [1/s] | omega [rad/s] | method | "
             "vs theory (ideal) | vs theory (identified) | peak psi2 [rad] | settling [s] | "
             "reason |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for e in summary["events"]:
        ideal = "n/a"
        if th and e["decay_rate"] is not None and th.get("max_re"):
            ideal = "%+.1f %%" % (100 * (e["decay_rate"] + th["max_re"]) / abs(th["max_re"]))
        ident = "n/a" if e.get("theory_identified_error") is None else \
            "%+.1f %%" % (100 * e["theory_identified_error"])
        L.append("| %d | %.3f | %s | %s | %s | %s | %s | %s | %s | %.3g | %s | %s |" % (
            e["number"], e["onset"] - t0, e["kind"], e["verdict"], _f(e["decay_rate"]),
            _f(e["omega"], "%.3g"), e["rate_method"] or "-", ideal, ident, e["peak_psi2"],
            _f(e["settling_time"], "%.2f"), e["reason"]))
    L.extend(_md_latency(summary))
    L.extend(_md_identification(summary))
    return L


def _md_latency(summary):
    """Lines of the loop latency section."""
    L = []
    lat = summary.get("latency") or {}
    L.append("\n## Loop latency (from the bag)\n")
    c = lat.get("controller")
    L.append("- state stamp -> command (controller): %s" % (
        "median %.3f ms, p99 %.3f ms, max %.3f ms (%d commands)" % (
            1e3 * c["median"], 1e3 * c["p99"], 1e3 * c["max"], c["n"]) if c else "no commands"))
    r = lat.get("round_trip")
    L.append("- the driver's command round trip (%s): %s" % (
        lat.get("round_trip_source") or "not recorded",
        "median %.3f ms, p99 %.3f ms (%d)" % (1e3 * r["median"], 1e3 * r["p99"], r["n"])
        if r else "n/a"))
    a = lat.get("state_age")
    if a:
        L.append("- state stamp -> recorder: median %.3f ms, p99 %.3f ms" % (
            1e3 * a["median"], 1e3 * a["p99"]))
    return L


def _md_identification(summary):
    """Lines of the identified delay and lag section."""
    L = []
    thi = summary.get("theory_identified")
    th = summary.get("theory")
    idf = summary.get("identification")
    L.append("\n## Effective delay and actuator lag (identified)\n")
    if not idf or idf.get("tau") is None:
        L.append((idf or {}).get("message") or "not identified")
        return L
    L.append("Fitted: the linear theory with a feedback delay tau and a first-order actuator lag "
             "T_a (`trailer_stability roots --delay --lag`) to the poles of the %d stable free "
             "responses (grid tau 0 ... %g s, T_a 0 ... %g s, refined).\n" % (
                 idf["events_used"], rig_ident.TAU_GRID[-1], rig_ident.LAG_GRID[-1]))
    L.append("- tau = %s s +- %s s, T_a = %s s +- %s s (standard errors across events); "
             "tau + T_a = %s s +- %s s" % (
                 _f(idf["tau"]), _f(idf["tau_error"], "%.2g"), _f(idf["lag"]),
                 _f(idf["lag_error"], "%.2g"), _f(idf["total"]),
                 _f(idf["total_error"], "%.2g")))
    if idf.get("message"):
        L.append("- note: %s" % idf["message"])
    if thi:
        L.append("- theory with the identified delay and lag: max_re %.5g 1/s -> %s, decay "
                 "rate %.5g 1/s; measured median %s 1/s (%s)" % (
                     thi["max_re"], thi["verdict"], thi["decay_rate"], _f(summary["decay_rate"]),
                     "n/a" if thi.get("relative_error") is None
                     else "%+.2f %%" % (100 * thi["relative_error"])))
        if th:
            L.append("- ideal theory (no delay, no lag): max_re %.5g 1/s -> %s" % (
                th["max_re"], th["verdict"]))
        L.append("- command: `%s`" % thi["command"])
    return L


def plot_events(run, summary, path):
    """psi2 of every event against the time since its onset (log |psi2| with the fitted
    envelope, the noise floor and the theories' envelopes)."""
    if summary.get("analysis_mode") != "events" or not summary.get("events"):
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = run["t"]
    fl = summary["noise_floor"]["psi2"]
    fig, axs = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for e in summary["events"]:
        sel = (t >= e["window"][0]) & (t <= e["window"][1])
        tt = t[sel] - e["onset"]
        x = run["psi2"][sel] - fl["base"]
        line, = axs[0].plot(tt, x, lw=0.8, label="#%d %s" % (e["number"], e["verdict"]))
        axs[1].semilogy(tt, np.where(np.abs(x) > 0, np.abs(x), np.nan), lw=0.6,
                        color=line.get_color())
        if e["decay_rate"] is not None:
            tf = np.linspace(e["fit_window"][0], e["fit_window"][1], 50) - e["onset"]
            a0 = abs(e["peak_psi2"]) * np.exp(e["decay_rate"] * e["peak_time"])
            axs[1].semilogy(tf, a0 * np.exp(-e["decay_rate"] * tf), "--", lw=1.2,
                            color=line.get_color())
    axs[1].axhline(fl["floor"], color="0.4", ls=":", lw=1.0, label="noise floor")
    ths = [("ideal theory", summary.get("theory"), "k"),
           ("theory, identified delay + lag", summary.get("theory_identified"), "m")]
    pk = summary["peak_hitch_angle"]
    for name, th, col in ths:
        if th and th.get("decay_rate"):
            tt = np.linspace(0, max(e["window"][1] - e["onset"] for e in summary["events"]), 50)
            axs[1].semilogy(tt, pk * np.exp(-th["decay_rate"] * tt), color=col, lw=1.0,
                            alpha=0.6, label="%s: %.4g 1/s" % (name, th["decay_rate"]))
    axs[0].set_ylabel("psi2 [rad]")
    axs[0].legend(fontsize=7, ncol=2)
    axs[0].grid(True, alpha=0.3)
    axs[0].set_title("events: psi2 from each onset (%d events)" % len(summary["events"]))
    axs[1].set_ylabel("|psi2| [rad]")
    axs[1].set_xlabel("time since the onset [s]")
    axs[1].grid(True, which="both", alpha=0.3)
    axs[1].legend(fontsize=7)
    axs[1].set_ylim(bottom=max(fl["floor"] * 0.1, 1e-12))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True
