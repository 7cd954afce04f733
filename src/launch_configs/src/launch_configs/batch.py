"""Batch view over a folder of bags: measured stable/unstable gain points over the theoretical
boundary (paper 000, Fig. 5). Runs are grouped by everything but (P_Y, P_psi1): vehicle, V,
P_psi2, delay, filter, sampling; each group gets one chart."""
import csv
import glob
import os
import sys
import time

import numpy as np

from . import report, theory
from .bag_io import BagError, read_run, run_parameters


def _group_key(s):
    p = s["parameters"]
    veh = tuple(sorted((s.get("vehicle") or {}).items()))
    return (veh, p["V"], p["P_psi2"], p["tau"] or 0.0, p["T_f"] or 0.0, p["T_s"] or 0.0)


def find_bags(folder):
    bags = sorted(glob.glob(os.path.join(folder, "**", "*.bag"), recursive=True))
    bags += sorted(glob.glob(os.path.join(folder, "**", "*.bag.active"), recursive=True))
    return bags


def run_batch(folder, out_dir, overrides=None, tool=None, theory_enabled=True, per_bag=False,
              grid_n=61, progress=True, identify=True):
    """Analyses every bag under folder; writes out_dir/batch.md, points.csv, chart_<k>.png.
    Returns dict points (list), skipped (list of (bag, message)), groups."""
    bags = find_bags(folder)
    if not bags:
        raise BagError("%s: no *.bag files found" % folder)
    points, skipped = [], []
    t0 = time.time()
    for k, b in enumerate(bags):
        if progress:
            el = time.time() - t0
            eta = el / k * (len(bags) - k) if k else float("nan")
            sys.stderr.write("batch: %d/%d %s (ETA %.0f s)\n" % (k + 1, len(bags),
                                                               os.path.basename(b), eta))
        try:
            run = read_run(b)
            params = report.apply_overrides(run_parameters(run), overrides)
            if per_bag:
                d = os.path.join(out_dir, "runs", os.path.splitext(os.path.basename(b))[0])
                os.makedirs(d, exist_ok=True)
                s = report.make_report(run, d, overrides, tool, theory_enabled, chart=False,
                                       identify=identify)
            else:
                s = report.analyse(run, params)
            if s["parameters"]["P_Y"] is None or s["parameters"]["P_psi1"] is None:
                skipped.append((b, "gains unknown (no run_info)"))
                continue
            points.append(s)
        except BagError as e:
            skipped.append((b, str(e)))
    groups = {}
    for s in points:
        groups.setdefault(_group_key(s), []).append(s)
    charts = []
    for gi, (key, pts) in enumerate(sorted(groups.items(), key=lambda kv: str(kv[0]))):
        charts.append(_group_chart(gi, key, pts, out_dir, tool, theory_enabled, grid_n,
                                   identify=identify))
    _write_points(points, os.path.join(out_dir, "points.csv"))
    _write_md(folder, points, skipped, charts, os.path.join(out_dir, "batch.md"))
    return {"points": points, "skipped": skipped, "charts": charts}


def _chart_ranges(pts, n, ranges):
    """(rng_y, rng_1): the chart's (a, b, n) in P_Y and P_psi1. ranges: ((a, b, N), (a, b, N))
    of the points' grid, extended by half a cell; None: around the points."""
    py = np.array([s["parameters"]["P_Y"] for s in pts])
    p1 = np.array([s["parameters"]["P_psi1"] for s in pts])
    if ranges:
        (ya, yb, yn), (pa, pb, pn) = ranges
        hy = 0.5 * (yb - ya) / max(int(yn) - 1, 1)
        hp = 0.5 * (pb - pa) / max(int(pn) - 1, 1)
        return (ya - hy, yb + hy, n), (pa - hp, pb + hp, n)
    span_y = max(np.ptp(py), 0.2 * max(abs(py).max(), 0.1))
    span_1 = max(np.ptp(p1), 0.2 * max(abs(p1).max(), 1.0))
    rng_y = (min(py.min() - 0.3 * span_y, -0.05 * span_y),
             max(py.max() + 0.3 * span_y, 0.05 * span_y), n)
    rng_1 = (p1.min() - 0.3 * span_1, p1.max() + 0.3 * span_1, n)
    return rng_y, rng_1


