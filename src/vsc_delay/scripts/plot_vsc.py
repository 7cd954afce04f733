#!/usr/bin/python3
"""PNG figures of vsc_stability from its CSV files (matplotlib, Agg).

usage: plot_vsc.py KIND CSV PNG
KIND: chart (Figs. 2, 3, 5, 6; reads CSV and CSV_dcurves.csv), zeta-curve (Fig. 7; CSV and
CSV_marks.csv), phase-plane (Figs. 9, 10; CSV, CSV_equilibria.csv, CSV_meta.csv), global-map
(Fig. 11), simulate (Fig. 8).
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def side(path, suffix):
    return (path[:-4] if path.endswith(".csv") else path) + suffix


def col(rows, key, conv=float):
    return np.array([conv(r[key]) for r in rows])


def grid_of(rows, zkey):
    kv = col(rows, "kv")
    kr = col(rows, "kr")
    ukv = np.unique(kv)
    ukr = np.unique(kr)
    Z = np.full((len(ukr), len(ukv)), np.nan)
    iv = {v: i for i, v in enumerate(ukv)}
    ir = {v: i for i, v in enumerate(ukr)}
    for r, a, b in zip(rows, kv, kr):
        Z[ir[b], iv[a]] = float(r[zkey])
    return ukv, ukr, Z


def plot_dcurves(ax, path, xlim, ylim):
    if not os.path.exists(path):
        return
    rows = read(path)
    zetas = sorted(set(float(r["zeta"]) for r in rows))
    for z in zetas:
        st = [r for r in rows if float(r["zeta"]) == z and r["kind"] == "static"]
        dy = [r for r in rows if float(r["zeta"]) == z and r["kind"] == "dynamic"]
        lw = 1.2 if z == 0 else 0.7
        ax.plot([float(r["kv"]) for r in st], [float(r["kr"]) for r in st], "r-", lw=lw,
                label="static boundary (24)" if z == 0 else None)
        ax.plot([float(r["kv"]) for r in dy], [float(r["kr"]) for r in dy], "k-", lw=lw,
                label="D-curve (25)-(26)" if z == 0 else None)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)


def chart(csvp, png):
    rows = read(csvp)
    kv, kr, mre = grid_of(rows, "max_re")
    _, _, n = grid_of(rows, "unstable_roots")
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    decay = np.where(n == 0, -mre, np.nan)
    if np.isfinite(decay).any():
        levels = np.linspace(0, np.nanmax(decay), 12)
        cs = ax.contourf(kv, kr, decay, levels=levels, cmap="Greys")
        fig.colorbar(cs, ax=ax, label=r"decay rate $\zeta = -\max\,\mathrm{Re}\,\lambda$ [1/s]")
    # number of unstable roots per region (Stepan's count)
    step = max(1, len(kv) // 8)
    for j in range(0, len(kr), max(1, len(kr) // 8)):
        for i in range(0, len(kv), step):
            if n[j, i] > 0:
                ax.text(kv[i], kr[j], str(int(n[j, i])), fontsize=6, color="tab:blue", ha="center", va="center")
    plot_dcurves(ax, side(csvp, "_dcurves.csv"), (kv[0], kv[-1]), (kr[0], kr[-1]))
    ax.set_xlabel(r"$k_v$ [rad/(m s)]")
    ax.set_ylabel(r"$k_r$ [1/s]")
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title("stability chart (numbers: unstable roots)", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def zeta_curve(csvp, png):
    rows = read(csvp)
    tau = col(rows, "tau")
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    ax.plot(tau, col(rows, "zeta_num"), "k-", lw=1.5, label="numerical optimum of the rightmost root")
    ax.plot(tau, col(rows, "zeta_41"), "b--", lw=1.0, label="eq. (41)")
    ax.plot(tau, col(rows, "zeta_44"), "g:", lw=1.5, label="eq. (44)")
    zn = col(rows, "zeta_num")
    ref = zn[tau >= 0.1]
    if len(ref):
        ax.set_ylim(0, 1.3 * np.nanmax(ref))
    mp = side(csvp, "_marks.csv")
    if os.path.exists(mp):
        for r in read(mp):
            t = float(r["tau"])
            ax.axvline(t, color="r" if r["name"] == "tau_star" else "m", lw=0.8, ls="--")
            ax.text(t, ax.get_ylim()[1] * 0.95, {"tau_star": r" $\tau^*$", "tau_bar": r" $\bar\tau$"}[r["name"]],
                    color="r" if r["name"] == "tau_star" else "m")
    ax.set_xlabel(r"delay $\tau$ [s]")
    ax.set_ylabel(r"$\zeta_{max}$ [1/s]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def phase_plane(csvp, png):
    data = np.genfromtxt(csvp, delimiter=",", names=True)
    fig, ax = plt.subplots(figsize=(6.0, 5.0))
    ids = data["id"].astype(int)
    for i in np.unique(ids):
        m = ids == i
        ax.plot(data["beta"][m], data["r"][m], "-", color="tab:blue", lw=0.5, alpha=0.7)
        ax.plot(data["beta"][m][0], data["r"][m][0], ".", color="tab:blue", ms=2)
    meta = {r["key"]: float(r["value"]) for r in read(side(csvp, "_meta.csv"))}
    rmax = meta.get("r_steady_max", float("nan"))
    ax.axhline(rmax, color="k", ls=":", lw=1)
    ax.axhline(-rmax, color="k", ls=":", lw=1)
    for r in read(side(csvp, "_equilibria.csv")):
        b, y = float(r["beta"]), float(r["r"])
        stable = float(r["max_re_delayed"]) < 0
        ax.plot(b, y, "o", color="green" if stable else "red", ms=7, mec="k",
                label=("stable" if stable else "unstable") + " (" + r["type"] + ")")
    h, lab = ax.get_legend_handles_labels()
    uniq = dict(zip(lab, h))
    ax.legend(uniq.values(), uniq.keys(), fontsize=7, loc="lower left")
    lo, hi = data["beta"].min(), data["beta"].max()
    ax.set_xlim(max(lo, -0.6), min(hi, 0.6))
    ax.set_ylim(max(data["r"].min(), -1.5), min(data["r"].max(), 1.5))
    ax.set_xlabel(r"side slip $\beta$ [rad]")
    ax.set_ylabel(r"yaw rate $r$ [rad/s]")
    ax.set_title(r"$k_v$=%.3g, $k_r$=%.3g, $\tau$=%.3g s, $\delta$=%.3g rad, u=%.3g m/s"
                 % (meta["kv"], meta["kr"], meta["tau"], meta["delta"], meta["u"]), fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def global_map(csvp, png):
    rows = read(csvp)
    kv, kr, cls = grid_of(rows, "class")
    _, _, eps = grid_of(rows, "epsilon")
    _, _, mre = grid_of(rows, "max_re")
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    img = np.zeros(cls.shape + (3,))
    img[cls == 0] = (0.45, 0.0, 0.0)      # locally unstable
    img[cls == 1] = (0.2, 0.7, 0.2)       # globally stable
    ax.imshow(img, origin="lower", extent=(kv[0], kv[-1], kr[0], kr[-1]), aspect="auto")
    e = np.where(cls == 2, eps, np.nan)
    if np.isfinite(e).any():
        pc = ax.pcolormesh(kv, kr, e, cmap="YlOrRd_r", shading="auto")
        fig.colorbar(pc, ax=ax, label=r"$\epsilon = \ln|\beta_s - \beta_u|$ (45)")
    dec = np.where(cls > 0, -mre, np.nan)
    if np.isfinite(dec).any():
        c = ax.contour(kv, kr, dec, levels=6, colors="k", linewidths=0.6)
        ax.clabel(c, fontsize=6, fmt="%.1f")
    ax.set_xlabel(r"$k_v$ [rad/(m s)]")
    ax.set_ylabel(r"$k_r$ [1/s]")
    ax.set_title("dark red: unstable; green: only equilibrium; colours: epsilon; lines: decay rate", fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def simulate(csvp, png):
    d = np.genfromtxt(csvp, delimiter=",", names=True)
    fig, ax = plt.subplots(2, 1, figsize=(6.0, 4.5), sharex=True)
    ax[0].plot(d["t"], d["v"], "b-")
    ax[0].set_ylabel("v [m/s]")
    ax[1].plot(d["t"], d["r"], "r-")
    ax[1].set_ylabel("r [rad/s]")
    ax[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def main():
    if sys.argv[1:2] in (["-h"], ["--help"]):
        sys.stdout.write(__doc__)
        return 0
    if len(sys.argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    kind, csvp, png = sys.argv[1:]
    fn = {"chart": chart, "zeta-curve": zeta_curve, "phase-plane": phase_plane,
          "global-map": global_map, "simulate": simulate}.get(kind)
    if fn is None:
        sys.stderr.write("unknown kind %s\n" % kind)
        return 2
    fn(csvp, png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
