#!/usr/bin/python3
"""Fig. 3 of paper 003 from Python: the stability charts of the completely linearised oversteer
vehicle at u = 35 m/s in the plane of the control gains (k_v, k_r), for the delays
tau = 0, 0.1, 0.2, 0.3, 0.5 and 0.7 s, with the number of unstable characteristic roots (shaded:
stable), the static boundaries (red) and the dynamic (Hopf) ones (black). Beyond the critical
delay tau_cr = 0.691 s (paper 003, section 4) no gains stabilise the vehicle: panel (f) has no
stable cell.

The system is the package's system file systems/vsc_linear.yaml (paper 003, eqs. 13 and 18-19),
evaluated by the delay_stability module; tau = 0 is the undelayed loop A0 + A(tau), whose roots
are the eigenvalues (numpy).

usage: paper003_fig3.py [--out fig3.png] [--n 80] [--threads 2]"""
import argparse
import sys

import numpy as np

import delay_stability as ds

DELAYS = (0.0, 0.1, 0.2, 0.3, 0.5, 0.7)  # [s], the panels (a)-(f)
KV = (-1.5, 2.0)  # k_v [rad/(m s)], the window of the paper's panel (c)
KR = (-4.0, 18.0)  # k_r [1/s]
SPEED = 35.0  # u [m/s]


def undelayed_chart(s, kv, kr):
    """tau = 0: the eigenvalues of A0 + A(tau) on the grid."""
    unstable = np.zeros((len(kv), len(kr)), dtype=int)
    for i, a in enumerate(kv):
        for j, b in enumerate(kr):
            m = s.matrices(k_v=a, k_r=b, u=SPEED)
            ev = np.linalg.eigvals(m["A0"] + sum(t[0] for t in m["terms"]))
            unstable[i, j] = int(np.sum(ev.real > 1e-9))
    return unstable


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="paper003_fig3.png", help="the PNG to write")
    ap.add_argument("--n", type=int, default=80, help="grid points per axis (default 80)")
    ap.add_argument("--threads", type=int, default=2, help="threads of the charts (default 2)")
    a = ap.parse_args(argv)
    if not 2 <= a.n <= 2000:
        ap.error("--n %d: allowed 2 to 2000" % a.n)
    if not 1 <= a.threads <= 256:
        ap.error("--threads %d: allowed 1 to 256" % a.threads)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = ds.load_system(ds.system_path("vsc_linear.yaml"))
    kv = np.linspace(KV[0], KV[1], a.n)
    kr = np.linspace(KR[0], KR[1], a.n)
    fig, axes = plt.subplots(2, 3, figsize=(12, 7.5), sharex=True, sharey=True)
    for k, (tau, ax) in enumerate(zip(DELAYS, axes.flat)):
        sys.stderr.write("paper003_fig3: panel (%s), tau = %g s\n" % ("abcdef"[k], tau))
        if tau == 0.0:
            unstable = undelayed_chart(s, kv, kr)
            curves = []
        else:
            c = s.chart(x=("k_v", KV[0], KV[1], a.n), y=("k_r", KR[0], KR[1], a.n), threads=a.threads,
                        u=SPEED, tau=tau)
            unstable = c["unstable_roots"]
            curves = s.boundary(x=("k_v", KV[0], KV[1]), y=("k_r", KR[0], KR[1]), u=SPEED,
                                tau=tau)
        # shaded: stable (no unstable root); lighter for 1, 2, ... unstable roots
        top = max(3, int(unstable.max()))
        shades = ["0.6"] + ["%.2f" % (1.0 - 0.07 * (k - 1)) for k in range(1, top + 1)]
        ax.contourf(kv, kr, unstable.T, levels=np.arange(-0.5, top + 1.0), colors=shades)
        for cv in curves:
            ax.plot(cv["x"], cv["y"], "r-" if cv["kind"] == "static" else "k-", lw=1.2)
        stable = float(np.mean(unstable == 0))
        ax.set_title("(%s) tau = %g s: %.1f %% stable" % ("abcdef"[k], tau, 100 * stable))
        print("tau %.2f s: stable fraction of the window %.4f" % (tau, stable))
        if k >= 3:
            ax.set_xlabel("k_v [rad/(m s)]")
        if k % 3 == 0:
            ax.set_ylabel("k_r [1/s]")
    fig.suptitle("Paper 003, Fig. 3: oversteer vehicle, linearised, u = 35 m/s "
                 "(shaded: stable; red: static, black: dynamic boundaries)")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("wrote %s" % a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