def _identified_chart(pf, tdir, key, rig_pts, rng_y, rng_1, tool, info):
    """The rig's own delay and lag, identified from all stable events of the group, and the
    boundary with them (paper 000 Fig. 5: measured points, ideal and "real" boundary).
    Returns (identification or None, chart or None); an error goes to info["error"]."""
    from . import rig_ident

    veh, V, P2, tau, T_f, T_s = key
    ident, chart_id = None, None
    try:
        ident = rig_ident.identify([{
            "params_file": pf, "V": V, "T_f": T_f, "T_s": T_s, "bag": s["bag"],
            "gains": (s["parameters"]["P_Y"], s["parameters"]["P_psi1"], P2),
            "events": s["events"]} for s in rig_pts], tool=tool)
        ident.pop("grids", None)
        if ident.get("tau") is not None:
            chart_id = theory.chart(pf, V, P2, rng_y, rng_1,
                                    os.path.join(tdir, "chart_identified.csv"),
                                    tau + ident["tau"], T_f, T_s, tool=tool,
                                    T_a=ident["lag"])
    except theory.TheoryError as e:
        info["error"] = "identified-delay chart: %s" % e
    return ident, chart_id


def _theory_agreement(chart, pts):
    """How many points' verdicts match the theory at their nearest grid cell (each point gets
    its theory_verdict_grid)."""
    agree = 0
    for s in pts:
        iy = int(np.argmin(np.abs(chart["PY"] - s["parameters"]["P_Y"])))
        i1 = int(np.argmin(np.abs(chart["Ppsi1"] - s["parameters"]["P_psi1"])))
        th = "stable" if chart["max_re"][i1, iy] < 0 else "unstable"
        s["theory_verdict_grid"] = th
        agree += int(th == s["verdict"])
    return agree


def _draw_group(ax, chart, chart_id, ident, pts, rig_pts, rng_y):
    """The boundaries and the measured points (rig events and run verdicts) on ax."""
    if chart is not None and chart.get("boundary"):
        ax.plot([], [], color="b", lw=1.5, label="boundary, ideal (no delay, no lag)")
    if chart_id is not None and chart_id.get("boundary"):
        first = True
        for kind, xs, ys in chart_id["boundary"]:
            if kind != "static":
                ax.plot(xs, ys, color="m", lw=1.5, ls="--",
                        label="boundary, identified tau %.3g s + T_a %.3g s"
                        % (ident["tau"], ident["lag"]) if first else None)
                first = False
    # one marker per event of the rig runs (spread a little around the gain point)
    for s in rig_pts:
        n = len(s["events"])
        for k, e in enumerate(s["events"]):
            dx = (k - 0.5 * (n - 1)) * 0.01 * (rng_y[1] - rng_y[0])
            m, c = {"stable": ("o", "g"), "unstable": ("x", "r"),
                    "jackknife": ("X", "darkred")}.get(e["verdict"], ("^", "0.4"))
            ax.plot([s["parameters"]["P_Y"] + dx], [s["parameters"]["P_psi1"]], m, color=c,
                    ms=4, mew=1, ls="none", alpha=0.8)
    style = {"stable": ("o", "g"), "unstable": ("x", "r"), "marginal": ("s", "orange"),
             "inconclusive": ("^", "0.4"), "quiet": ("d", "0.6")}
    for v, (m, c) in style.items():
        sel = [s for s in pts if s["verdict"] == v]
        if sel:
            ax.plot([s["parameters"]["P_Y"] for s in sel],
                    [s["parameters"]["P_psi1"] for s in sel], m, color=c, ms=7, mew=2,
                    ls="none", label="%s (%d)" % (v, len(sel)))


