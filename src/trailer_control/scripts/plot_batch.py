#!/usr/bin/python3
"""plot_batch.py: the simulated verdicts of a trailer_batch sweep over the linear stability
boundary (max_re = 0 of the linear theory, from the sweep's own max_re column on its grid).

  plot_batch.py --csv sweep.csv --png sweep.png [--title T]

Two varied columns: a map (first column on x); one: verdict and max_re along the axis.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MARK = {"stable": ("o", "tab:green"), "unstable": ("x", "tab:red"),
        "jackknife": ("^", "tab:purple")}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--csv", required=True)
    ap.add_argument("--png", required=True)
    ap.add_argument("--title", default="")
    a = ap.parse_args(argv)
    with open(a.csv) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], rows[1:]
    nvar = head.index("verdict")
    if head[0] == "run" or nvar < 1 or nvar > 2:
        sys.stderr.write("plot_batch.py: needs a sweep with 1 or 2 varied columns\n")
        return 2
    col = {h: i for i, h in enumerate(head)}
    mre = np.array([float(r[col["max_re"]]) if r[col["max_re"]] else np.nan for r in data])
    fig, ax = plt.subplots(figsize=(7, 5.5))
    x = np.array([float(r[0]) for r in data])
    if nvar == 2:
        y = np.array([float(r[1]) for r in data])
        xs, ys = np.unique(x), np.unique(y)
        if xs.size > 1 and ys.size > 1 and xs.size * ys.size == len(data):
            Z = mre.reshape(xs.size, ys.size).T  # first column outermost
            cs = ax.contourf(xs, ys, Z, levels=[-1e9, 0.0, 1e9], colors=["#dff0df", "#f6dede"],
                             alpha=0.8)
            ax.contour(xs, ys, Z, levels=[0.0], colors="k", linewidths=1.5)
            del cs
        for v, (m, c) in MARK.items():
            sel = np.array([r[nvar] == v for r in data])
            if sel.any():
                ax.scatter(x[sel], y[sel], marker=m, c=c, s=18, label="simulated " + v)
        ax.set_xlabel(head[0])
        ax.set_ylabel(head[1])
        ax.plot([], [], "k-", label="linear boundary (max_re = 0)")
    else:
        ax.plot(x, mre, "k-", label="linear max_re")
        ax.axhline(0.0, color="0.5", lw=0.8)
        for v, (m, c) in MARK.items():
            sel = np.array([r[nvar] == v for r in data])
            if sel.any():
                ax.scatter(x[sel], mre[sel], marker=m, c=c, label="simulated " + v)
        ax.set_xlabel(head[0])
        ax.set_ylabel("max_re [1/s]")
    ax.set_title(a.title or "trailer_batch sweep: simulated verdicts over the linear boundary")
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
