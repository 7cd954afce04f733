#!/usr/bin/python3
"""Draws a stability chart CSV (X,Y,max_re,unstable_roots,omega) of `dde_stability chart`, or
the boundary CSV (curve,kind,omega,X,Y) of `dde_stability boundary`, or both in one figure.

The chart: the number of unstable roots shaded per grid cell (white: stable), the count written
in each region, and decay-rate levels (max_re contours) inside the stable domain. The boundary:
the static curves (a root at 0) in red, the Hopf curves (a pair on the imaginary axis) in black.

    /usr/bin/python3 plot_dde_chart.py --png P.png [--csv chart.csv] [--boundary b.csv]
                                       [--xlim A,B] [--ylim A,B] [--title T]

The C++ tool computes; this script only draws.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_chart(path):
    """Returns (x name, y name, x axis, y axis, max_re[x, y], unstable[x, y])."""
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        if len(header) < 5 or header[2:5] != ["max_re", "unstable_roots", "omega"]:
            raise ValueError("%s: unexpected header %s" % (path, header))
        rows = [[float(v) for v in row[:4]] for row in r if row]
    if not rows:
        raise ValueError("%s: no rows" % path)
    a = np.array(rows)
    xs = np.unique(a[:, 0])
    ys = np.unique(a[:, 1])
    if len(xs) * len(ys) != len(a):
        raise ValueError("%s: not a full grid" % path)
    a = a[np.lexsort((a[:, 1], a[:, 0]))]  # x outer, y inner
    return (header[0], header[1], xs, ys, a[:, 2].reshape(len(xs), len(ys)),
            a[:, 3].reshape(len(xs), len(ys)))


def read_boundary(path):
    """Returns (x name, y name, [(kind, [x...], [y...])])."""
    curves = {}
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        if header[:3] != ["curve", "kind", "omega"] or len(header) < 5:
            raise ValueError("%s: unexpected header %s" % (path, header))
        for row in r:
            if not row:
                continue
            c = curves.setdefault(int(row[0]), (row[1], [], []))
            c[1].append(float(row[3]))
            c[2].append(float(row[4]))
    return header[3], header[4], [curves[k] for k in sorted(curves)]


def limits(text):
    lo, hi = (float(v) for v in text.split(","))
    return lo, hi


def draw_chart(ax, fig, path):
    xn, yn, xs, ys, mre, uns = read_chart(path)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    top = max(1, int(np.max(uns)))
    cmap = plt.get_cmap("Blues", top + 1)  # one colour per count
    pc = ax.pcolormesh(X, Y, uns, shading="nearest", cmap=cmap, vmin=-0.5, vmax=top + 0.5)
    fig.colorbar(pc, ax=ax, label="unstable roots", ticks=range(top + 1))
    stable = (uns == 0) & (mre < 0)
    if stable.any() and (~stable).any():
        ax.contour(X, Y, stable.astype(float), levels=[0.5], colors="k", linewidths=1.0)
    vals = mre[stable]
    if vals.size and np.min(vals) < 0:
        lv = sorted(np.min(vals) * k / 7.0 for k in range(1, 7))
        cs = ax.contour(X, Y, np.where(stable, mre, np.nan), levels=lv, colors="tab:green",
                        linewidths=0.6)
        ax.clabel(cs, fmt="%.2g", fontsize=6)
    sx, sy = max(1, len(xs) // 8), max(1, len(ys) // 8)
    for i in range(0, len(xs), sx):
        for j in range(0, len(ys), sy):
            if uns[i, j] > 0:
                ax.text(xs[i], ys[j], str(int(uns[i, j])), fontsize=6, ha="center", va="center",
                        color="w" if uns[i, j] > top / 2 else "k")
    ax.set_xlim(xs.min(), xs.max())
    ax.set_ylim(ys.min(), ys.max())
    return xn, yn


def draw_boundary(ax, path):
    xn, yn, curves = read_boundary(path)
    seen = set()
    for kind, xs, ys in curves:
        color, label = ("r", "static (root 0)") if kind == "static" else ("k", "Hopf (pair i omega)")
        ax.plot(xs, ys, color=color, linewidth=1.3, label=None if kind in seen else label)
        seen.add(kind)
    if seen:
        ax.legend(fontsize=7, loc="upper right")
    return xn, yn


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--png", required=True)
    ap.add_argument("--csv", help="chart CSV (X,Y,max_re,unstable_roots,omega)")
    ap.add_argument("--boundary", help="boundary CSV (curve,kind,omega,X,Y)")
    ap.add_argument("--xlim", help="A,B")
    ap.add_argument("--ylim", help="A,B")
    ap.add_argument("--title", default="")
    a = ap.parse_args(argv)
    if not a.csv and not a.boundary:
        print("plot_dde_chart.py: give --csv, --boundary or both", file=sys.stderr)
        return 2
    try:
        fig, ax = plt.subplots(figsize=(6.0, 4.6))
        names = None
        if a.csv:
            names = draw_chart(ax, fig, a.csv)
        if a.boundary:
            names = draw_boundary(ax, a.boundary)
        if a.xlim:
            ax.set_xlim(*limits(a.xlim))
        if a.ylim:
            ax.set_ylim(*limits(a.ylim))
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
        ax.set_title(a.title, fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=130)
    except (OSError, ValueError) as e:
        print("plot_dde_chart.py: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