def _group_chart(gi, key, pts, out_dir, tool, theory_enabled, n, ranges=None, png=None,
                 identify=True):
    """Chart of one group: theory (if available) and the measured points by verdict.
    ranges: ((a, b, N), (a, b, N)) of the points' grid; the chart extends it by half a cell."""
    veh, V, P2, tau, T_f, T_s = key
    rng_y, rng_1 = _chart_ranges(pts, n, ranges)
    info = {"index": gi, "V": V, "P_psi2": P2, "tau": tau, "T_f": T_f, "T_s": T_s,
            "n": len(pts), "png": png or "chart_%d.png" % gi, "error": None, "agree": None}
    chart = None
    if theory_enabled and veh and V is not None and P2 is not None:
        try:
            tdir = os.path.join(out_dir, "theory_%d" % gi)
            os.makedirs(tdir, exist_ok=True)
            pf = theory.write_vehicle_file(dict(veh), os.path.join(tdir, "vehicle.yaml"))
            chart = theory.chart(pf, V, P2, rng_y, rng_1, os.path.join(tdir, "chart.csv"),
                                 tau, T_f, T_s, tool=tool)
        except theory.TheoryError as e:
            info["error"] = str(e)
    elif theory_enabled:
        info["error"] = "vehicle, V or P_psi2 unknown"
    ident, chart_id = None, None
    rig_pts = [s for s in pts if s.get("analysis_mode") == "events" and s.get("events")]
    if identify and theory_enabled and chart is not None and rig_pts:
        ident, chart_id = _identified_chart(pf, tdir, key, rig_pts, rng_y, rng_1, tool, info)
    info["identification"] = ident
    if chart is not None:
        info["agree"] = _theory_agreement(chart, pts)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5.5))
    title = "V = %g m/s, P_psi2 = %g, tau = %g s, T_f = %g s" % (V or 0, P2 or 0, tau, T_f)
    if chart is not None:
        report.draw_chart(ax, chart, title)
    else:
        ax.set_title(title + " (no theory)")
        ax.set_xlabel("P_Y [rad/m]")
        ax.set_ylabel("P_psi1 [-]")
    _draw_group(ax, chart, chart_id, ident, pts, rig_pts, rng_y)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, info["png"]), dpi=110)
    plt.close(fig)
    return info


def _write_points(points, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["bag", "V", "P_Y", "P_psi1", "P_psi2", "tau", "T_f", "verdict",
                    "decay_rate", "peak_hitch_angle", "jackknife", "theory_verdict_grid"])
        for s in points:
            p = s["parameters"]
            w.writerow([s["bag"], p["V"], p["P_Y"], p["P_psi1"], p["P_psi2"], p["tau"], p["T_f"],
                        s["verdict"], s["decay_rate"], s["peak_hitch_angle"],
                        int(bool(s["jackknife_events"])), s.get("theory_verdict_grid", "")])


def _write_md(folder, points, skipped, charts, path):
    L = ["# Batch report: %s\n" % os.path.abspath(folder),
         "%d runs analysed, %d skipped.\n" % (len(points), len(skipped))]
    for c in charts:
        L.append("## V = %g m/s, P_psi2 = %g, tau = %g s, T_f = %g s (%d runs)\n" % (
            c["V"] or 0, c["P_psi2"] or 0, c["tau"], c["T_f"], c["n"]))
        if c["error"]:
            L.append("theory: %s\n" % c["error"])
        if c["agree"] is not None:
            L.append("measured verdict equals the linear theory at %d of %d points.\n"
                     % (c["agree"], c["n"]))
        idf = c.get("identification")
        if idf and idf.get("tau") is not None:
            L.append("identified from %d stable events: tau = %.4g s +- %s s, T_a = %.4g s +- "
                     "%s s (dashed boundary).\n" % (
                         idf["events_used"], idf["tau"],
                         "n/a" if idf["tau_error"] is None else "%.2g" % idf["tau_error"],
                         idf["lag"],
                         "n/a" if idf["lag_error"] is None else "%.2g" % idf["lag_error"]))
        L.append("![chart](%s)\n" % c["png"])
    L.append("| bag | P_Y | P_psi1 | verdict | decay rate [1/s] | peak psi2 [rad] |")
    L.append("|---|---|---|---|---|---|")
    for s in points:
        p = s["parameters"]
        L.append("| %s | %.4g | %.4g | %s | %s | %.3g |" % (
            os.path.basename(s["bag"]), p["P_Y"], p["P_psi1"], s["verdict"],
            "n/a" if s["decay_rate"] is None else "%.4g" % s["decay_rate"],
            s["peak_hitch_angle"]))
    if skipped:
        L.append("\n## Skipped\n")
        for b, m in skipped:
            L.append("- `%s`: %s" % (b, m))
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")
