#!/usr/bin/python3
"""Draws a trailer_stability chart CSV (PY,Ppsi1,max_re,unstable_roots) like paper 000 Fig. 3.

Stable domain (no unstable root) filled, decay-rate levels (max_re contours inside the stable
domain), the static boundary P_Y = 0 (a zero root: Y is not fed back) in red and the dynamic
boundary (max_re = 0 away from P_Y = 0, a complex pair on the imaginary axis) in black.

    /usr/bin/python3 plot_chart.py --csv chart.csv --png chart.png [--title T]
                                   [--boundary B.csv --regions R.csv] [--mark PY,Ppsi1[,label]]

With --boundary/--regions (written by `trailer_stability chart --png` and `boundary`), the
stable domain and its edges are drawn from the exact D-subdivision curves and region polygons;
the decay-rate levels stay from the grid.

The C++ tool computes; this script only draws. Also imported by stability_figures.py.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from delay_stability.boundary_csv import read_boundary  # noqa: E402


def read_chart(path):
    """Returns (PY axis, Ppsi1 axis, max_re[PY, Ppsi1], unstable[PY, Ppsi1])."""
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        if header[:4] != ["PY", "Ppsi1", "max_re", "unstable_roots"]:
            raise ValueError("%s: unexpected header %s" % (path, header))
        rows = [[float(v) for v in row[:4]] for row in r if row]
    a = np.array(rows)
    py = np.unique(a[:, 0])
    p1 = np.unique(a[:, 1])
    if len(py) * len(p1) != len(a):
        raise ValueError("%s: not a full grid" % path)
    # rows are P_Y outer, P_psi1 inner
    order = np.lexsort((a[:, 1], a[:, 0]))
    a = a[order]
    mre = a[:, 2].reshape(len(py), len(p1))
    uns = a[:, 3].reshape(len(py), len(p1))
    return py, p1, mre, uns


def decay_levels(mre, stable, n=6):
    vals = mre[stable]
    if vals.size == 0:
        return []
    lo = float(np.min(vals))
    if not np.isfinite(lo) or lo >= 0:
        return []
    step = -lo / (n + 1)
    return sorted(-step * k for k in range(1, n + 1))


def read_regions(path):
    """Returns a list of (unstable_roots, [rings]) with rings as (xs, ys); ring 0 is outer."""
    regions = {}
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        if header[:3] != ["region", "unstable_roots", "ring"] or len(header) < 5:
            raise ValueError("%s: unexpected header %s" % (path, header))
        for row in r:
            if not row:
                continue
            g = regions.setdefault(int(row[0]), (int(row[1]), {}))
            ring = g[1].setdefault(int(row[2]), ([], []))
            ring[0].append(float(row[3]))
            ring[1].append(float(row[4]))
    return [(regions[k][0], [regions[k][1][i] for i in sorted(regions[k][1])])
            for k in sorted(regions)]


def draw_exact(ax, boundary, regions, color="tab:blue", fill=True, boundary_color="k"):
    """The exact stable domain (regions with no unstable root) and boundary curves. `regions`
    is a regions CSV path or the JSON list of `trailer_stability boundary`."""
    from matplotlib.path import Path
    from matplotlib.patches import PathPatch
    if fill:
        if isinstance(regions, str):
            regions = read_regions(regions)
        else:  # the "regions" list of `trailer_stability boundary --json`
            regions = [(r["unstable_roots"],
                        [([v[0] for v in ring], [v[1] for v in ring])
                         for ring in [r["vertices"]] + r["holes"]]) for r in regions]
        for n, rings in regions:
            if n != 0:
                continue
            verts, codes = [], []
            for xs, ys in rings:
                pts = list(zip(xs, ys))
                verts += pts + [pts[0]]
                codes += [Path.MOVETO] + [Path.LINETO] * (len(pts) - 1) + [Path.CLOSEPOLY]
            ax.add_patch(PathPatch(Path(verts, codes), facecolor=color, alpha=0.35,
                                   edgecolor="none"))
    for kind, xs, ys in read_boundary(boundary)[2]:
        if kind == "static":
            ax.plot(xs, ys, color="r", linewidth=1.5)
        else:
            ax.plot(xs, ys, color=boundary_color, linewidth=1.2)


def draw(ax, path, label=None, color="tab:blue", fill=True, levels=True, boundary_color="k",
         boundary=None, regions=None):
    """Draws one chart into ax. Returns the (PY, Ppsi1, max_re, unstable) arrays. With
    boundary/regions files the domain and its edges are the exact ones."""
    py, p1, mre, uns = read_chart(path)
    X, Y = np.meshgrid(py, p1, indexing="ij")
    stable = (uns == 0) & (mre < 0)
    if boundary and regions is not None:
        draw_exact(ax, boundary, regions, color=color, fill=fill, boundary_color=boundary_color)
        if levels:
            lv = decay_levels(mre, stable)
            if lv:
                masked = np.where(stable, mre, np.nan)
                cs = ax.contour(X, Y, masked, levels=lv, colors=color, linewidths=0.6, alpha=0.9)
                ax.clabel(cs, fmt="%.2f", fontsize=6)
        ax.set_xlabel("$P_Y$ [rad/m]")
        ax.set_ylabel(r"$P_{\psi_1}$ [-]")
        ax.set_xlim(py.min(), py.max())
        ax.set_ylim(p1.min(), p1.max())
        return py, p1, mre, uns
    if fill:
        ax.contourf(X, Y, stable.astype(float), levels=[0.5, 1.5], colors=[color], alpha=0.35)
    if levels:
        lv = decay_levels(mre, stable)
        if lv:
            masked = np.where(stable, mre, np.nan)
            cs = ax.contour(X, Y, masked, levels=lv, colors=color, linewidths=0.6, alpha=0.9)
            ax.clabel(cs, fmt="%.2f", fontsize=6)
    # Dynamic boundary: the stable-domain edge away from the P_Y = 0 line.
    dyn = np.where(np.abs(X) > 1e-9, stable.astype(float), np.nan)
    cs = ax.contour(X, Y, dyn, levels=[0.5], colors=boundary_color, linewidths=1.2)
    if label:
        cs.collections[0].set_label(label) if hasattr(cs, "collections") else None
    if py.min() <= 0.0 <= py.max():
        ax.axvline(0.0, color="r", linewidth=1.5)
    ax.set_xlabel("$P_Y$ [rad/m]")
    ax.set_ylabel(r"$P_{\psi_1}$ [-]")
    ax.set_xlim(py.min(), py.max())
    ax.set_ylim(p1.min(), p1.max())
    return py, p1, mre, uns


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--csv", required=True)
    ap.add_argument("--png", required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("--mark", action="append", default=[], help="PY,Ppsi1[,label]")
    ap.add_argument("--boundary", help="exact boundary CSV (curve,kind,omega,PY,Ppsi1)")
    ap.add_argument("--regions", help="region polygons CSV (region,unstable_roots,ring,PY,Ppsi1)")
    a = ap.parse_args(argv)
    try:
        fig, ax = plt.subplots(figsize=(5.5, 4.5))
        draw(ax, a.csv, boundary=a.boundary, regions=a.regions)
        for m in a.mark:
            parts = m.split(",")
            ax.plot(float(parts[0]), float(parts[1]), "ko", markersize=4)
            if len(parts) > 2:
                ax.annotate(parts[2], (float(parts[0]), float(parts[1])), fontsize=7,
                            xytext=(4, 4), textcoords="offset points")
        ax.set_title(a.title, fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=130)
    except (OSError, ValueError) as e:
        print("plot_chart.py: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
