"""Response analysis of a closed-loop run: numpy only, no ROS (the 'core' of bag_report).

All functions take plain arrays (time [s], signals in SI units / rad) and return plain dicts,
so that they can be tested on analytic responses.

Decay rate: the small-perturbation response of a linear(ised) closed loop is dominated, once
the faster roots have died out, by its rightmost root lambda = -zeta + i omega:
    x(t) ~ A exp(-zeta t) cos(omega t + phi).
The extrema of x (peaks of |x|) then lie exactly on A' exp(-zeta t) (they are spaced pi/omega
apart), so a least-squares line through log|x| at the peaks has slope -zeta. A non-oscillatory
response (real rightmost root) has no interior peaks; there log|x| itself is fitted over the
tail where it is linear. zeta > 0 means decaying (stable), zeta < 0 growing.
"""
import math

import numpy as np

SETTLING_BAND = 0.02  # settling band, fraction of the largest deviation [-]


class AnalysisError(ValueError):
    """Input arrays that cannot be analysed (too short, non-finite, non-increasing time)."""


def check_series(t, x, name, min_samples=10):
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or x.shape != t.shape:
        raise AnalysisError("%s: time and values must be 1-D arrays of equal length (got %s, %s)"
                            % (name, t.shape, x.shape))
    if t.size < min_samples:
        raise AnalysisError("%s: %d samples, at least %d needed" % (name, t.size, min_samples))
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise AnalysisError("%s: non-finite samples (NaN/Inf)" % name)
    if np.any(np.diff(t) <= 0):
        raise AnalysisError("%s: time stamps do not increase" % name)
    return t, x


def noise_level(x):
    """Robust estimate of white measurement noise [unit of x] from the second difference.

    For a smooth signal sampled finely the second difference is ~x'' dt^2 (tiny); for white noise
    of std s it has std s sqrt(6). The MAD makes it insensitive to a few jumps.
    """
    x = np.asarray(x, dtype=float)
    if x.size < 5:
        return 0.0
    d2 = np.diff(x, 2)
    mad = np.median(np.abs(d2 - np.median(d2)))
    return 1.4826 * mad / math.sqrt(6.0)


def _half_cycles(x, floor):
    """Number of sign runs of x beyond +-floor (zero crossings with hysteresis, plus one)."""
    sign, runs = 0, 0
    for v in x:
        s = 1 if v > floor else (-1 if v < -floor else 0)
        if s and s != sign:
            runs += 1
            sign = s
    return runs


def _refine_peak(t, a, i):
    """Parabolic refinement of a peak of a = |x| at sample i, done on log a (exact for a pure
    exponential, good near the extremum of a cosine). Returns (t_peak, a_peak)."""
    if i <= 0 or i >= len(a) - 1 or a[i - 1] <= 0 or a[i + 1] <= 0 or a[i] <= 0:
        return t[i], a[i]
    y0, y1, y2 = math.log(a[i - 1]), math.log(a[i]), math.log(a[i + 1])
    h0, h1 = t[i] - t[i - 1], t[i + 1] - t[i]
    # parabola through (-h0, y0), (0, y1), (h1, y2)
    denom = h0 * h1 * (h0 + h1)
    if denom <= 0:
        return t[i], a[i]
    c2 = (h0 * (y2 - y1) + h1 * (y0 - y1)) / denom
    c1 = ((y2 - y1) * h0 * h0 - (y0 - y1) * h1 * h1) / denom
    if c2 >= 0:
        return t[i], a[i]
    s = -c1 / (2 * c2)
    if not (-h0 <= s <= h1):
        return t[i], a[i]
    return t[i] + s, math.exp(y1 + c1 * s + c2 * s * s)


