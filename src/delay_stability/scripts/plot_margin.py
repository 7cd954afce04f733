#!/usr/bin/python3
"""Draws a delay-margin map CSV (X,Y,tau_margin,omega,delay_helps) of trailer_stability or
vsc_stability margin-chart.

The margin is shown in colour (grey: unstable without delay, white: stable for every delay),
with level lines at --levels (e.g. the delays measured on the rig: gains inside a level line
tolerate that delay) and the "delay helps" points (a small delay makes the decay faster)
hatched.

    /usr/bin/python3 plot_margin.py --csv m.csv --png m.png [--levels 0.03,0.1] [--title T]

The C++ tools compute; this script only draws.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_margin(path):
    """Returns (x name, y name, x axis, y axis, tau[x, y], helps[x, y])."""
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        if len(header) < 5 or header[2:5] != ["tau_margin", "omega", "delay_helps"]:
            raise ValueError("%s: unexpected header %s" % (path, header))
        rows = [row for row in r if row]
    a = np.array([[float(v) for v in row[:5]] for row in rows])
    xs = np.unique(a[:, 0])
    ys = np.unique(a[:, 1])
    if len(xs) * len(ys) != len(a):
        raise ValueError("%s: not a full grid" % path)
    a = a[np.lexsort((a[:, 1], a[:, 0]))]
    tau = a[:, 2].reshape(len(xs), len(ys))
    helps = a[:, 4].reshape(len(xs), len(ys))
    return header[0], header[1], xs, ys, tau, helps


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--csv", required=True)
    ap.add_argument("--png", required=True)
    ap.add_argument("--levels", default="", help="t1,t2,... [s]")
    ap.add_argument("--title", default="")
    a = ap.parse_args(argv)
    try:
        levels = sorted(float(v) for v in a.levels.split(",") if v.strip())
        xn, yn, xs, ys, tau, helps = read_margin(a.csv)
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        fig, ax = plt.subplots(figsize=(6.2, 4.8))
        finite = np.isfinite(tau) & (tau > 0)
        top = float(np.max(tau[finite])) if finite.any() else 1.0
        shown = np.where(finite, tau, np.nan)
        pc = ax.pcolormesh(X, Y, shown, shading="nearest", cmap="viridis", vmin=0.0, vmax=top)
        fig.colorbar(pc, ax=ax, label=r"delay margin $\tau$ [s]")
        ax.contourf(X, Y, (tau == 0).astype(float), levels=[0.5, 1.5], colors=["0.8"])
        if levels:
            lv = np.where(np.isinf(tau), 10.0 * max(levels + [top]), tau)
            cs = ax.contour(X, Y, lv, levels=levels, colors="w", linewidths=1.0)
            ax.clabel(cs, fmt="%g s", fontsize=7)
        if helps.any():
            ax.contourf(X, Y, helps, levels=[0.5, 1.5], colors="none", hatches=["////"])
            ax.contour(X, Y, helps, levels=[0.5], colors="tab:red", linewidths=0.8)
            ax.plot([], [], color="tab:red", label="delay helps (hatched)")
            ax.legend(fontsize=7, loc="upper right")
        names = {"PY": "$P_Y$ [rad/m]", "Ppsi1": r"$P_{\psi_1}$ [-]", "kv": "$k_v$", "kr": "$k_r$"}
        ax.set_xlabel(names.get(xn, xn))
        ax.set_ylabel(names.get(yn, yn))
        ax.set_title(a.title + "\n(grey: unstable without delay)", fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=130)
    except (OSError, ValueError) as e:
        print("plot_margin.py: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
