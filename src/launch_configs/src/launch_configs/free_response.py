"""Fit of a few modes to a measured free response (numpy only): the poles of psi2, psi1, Y.

Once the fast roots have died out, the free response of the linearised closed loop is, in every
state component, a combination of the same slow modes: exp(-a t) for a real root -a,
exp(-b t) cos(c t), exp(-b t) sin(c t) for a pair -b +- i c. For given poles the amplitudes are
linear (least squares per signal); the poles are found by minimising the remaining residual
(variable projection) with Levenberg-Marquardt from several starts. Models: one pair, one real
root, a real root and a pair; the simplest whose residual is within 10 % of the best wins.

Noise enters only through the residual; unlike the matrix pencil no SVD rank has to be chosen,
so noise does not create spurious poles. The signals are normalised by their noise floor, so
each counts by its signal-to-noise ratio.
"""
import math

import numpy as np

MODELS = ("pair", "real", "real+pair")  # the order of the fits (the last starts from the others)


def _basis(t, model, p, offset=False):
    cols = []
    k = 0
    if "real" in model:
        cols.append(np.exp(-p[k] * t))
        k += 1
    if "pair" in model:
        b, c = p[k], abs(p[k + 1])
        e = np.exp(-b * t)
        cols += [e * np.cos(c * t), e * np.sin(c * t)]
    if offset:
        cols.append(np.ones_like(t))  # a constant offset per signal (sensor offset, bias)
    return np.vstack(cols).T


def _residual(t, Y, model, p):
    with np.errstate(over="ignore", invalid="ignore"):
        B = _basis(t, model, p)
    if not np.all(np.isfinite(B)):
        return np.full(Y.size, 1e6)
    coef, _, _, _ = np.linalg.lstsq(B, Y, rcond=None)
    return (Y - B @ coef).ravel()


def _lm(t, Y, model, p0, iters=60):
    p = np.array(p0, dtype=float)
    r = _residual(t, Y, model, p)
    cost = float(r @ r)
    lam = 1e-3
    for _ in range(iters):
        J = np.empty((r.size, p.size))
        for j in range(p.size):
            h = 1e-6 * max(1.0, abs(p[j]))
            q = p.copy()
            q[j] += h
            J[:, j] = (_residual(t, Y, model, q) - r) / h
        A = J.T @ J
        g = J.T @ r
        improved = False
        for _ in range(8):
            try:
                step = -np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-12), g)
            except np.linalg.LinAlgError:
                lam *= 10
                continue
            q = p + step
            rq = _residual(t, Y, model, q)
            cq = float(rq @ rq)
            if cq < cost:
                p, r, cost = q, rq, cq
                lam = max(lam / 3, 1e-9)
                improved = True
                break
            lam *= 10
        if not improved or np.max(np.abs(step)) < 1e-9 * (1 + np.max(np.abs(p))):
            break
    return p, cost


def fit_modes(t, signals, scales, guesses=()):
    """t [s] from the window start; signals: list of arrays; scales: per-signal noise floors
    (weights 1/scale). guesses: (rate, omega) pairs to start from (omega 0: real).
    Returns dict model, poles (list of (re, im)), rate (-Re of the rightmost), omega (|Im|
    of the rightmost, 0 for real), residual (relative RMS), snr, or None if nothing fits."""
    t = np.asarray(t, dtype=float)
    Y = np.vstack([np.asarray(x, dtype=float) / s for x, s in zip(signals, scales)]).T
    total = float(np.sum((Y - Y.mean(axis=0)) ** 2))
    if total <= 0:
        return None
    rates = sorted(set([0.05, 0.2, 0.5, 1.0, 2.0] + [max(0.02, g[0]) for g in guesses]))
    omegas = sorted(set([1.0, 2.5, 4.0, 6.0] + [g[1] for g in guesses if g[1] > 0.3]))
    results = {}
    for model in MODELS:
        starts = []
        if model == "real":
            starts = [[r] for r in rates]
        elif model == "pair":
            starts = [[r, w] for r in rates for w in omegas]
        else:
            # from the single-mode fits: their pair with a few real roots, their real root
            # with a few pairs
            pr, rr = results["pair"][0], results["real"][0]
            starts = [[ra, pr[0], pr[1]] for ra in (0.2, 0.5, 1.0, 2.0, rr[0])] + \
                [[rr[0], r, w] for r in (0.1, 0.3, 1.0) for w in omegas]
        best = None
        for s in starts:
            p, c = _lm(t, Y, model, s, iters=25)
            if best is None or c < best[1]:
                best = (p, c)
        p, c = _lm(t, Y, model, best[0], iters=80)
        results[model] = (p, c)
    cmin = min(c for _, c in results.values())
    model = next(m for m in MODELS if results[m][1] <= 1.1 * cmin + 1e-12)
    p, c = results[model]
    poles = []
    k = 0
    if "real" in model:
        poles.append((-float(p[0]), 0.0))
        k = 1
    if "pair" in model:
        poles.append((-float(p[k]), abs(float(p[k + 1]))))
    right = max(poles, key=lambda z: z[0])
    return {"model": model, "poles": poles, "rate": -right[0], "omega": right[1],
            "residual": math.sqrt(c / total), "n": int(t.size),
            "costs": {m: float(v[1]) for m, v in results.items()}}