def find_peaks_abs(t, x, floor):
    """One peak of |x| per half-cycle: list of (t_peak, |x|_peak), refined.

    Half-cycles are separated by sign changes with hysteresis (x must pass beyond +-floor on the
    other side), so measurement noise around a zero crossing does not create peaks. A half-cycle
    whose maximum is at the first or last sample (start of the window, or cut off by its end) is
    not a peak, nor is the last one unless |x| has fallen below half its maximum by the end.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    a = np.abs(x)
    n = len(a)
    peaks = []
    sign = 0
    seg_start = 0
    bounds = []
    for i in range(n):
        if x[i] > floor:
            s = 1
        elif x[i] < -floor:
            s = -1
        else:
            continue
        if sign == 0:
            sign = s
        elif s != sign:
            bounds.append((seg_start, i))
            seg_start = i
            sign = s
    bounds.append((seg_start, n))
    for k, (lo, hi) in enumerate(bounds):
        i = lo + int(np.argmax(a[lo:hi]))
        if i == 0 or i == n - 1 or a[i] <= floor:
            continue
        if k == len(bounds) - 1 and a[-1] > 0.5 * a[i]:
            continue  # last half-cycle cut by the window end: its maximum may lie beyond it
        peaks.append(_refine_peak(t, a, i))
    return peaks


def _linfit(x, y, w=None):
    """Weighted least-squares line y = slope x + intercept; returns (slope, intercept, r2)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    w = np.ones_like(x) if w is None else np.asarray(w, dtype=float)
    sw = np.sqrt(w)
    # centred abscissa: wall-clock stamps (~1.7e9 s) would swamp the slope in the least squares
    x0 = float(x[0]) if x.size else 0.0
    A = np.vstack([x - x0, np.ones_like(x)]).T
    coef, _, _, _ = np.linalg.lstsq(A * sw[:, None], y * sw, rcond=None)
    yhat = A @ coef
    coef = np.array([coef[0], coef[1] - coef[0] * x0])
    ybar = float(np.sum(w * y) / np.sum(w))
    ss_res = float(np.sum(w * (y - yhat) ** 2))
    ss_tot = float(np.sum(w * (y - ybar) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return float(coef[0]), float(coef[1]), r2


def fit_decay_rate(t, x, t_start=None, t_end=None, floor=None, skip_fraction=0.5, name="signal"):
    """Fitted exponential decay rate zeta [1/s] of x(t) about 0 on [t_start, t_end].

    floor: amplitudes at or below it are ignored (numerical floor or measurement noise); default
    max(1e-7 max|x|, 20 x noise_level(x)).
    skip_fraction: peaks above skip_fraction * (largest peak) at the very start are kept only if
    fewer than 3 peaks would remain (they carry the faster roots); for the log-linear tail only
    samples below skip_fraction * max|x| are used.
    Returns a dict: rate (zeta, > 0 decays), method ('peaks' | 'log-linear' | None), points,
    r2, t_from, t_to, omega (from the peak spacing, [rad/s], None if not oscillatory),
    amplitude (envelope at t_from), message.
    """
    t, x = check_series(t, x, name)
    sel = np.ones_like(t, dtype=bool)
    if t_start is not None:
        sel &= t >= t_start
    if t_end is not None:
        sel &= t <= t_end
    t, x = t[sel], x[sel]
    out = {"rate": None, "method": None, "points": 0, "r2": None, "t_from": None, "t_to": None,
           "omega": None, "amplitude": None, "message": ""}
    if t.size < 10:
        out["message"] = "%s: fewer than 10 samples in the analysis window" % name
        return out
    a = np.abs(x)
    amax = float(np.max(a))
    if amax <= 0:
        out["message"] = "%s is identically zero in the analysis window" % name
        return out
    noise = noise_level(x)
    if floor is None:
        floor = max(1e-7 * amax, 20.0 * noise)
    peaks = _fit_peaks(find_peaks_abs(t, x, floor), skip_fraction)
    if len(peaks) >= 3:
        tp = np.array([p[0] for p in peaks])
        ap = np.array([p[1] for p in peaks])
        # the error of log|x| at a peak is ~ noise / |x|: weight accordingly
        w = 1.0 / ((noise / ap) ** 2 + 1e-6)
        slope, icpt, r2 = _linfit(tp, np.log(ap), w)
        out.update(rate=-slope, method="peaks", points=len(peaks), r2=r2, t_from=float(tp[0]),
                   t_to=float(tp[-1]), amplitude=float(math.exp(icpt + slope * tp[0])))
        spacing = np.diff(tp)
        if spacing.size:
            out["omega"] = float(math.pi / np.mean(spacing))
        return out
    if len(peaks) > 0 and _half_cycles(x, floor) >= 3:
        out["message"] = ("%s oscillates but has only %d usable peaks in the window; a longer "
                          "window is needed" % (name, len(peaks)))
        return out
    return _fit_log_linear(t, x, floor, skip_fraction, name, out)


def _fit_peaks(peaks, skip_fraction):
    """The peaks the peak fit uses: from the largest one (before it the response is still
    building up), unless the largest is in the last third of the peaks: then the response
    grows, keep them all; then without the leading peaks dominated by the faster roots when
    enough peaks remain."""
    if peaks:
        k0 = int(np.argmax([p[1] for p in peaks]))
        if k0 < (2 * len(peaks)) // 3 or len(peaks) < 3:
            peaks = peaks[k0:]
    if len(peaks) >= 6:
        lead = [p for p in peaks if p[1] > skip_fraction * peaks[0][1]]
        if len(peaks) - len(lead) >= 3:
            peaks = peaks[len(lead):]
    return peaks


def _fit_log_linear(t, x, floor, skip_fraction, name, out):
    """fit_decay_rate of a non-oscillatory x: log-linear tail after the maximum, away from the
    floor and the start (a growing response: from the start to the maximum)."""
    a = np.abs(x)
    amax = float(np.max(a))
    imax = int(np.argmax(a))
    tail = np.arange(t.size) >= imax
    use = tail & (a > floor) & (a < skip_fraction * amax)
    # one sign only (after the last zero crossing of the tail)
    sgn = np.sign(x)
    cross = np.where(tail[1:] & (sgn[1:] != sgn[:-1]))[0]
    if cross.size:
        use &= np.arange(t.size) > cross[-1]
    idx = np.where(use)[0]
    if idx.size < 5:
        # growing response: fit from the start to the maximum
        if imax >= 5 and a[imax] > 2 * a[0] and a[0] > floor:
            idx = np.arange(0, imax + 1)
            idx = idx[a[idx] > floor]
        if idx.size < 5:
            out["message"] = ("%s: no usable decay (fewer than 3 peaks and no exponential tail "
                              "above the floor %.3g)" % (name, floor))
            return out
    slope, icpt, r2 = _linfit(t[idx], np.log(a[idx]))
    out.update(rate=-slope, method="log-linear", points=int(idx.size), r2=r2,
               t_from=float(t[idx[0]]), t_to=float(t[idx[-1]]),
               amplitude=float(math.exp(icpt + slope * t[idx[0]])))
    return out


def settling_time(t, x, target=0.0, t_start=None, t_end=None, band=SETTLING_BAND, scale=None):
    """Time [s] after t_start from which |x - target| stays within band * scale until t_end.

    scale defaults to the largest |x - target| in the window. Returns None when the last sample
    is outside the band (not settled) and 0 when the whole window is inside.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    sel = np.ones_like(t, dtype=bool)
    if t_start is not None:
        sel &= t >= t_start
    if t_end is not None:
        sel &= t <= t_end
    t, x = t[sel], x[sel]
    if t.size == 0:
        return None
    dev = np.abs(x - target)
    if scale is None:
        scale = float(np.max(dev))
    if scale <= 0:
        return 0.0
    outside = np.where(dev > band * scale)[0]
    t0 = t[0] if t_start is None else t_start
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if last == t.size - 1:
        return None
    return float(t[last + 1] - t0)


def jackknife_events(t, psi2, flag=None, limit=1.2):
    """Times [s] at which the jackknife condition starts: the plant's flag rising (when given)
    or |psi2| first exceeding limit [rad]. Returns a sorted list of dicts {t, psi2, source}."""
    t = np.asarray(t, dtype=float)
    psi2 = np.asarray(psi2, dtype=float)
    events = []
    if flag is not None:
        f = np.asarray(flag, dtype=bool)
        rise = np.where(f & ~np.concatenate([[False], f[:-1]]))[0]
        for i in rise:
            events.append({"t": float(t[i]), "psi2": float(psi2[i]), "source": "plant flag"})
    over = np.abs(psi2) > limit
    rise = np.where(over & ~np.concatenate([[False], over[:-1]]))[0]
    for i in rise:
        if not any(abs(e["t"] - t[i]) < 1e-9 for e in events):
            events.append({"t": float(t[i]), "psi2": float(psi2[i]),
                           "source": "|psi2| > %.3g rad" % limit})
    events.sort(key=lambda e: e["t"])
    return events


def classify(fit, jackknifes, amp_start, amp_end, rate_tol=1e-3):
    """Stable / unstable verdict of a perturbation response.

    fit: result of fit_decay_rate for the headline signal; jackknifes: list of events;
    amp_start, amp_end: largest |x| in the first and last 10 % of the window.
    Returns (verdict, reason) with verdict in 'stable', 'unstable', 'marginal', 'inconclusive'.
    """
    if jackknifes:
        return "unstable", "jackknife at t = %.3f s" % jackknifes[0]["t"]
    rate = fit.get("rate") if fit else None
    if rate is not None and fit.get("r2") is not None and fit["r2"] > 0.9:
        if rate > rate_tol:
            if amp_end > amp_start:
                return "inconclusive", ("fitted decay %.4g 1/s but the amplitude grew over the "
                                        "window" % rate)
            return "stable", "fitted decay rate %.4g 1/s > 0" % rate
        if rate < -rate_tol:
            return "unstable", "fitted growth rate %.4g 1/s" % (-rate)
        return "marginal", "fitted rate %.3g 1/s within +-%.g of zero" % (rate, rate_tol)
    if amp_start > 0 and amp_end < 0.1 * amp_start:
        return "stable", "amplitude fell below 10 % of its start (no clean exponential fit)"
    if amp_start > 0 and amp_end > 2 * amp_start:
        return "unstable", "amplitude more than doubled (no clean exponential fit)"
    if rate is not None:
        return "inconclusive", ("no clean exponential: fit r^2 = %.3f over %d points (window too "
                                "short or response not exponential)" % (fit["r2"], fit["points"]))
    return "inconclusive", (fit.get("message") or "no fit") if fit else "no fit"


def edge_amplitudes(t, x, t_start=None, t_end=None, fraction=0.1):
    """Largest |x| in the first and in the last `fraction` of the window."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    t0 = t[0] if t_start is None else t_start
    t1 = t[-1] if t_end is None else t_end
    span = t1 - t0
    first = (t >= t0) & (t <= t0 + fraction * span)
    last = (t >= t1 - fraction * span) & (t <= t1)
    a0 = float(np.max(np.abs(x[first]))) if np.any(first) else 0.0
    a1 = float(np.max(np.abs(x[last]))) if np.any(last) else 0.0
    return a0, a1


def lane_change_metrics(t, Y, width, t_start, t_end=None):
    """Lane change to Y = width starting at t_start: final error, overshoot beyond the target
    [m] (positive past the lane, in the direction of the change), settling time [s]."""
    t = np.asarray(t, dtype=float)
    Y = np.asarray(Y, dtype=float)
    sel = t >= t_start
    if t_end is not None:
        sel &= t <= t_end
    if not np.any(sel) or width == 0:
        return None
    ts, ys = t[sel], Y[sel]
    sgn = 1.0 if width > 0 else -1.0
    overshoot = float(max(0.0, np.max(sgn * (ys - width))))
    return {
        "width": float(width),
        "final_error": float(ys[-1] - width),
        "overshoot": overshoot,
        "settling_time": settling_time(ts, ys, target=width, t_start=t_start,
                                       scale=abs(width)),
    }


def _pencil(Vt, order, h, tu, t0, rows):
    """Poles of the reduced pencil of the given order, their shares and the relative residual."""
    V = Vt[:order, :].T  # (L+1) x order
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1, :]) @ V[1:, :])
    z = z[np.abs(z) > 1e-12]
    if z.size == 0:
        return None
    s_poles = np.log(z.astype(complex)) / h
    E = np.exp(np.outer(tu - t0, s_poles))
    share = np.zeros(len(s_poles))
    num, den = 0.0, 0.0
    for r in rows:
        c, _, _, _ = np.linalg.lstsq(E, r.astype(complex), rcond=None)
        share = np.maximum(share, np.abs(c) * np.max(np.abs(E), axis=0))
        num += float(np.sum(np.abs(E @ c - r) ** 2))
        den += float(np.sum(r ** 2))
    share = share / max(float(np.max(share)), 1e-300)
    return s_poles, share, (math.sqrt(num / den) if den > 0 else 0.0)


