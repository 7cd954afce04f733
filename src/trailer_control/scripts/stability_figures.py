#!/usr/bin/python3
"""Regenerates the stability figures of doc/stability.md with the trailer_stability tool.

  fig3_panels.png   paper 000 Fig. 3-like: full-scale vehicle (Table 1), four P_psi2 panels,
                    stable domains for three reversing speeds, decay-rate levels for the first
                    speed, the optimiser's point and the paper's point (P_psi2 = 10).
  fig5_rig.png      the 1:10 rig (Table 2), V = -0.3 m/s, P_psi2 = 10 (Fig. 5) without and with
                    feedback delay and measurement filter.
  delay_full.png    full-scale vehicle, V = -1 m/s, P_psi2 = 10, growing delay.
  margin_full.png   full-scale vehicle, V = -1 m/s, P_psi2 = 10: delay-margin map with level
                    lines and the "delay helps" region.

Stable domains and their edges are the exact D-subdivision boundaries (`boundary`); the
decay-rate levels come from the grid charts.

    /usr/bin/python3 stability_figures.py --tool PATH/trailer_stability --config DIR --out DIR
                                          [--n 160]

The C++ tool computes every number (charts on both cores, optimiser); this script only runs it
and draws.
"""
import argparse
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_chart  # noqa: E402

FULL_PY = (-3.0, 0.5)
FULL_P1 = (-5.0, 30.0)
RIG_PY = (-15.0, 1.0)
RIG_P1 = (-3.0, 25.0)


def run(tool, args):
    r = subprocess.run([tool] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stderr)
        raise SystemExit("trailer_stability failed: %s" % " ".join(args))
    return r.stdout


def chart(tool, params, speed, ppsi2, py, p1, n, out, delay=0.0, filt=0.0, sample=0.0):
    """Grid chart (decay-rate levels) and the exact boundary of its window. Returns
    (chart CSV, boundary CSV, regions list)."""
    loop = ["--delay", str(delay), "--filter", str(filt), "--sample", str(sample)]
    if not os.path.exists(out):
        run(tool, ["chart", "--params", params, "--speed", str(speed), "--ppsi2", str(ppsi2),
                   "--py", "%g:%g:%d" % (py[0], py[1], n), "--ppsi1", "%g:%g:%d" % (p1[0], p1[1], n),
                   "--out", out, "--json"] + loop)
    bcsv = out[:-4] + "_boundary.csv"
    bjson = out[:-4] + "_boundary.json"
    if not os.path.exists(bjson):
        text = run(tool, ["boundary", "--params", params, "--speed", str(speed), "--ppsi2",
                          str(ppsi2), "--py", "%g:%g" % py, "--ppsi1", "%g:%g" % p1,
                          "--out", bcsv, "--json"] + loop)
        with open(bjson, "w") as f:
            f.write(text)
    with open(bjson) as f:
        regions = json.load(f)["regions"]
    return out, bcsv, regions


def draw(ax, c, **kw):
    f, bcsv, regions = c
    return plot_chart.draw(ax, f, boundary=bcsv, regions=regions, **kw)


def optimum(tool, params, speed, ppsi2, delay=0.0, filt=0.0):
    return json.loads(run(tool, ["optimize", "--params", params, "--speed", str(speed),
                                 "--ppsi2", str(ppsi2), "--delay", str(delay), "--filter",
                                 str(filt), "--json"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--tool", required=True)
    ap.add_argument("--config", required=True, help="trailer_dynamics/config")
    ap.add_argument("--out", required=True)
    ap.add_argument("--n", type=int, default=160, help="grid points per axis")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    csvdir = os.path.join(a.out, "csv")
    os.makedirs(csvdir, exist_ok=True)
    full = os.path.join(a.config, "car_trailer_full.yaml")
    rig = os.path.join(a.config, "rig_1to10.yaml")

    # Fig. 3-like panels.
    speeds = [-1.0, -2.0, -3.0]
    colors = ["tab:blue", "tab:green", "tab:orange"]
    ppsi2s = [10.0, 20.0, 40.0, 80.0]
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    for ax, p2 in zip(axes.flat, ppsi2s):
        for k, (v, c) in enumerate(zip(speeds, colors)):
            f = chart(a.tool, full, v, p2, FULL_PY, FULL_P1, a.n,
                      os.path.join(csvdir, "full_v%g_p%g.csv" % (v, p2)))
            draw(ax, f, color=c, fill=True, levels=(k == 0), boundary_color=c)
        ax.set_title(r"$P_{\psi_2}$ = %g; V = %s m/s" % (p2, ", ".join("%g" % v for v in speeds)),
                     fontsize=9)
    opt = optimum(a.tool, full, -1.0, 10.0)
    ax = axes.flat[0]
    ax.plot(opt["PY"], opt["Ppsi1"], "k*", markersize=9,
            label="optimum %.4f, %.4f (max_re %.4f)" % (opt["PY"], opt["Ppsi1"], opt["max_re"]))
    ax.plot(-0.6566, 6.182, "ko", markersize=5, label="paper's point -0.6566, 6.182")
    ax.legend(fontsize=7, loc="upper left")
    fig.suptitle("Car-trailer (Table 1), no delay: stable domains (filled), decay-rate levels "
                 "(V = -1), static boundary P_Y = 0 (red)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "fig3_panels.png"), dpi=110)
    plt.close(fig)

    # Fig. 5: the rig with and without delay / filter.
    cases = [(0.0, 0.0), (0.03, 0.0), (0.0, 0.05), (0.03, 0.05)]
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    for ax, (tau, tf) in zip(axes.flat, cases):
        f = chart(a.tool, rig, -0.3, 10.0, RIG_PY, RIG_P1, a.n,
                  os.path.join(csvdir, "rig_tau%g_tf%g.csv" % (tau, tf)), delay=tau, filt=tf)
        draw(ax, f)
        if (tau, tf) != (0.0, 0.0):
            base = chart(a.tool, rig, -0.3, 10.0, RIG_PY, RIG_P1, a.n,
                         os.path.join(csvdir, "rig_tau0_tf0.csv"))
            draw(ax, base, fill=False, levels=False, boundary_color="0.5")
        ax.set_title(r"rig, V = -0.3 m/s, $P_{\psi_2}$ = 10, $\tau$ = %g s, $T_f$ = %g s" % (tau, tf),
                     fontsize=9)
    fig.suptitle("1:10 rig (Table 2): delay and filter shrink the stable domain (grey: no delay)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "fig5_rig.png"), dpi=110)
    plt.close(fig)

    # Growing delay on the full-scale vehicle.
    fig, ax = plt.subplots(figsize=(6, 5))
    for tau, c in zip([0.0, 0.1, 0.2, 0.3], ["tab:blue", "tab:green", "tab:orange", "tab:red"]):
        f = chart(a.tool, full, -1.0, 10.0, FULL_PY, FULL_P1, a.n,
                  os.path.join(csvdir, "full_delay%g.csv" % tau), delay=tau)
        draw(ax, f, color=c, fill=(tau == 0.0), levels=False, boundary_color=c)
        ax.plot([], [], color=c, label=r"$\tau$ = %g s" % tau)
    ax.legend(fontsize=8)
    ax.set_title(r"Table 1, V = -1 m/s, $P_{\psi_2}$ = 10: dynamic boundary vs delay", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "delay_full.png"), dpi=110)
    plt.close(fig)
    # Delay-margin map.
    mjson = json.loads(run(a.tool, ["margin-chart", "--params", full, "--speed", "-1", "--ppsi2",
                                    "10", "--py", "-2.5:0:%d" % (2 * a.n),
                                    "--ppsi1", "-1:12:%d" % (2 * a.n), "--levels", "0.05,0.1,0.3",
                                    "--out", os.path.join(csvdir, "margin_full.csv"), "--png",
                                    os.path.join(a.out, "margin_full.png"), "--json"]))
    print(json.dumps({"optimum_v-1_p10": opt, "margin_full": mjson}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