def modal_fit(t, signals, t_start=None, t_end=None, samples=600, rel_tol=1e-7, max_order=12,
              min_share=1e-2):
    """Poles of a free response by the (multi-signal) matrix pencil method.

    The free response of a linear(ised) system is sum_i c_i exp(s_i t) in every state component,
    with the same poles s_i. The signals are resampled uniformly (h = window / samples), each
    normalised by its largest |value|, stacked as Hankel matrices; the SVD keeps the components
    above max(rel_tol * s_0, 4 x noise) (at most max_order); the eigenvalues z_i of the reduced
    pencil give s_i = log(z_i) / h. Amplitudes follow by least squares; the dominant pole is the
    one (of those contributing at least min_share of the largest) that carries the response in
    the middle of the window.
    Poles faster than the sampling resolves (|z| tiny) are dropped.
    Returns dict: rate (-Re of the dominant pole), omega (|Im|), poles (list of (re, im, share)),
    order, h, t_from, t_to, residual (relative RMS), message.
    """
    t = np.asarray(t, dtype=float)
    out = {"rate": None, "omega": None, "poles": [], "order": 0, "h": None, "t_from": None,
           "t_to": None, "residual": None, "message": ""}
    t0 = t[0] if t_start is None else max(t_start, t[0])
    t1 = t[-1] if t_end is None else min(t_end, t[-1])
    if not t1 > t0:
        out["message"] = "empty window"
        return out
    n = int(samples)
    h = (t1 - t0) / (n - 1)
    tu = t0 + h * np.arange(n)
    rows = []
    noise = 0.0
    for x in signals:
        x = np.asarray(x, dtype=float)
        xu = np.interp(tu, t, x)
        s = float(np.max(np.abs(xu)))
        if s <= 0:
            continue
        xu = xu / s
        noise = max(noise, noise_level(x) / s)
        rows.append(xu)
    if not rows:
        out["message"] = "all signals are zero in the window"
        return out
    L = n // 2  # pencil parameter
    Hfull = np.vstack([np.array([r[i:i + L + 1] for i in range(n - L)]) for r in rows])
    U, S, Vt = np.linalg.svd(Hfull, full_matrices=False)
    thr = max(rel_tol * S[0], 4.0 * noise * math.sqrt(Hfull.shape[0]))
    M = int(min(max_order, np.sum(S > thr)))
    if M < 1:
        out["message"] = "no component above the noise"
        return out
    # parsimony: the smallest order whose residual is within a factor of the best one (extra
    # orders fit the last bits of nonlinearity or noise with spurious, cancelling poles)
    fits = []
    for order in range(1, M + 1):
        fit = _pencil(Vt, order, h, tu, t0, rows)
        if fit is not None:
            fits.append((order, fit))
    if not fits:
        out["message"] = "no pole found"
        return out
    best = min(f[1][2] for f in fits)
    order, (s_poles, share, res) = next(f for f in fits if f[1][2] <= 1.1 * best + 1e-5)
    M = order
    res_num, res_den = res * res, 1.0
    order = np.argsort(-s_poles.real)
    poles = [(float(s_poles[i].real), float(s_poles[i].imag), float(share[i])) for i in order]
    # dominant: the mode that carries the response in the middle of the window (share times
    # its decay over half the window); a weak slow pole fitted to the numerical floor or to a
    # nonlinear remainder does not take over, a real slow mode does
    half = 0.5 * (t1 - t0)
    cand = [p for p in poles if p[2] >= min_share] or poles
    dom = max(cand, key=lambda p: p[2] * math.exp(min(p[0] * half, 700.0)))
    out.update(rate=-dom[0], omega=abs(dom[1]), poles=poles, order=M, h=h, t_from=float(t0),
               t_to=float(t1), residual=math.sqrt(res_num / res_den) if res_den > 0 else None)
    return out


def modal_fit_auto(t, signals, t_start=None, t_end=None, starts=(0.0, 0.1, 0.2, 0.3), **kw):
    """modal_fit over windows starting at these fractions of [t_start, t_end] (the first part of
    a response to a large perturbation is not linear: steering near its limit); the fit with
    the smallest relative residual wins. Adds window_start to the result."""
    t = np.asarray(t, dtype=float)
    a = t[0] if t_start is None else t_start
    b = t[-1] if t_end is None else t_end
    best = None
    for f in starts:
        m = modal_fit(t, signals, a + f * (b - a), b, **kw)
        if m["rate"] is None or m["residual"] is None:
            continue
        if best is None or m["residual"] < best["residual"]:
            best = m
    if best is None:
        return modal_fit(t, signals, a, b, **kw)
    best["window_start"] = best["t_from"]
    return best
