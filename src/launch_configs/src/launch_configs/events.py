"""Perturbation events in a recording: onset detection, noise floor, per-event free-response
analysis and the run summary (numpy only, no ROS; used by bag_report for rig runs).

A rig run is a quiet straight motion interrupted by pushes of the trailer, by hand or through the
emulator's reset service, at any moment, often several per recording, with sensor noise on
every signal. The simulated runs' single perturbation at t = 0 is the special case of one event
at the start of the bag.

Noise floor. The quiet parts of a recording are where every signal stays near its resting value;
the floor of a signal is NOISE_K times the robust spread (1.4826 MAD) of its quiet samples, i.e.
the amplitude that noise alone practically never exceeds. It is found iteratively: the spread of
the whole signal first (pushes are short against the quiet time, the MAD ignores them), then of
the samples that are not within QUIET_PAD s of a departure.

Onsets. An onset is a departure of psi2, psi1 or Y above ONSET_K floors after a quiet period of
at least QUIET_MIN s (or from the first sample: the bag starts perturbed), or a jump: a step of
psi2 (or psi1, Y) between two consecutive samples larger than JUMP_K floors and larger than what
the signal's own motion explains (a reset of the emulated rig, or a push during a response).
The onset time is moved back to the last sample still within the floor.

Per event: the free response from the onset to the next onset (or the end, or a jackknife),
cut where it has decayed into the floor (the fit window is set by the noise floor). Decay rate
by a fit of the slow modes (a real root and/or a pair) to psi2, psi1, Y from SKIP s after the
onset (free_response.fit_modes); the matrix pencil (analysis.modal_fit_auto) and the peak fit
on psi2 whose floor is the noise floor (peaks at the floor are not fitted) are kept as
cross-checks and stand in when the mode fit fails; peak |psi2|, settling time (into max(2 % of
the peak, floor)), verdict with a reason a person can act on.
"""
import math

import numpy as np

from . import analysis, free_response

SIGNALS = ("psi2", "psi1", "Y")
NOISE_K = 4.0      # floor = NOISE_K x robust noise spread [-]
ONSET_K = 5.0      # a departure above ONSET_K floors starts an event [-]
JUMP_K = 2.5       # a 3-sample step this many times what noise and motion explain is a jump [-]
QUIET_MIN = 0.5    # quiet time needed before an onset [s]
QUIET_PAD = 1.0    # samples this close to a departure do not count as quiet [s]
MIN_WINDOW = 3.0   # shorter free responses are not analysed [s]
MIN_PEAK_FLOORS = 5.0  # a response whose peak is below this many floors is too small to fit
MODAL_RESIDUAL = 0.05  # the pencil's rate is used when its relative residual is below this
SKIP = 0.5         # the mode fit starts this long after the onset (the push, the fast roots) [s]
MODE_RESIDUAL = 0.3  # the mode fit's rate is used when its relative residual is below this


def robust_spread(x):
    """1.4826 x median absolute deviation about the median (std of Gaussian noise)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(x - np.median(x))))


def _quantum(x):
    """Smallest non-zero step between distinct values (the sensor's quantisation), 0 if none."""
    u = np.unique(np.round(np.asarray(x, dtype=float), 12))
    if u.size < 2:
        return 0.0
    d = np.diff(u)
    d = d[d > 0]
    return float(np.min(d)) if d.size else 0.0


def _dilate(mask, t, pad):
    """mask widened by pad [s] on both sides (sorted t)."""
    out = mask.copy()
    idx = np.where(mask)[0]
    if idx.size == 0:
        return out
    lo = np.searchsorted(t, t[idx] - pad, side="left")
    hi = np.searchsorted(t, t[idx] + pad, side="right")
    diff = np.zeros(t.size + 1, dtype=int)
    np.add.at(diff, lo, 1)
    np.add.at(diff, hi, -1)
    return np.cumsum(diff[:-1]) > 0


def _window_sigma(t, x, width=0.5):
    """Noise spread from the quietest short windows: the residual spread about a straight line
    in windows of width [s]; the median of the quietest quarter of the windows. Works when the
    responses fill most of the recording (no long quiet part to take the MAD of)."""
    edges = np.arange(t[0], t[-1] + width, width)
    idx = np.searchsorted(t, edges)
    sig, mean = [], []
    for a, b in zip(idx[:-1], idx[1:]):
        if b - a < 8:
            continue
        tt, xx = t[a:b] - t[a], x[a:b]
        c = np.polyfit(tt, xx, 1)
        sig.append(float(np.std(xx - np.polyval(c, tt))))
        mean.append(float(np.mean(np.abs(xx))))
    if not sig:
        return robust_spread(x), float(np.median(x))
    sig = np.array(sig)
    sig = sig[sig > 0] if np.any(sig > 0) else sig  # a signal held constant (not yet armed)
    k = max(1, sig.size // 4)
    order = np.argsort(sig)[:k]
    return float(np.median(sig[order])), 0.0


def noise_floors(t, signals, iterations=4, exclude=None):
    """Per-signal resting value, noise spread and floor from the quiet parts.

    signals: dict name -> array. Returns (floors dict name -> {base, sigma, floor, quantum},
    quiet mask). A noise-free signal (simulation) gets a floor of 1e-9 x its largest deviation
    (at least 1e-12), so that only numerical noise counts as quiet.
    """
    t = np.asarray(t, dtype=float)
    ok = np.ones(t.size, dtype=bool) if exclude is None else ~np.asarray(exclude, dtype=bool)
    # first guess: the quietest short windows; quiet = within that floor of zero
    loud = ~ok
    sg0 = {}
    for name, x in signals.items():
        x = np.asarray(x, dtype=float)
        sg, _ = _window_sigma(t, x)
        sg0[name] = sg
        loud |= np.abs(x) > max(NOISE_K * sg, _quantum(x[: min(x.size, 5000)]), 1e-12)
    quiet = ~_dilate(loud, t, QUIET_PAD) & ok
    if np.count_nonzero(quiet) < max(20, 0.02 * t.size):
        # no quiet part (responses fill the recording): the quietest windows decide
        floors = {}
        for name, x in signals.items():
            x = np.asarray(x, dtype=float)
            q = _quantum(x[: min(x.size, 5000)])
            scale = float(np.max(np.abs(x))) if x.size else 0.0
            floors[name] = {"base": 0.0, "sigma": sg0[name], "quantum": q,
                            "floor": max(NOISE_K * sg0[name], 2.0 * q, 1e-9 * scale, 1e-12)}
        return floors, quiet
    floors = {}
    for _ in range(iterations):
        floors = {}
        loud = np.zeros(t.size, dtype=bool)
        for name, x in signals.items():
            x = np.asarray(x, dtype=float)
            q = x[quiet] if np.count_nonzero(quiet) >= 20 else x
            base = float(np.median(q))
            # the std, not the MAD: a quantised resting signal sits on one count most of the
            # time (MAD 0) and the few counts around it are the noise
            sigma = float(np.std(q - base))
            quantum = _quantum(q[: min(q.size, 5000)])
            # a quantised resting signal may sit on one count: the floor is at least one count
            scale = float(np.max(np.abs(x - base))) if x.size else 0.0
            floor = max(NOISE_K * sigma, NOISE_K * sg0[name], 2.0 * quantum, 1e-9 * scale,
                        1e-12)
            floors[name] = {"base": base, "sigma": sigma, "floor": floor, "quantum": quantum}
            loud |= np.abs(x - base) > floor
        new_quiet = ~_dilate(loud | ~ok, t, QUIET_PAD)
        enough = max(20, 0.02 * t.size)
        if np.count_nonzero(new_quiet) < enough or np.array_equal(new_quiet, quiet):
            if np.count_nonzero(new_quiet) >= enough:
                quiet = new_quiet
            break
        quiet = new_quiet
    return floors, quiet


def _jump_sizes(t, x, f):
    """Size of the step at each sample of psi2 x (t [s]) in floors f (3-sample steps, against
    the signal's own motion and the amplitude of the last 0.5 s)."""
    n = t.size
    # steps over 3 samples: the rig's filter spreads a reset over a few samples
    d = np.zeros(n - 1)
    d[:-2] = np.abs(x[3:] - x[:-3])
    dt = np.diff(t)
    dt3 = np.zeros(n - 1)
    dt3[:-2] = t[3:] - t[:-3]
    dt3[-2:] = dt[-2:]
    rate = np.abs(np.diff(x)) / dt
    # the signal's own motion: the median rate of change of the neighbours (a response
    # moves little per sample, a reset a lot in one; a gap of lost samples is a longer
    # step at the same rate)
    # (41 samples: the filtered step of a reset, a few samples long, does not move it)
    pad = np.concatenate([np.full(20, rate[0]), rate, np.full(20, rate[-1])])
    win = np.lib.stride_tricks.sliding_window_view(pad, 41)
    loc = np.median(win, axis=1)
    # and against the amplitude of the last 0.5 s: a push is a sizeable step
    amp = np.abs(x - f["base"])
    k_back = max(1, int(round(0.5 / max(float(np.median(dt)), 1e-6))))
    recent = np.maximum.accumulate(amp)  # placeholder replaced below
    recent = np.array([amp[max(0, i - k_back):i + 1].max() for i in range(n)]) \
        if n < 200000 else recent
    j = np.zeros(n)
    j[1:] = d / np.maximum(f["floor"] + 1.5 * loc * dt3, 0.02 * recent[:-1])
    return j


def _activity(t, signals, floors):
    """(act, act_sig, jumps, jump_sig): per sample the largest deviation in floors and its
    signal's index, and the largest jump (psi2 only) and its signal's index."""
    n = t.size
    act = np.zeros(n)  # activity: largest deviation in floors
    act_sig = np.zeros(n, dtype=int)
    jumps = np.zeros(n)
    jump_sig = np.zeros(n, dtype=int)
    for k, name in enumerate(signals):
        x = np.asarray(signals[name], dtype=float)
        f = floors[name]
        a = np.abs(x - f["base"]) / f["floor"]
        if name != "psi2":
            a[1:] = np.minimum(a[1:], 1.0)  # later departures: a push acts on psi2
            a[0] = a[0] if a[0] > ONSET_K else 0.0
        better = a > act
        act[better] = a[better]
        act_sig[better] = k
        if n > 12 and name == "psi2":  # a push acts on the hitch angle
            j = _jump_sizes(t, x, f)
            better = j > jumps
            jumps[better] = j[better]
            jump_sig[better] = k
    return act, act_sig, jumps, jump_sig


def detect_onsets(t, signals, floors, t_end_limit=None):
    """Onsets: list of dicts {t, index, kind ('start' | 'departure' | 'jump'), signal, size}
    (size: the departure's or jump's size in floors)."""
    t = np.asarray(t, dtype=float)
    n = t.size
    names = list(signals)
    act, act_sig, jumps, jump_sig = _activity(t, signals, floors)
    onsets = []
    quiet_since = t[0]
    inside = False
    last_onset_t = -math.inf
    for i in range(n):
        # a jump (a reset, a push during a response) starts an event wherever it happens
        if onsets and jumps[i] > JUMP_K and t[i] - last_onset_t > MIN_WINDOW:
            k = i  # after the step (3-sample steps, a filtered reset takes a few samples)
            while k < n - 1 and jumps[k + 1] > JUMP_K:
                k += 1
            k = min(n - 1, k + 3)
            # the step starts at i - 1: the previous event ends there
            onsets.append({"t": float(t[k]), "index": int(k), "kind": "jump",
                           "signal": names[jump_sig[i]], "size": float(jumps[i]),
                           "step_index": int(max(0, i - 1))})
            last_onset_t = t[i]
            inside = True
            continue
        if act[i] <= 1.0:
            if inside:
                inside = False
                quiet_since = t[i]
            continue
        # above the floor
        if not inside:
            at_start = not onsets and t[i] - t[0] < QUIET_MIN
            # a push is big: the departure reaches 2 ONSET_K floors within 1 s (noise and the
            # wander of a settled loop do not)
            big = act[i:int(np.searchsorted(t, t[i] + 1.0))].max() >= 2 * ONSET_K
            if act[i] > ONSET_K and big and (at_start or t[i] - quiet_since >= QUIET_MIN) \
                    and t[i] - last_onset_t > MIN_WINDOW:
                # back to the last sample within the floor; a departure within the first
                # QUIET_MIN s is the run's initial perturbation (simulation: t = 0)
                k = i
                while k > 0 and act[k - 1] > 1.0:
                    k -= 1
                if at_start:
                    k = 0
                kind = "start" if k == 0 else "departure"
                onsets.append({"t": float(t[k]), "index": int(k), "kind": kind,
                               "signal": names[act_sig[i]], "size": float(act[i])})
                last_onset_t = t[k]
                inside = True
                continue
            if act[i] > ONSET_K:
                inside = True  # a departure right after a quiet spell too short: part of before
            continue
    return onsets


def _decayed_end(t, x, floor, i0, i1, hold=0.5):
    """End of the useful part of a free response: the first time after its peak from which
    |x| stays within 2 floors for hold [s] (plus a margin of hold), else i1."""
    a = np.abs(x[i0:i1])
    if a.size == 0:
        return i1
    ipk = int(np.argmax(a))
    below = a <= 2.0 * floor
    for j in range(ipk, a.size):
        if below[j]:
            k = np.searchsorted(t[i0:i1], t[i0 + j] + hold)
            if k >= a.size:
                return i1
            if np.all(below[j:k]):
                return min(i1, i0 + int(np.searchsorted(t[i0:i1], t[i0 + j] + 2 * hold)))
    return i1


def _new_event(t, run, floors, i0, i1, number, onset):
    """The event dict of samples [i0, i1) with its psi2 peak filled in; and the deviations from
    the floors' bases per signal."""
    tt = t[i0:i1]
    ev = {"number": number, "onset": float(t[i0]), "kind": (onset or {}).get("kind", "start"),
          "trigger": (onset or {}).get("signal", ""), "window": [float(tt[0]), float(tt[-1])],
          "verdict": "inconclusive", "reason": "", "decay_rate": None, "omega": None,
          "rate_method": None, "peak_psi2": None, "peak_time": None, "settling_time": None,
          "jackknife": None, "fit_window": None, "peak_fit": None, "modal": None,
          "mode_fit": None, "peak_floors": None}
    sig = {s: run[s][i0:i1] - floors[s]["base"] for s in SIGNALS}
    a2 = np.abs(sig["psi2"])
    ipk = int(np.argmax(a2))
    ev["peak_psi2"] = float(run["psi2"][i0 + ipk])
    ev["peak_time"] = float(tt[ipk] - tt[0])
    ev["peak_floors"] = float(a2[ipk] / floors["psi2"]["floor"])
    return ev, sig


def _event_windows(ev, tt, sig, floors, jk):
    """The fit window's end index (onset to the jackknife or to where the response has reached
    the floor); sets ev's fit_window and settling_time."""
    j_end = len(tt)
    if jk:
        j_end = max(2, int(np.searchsorted(tt, jk[0]["t"])))
    ends = [_decayed_end(tt, sig[s], floors[s]["floor"], 0, j_end) for s in SIGNALS]
    j_fit = max(ends) if not jk else j_end
    j_fit = max(j_fit, min(j_end, 10))
    ev["fit_window"] = [float(tt[0]), float(tt[j_fit - 1])]
    # settling: into max(2 % of the peak, floor), from the onset
    a2 = np.abs(sig["psi2"])
    band = max(analysis.SETTLING_BAND * a2.max(), floors["psi2"]["floor"])
    out = np.where(a2 > band)[0]
    if out.size and out[-1] < a2.size - 1:
        ev["settling_time"] = float(tt[out[-1] + 1] - tt[0])
    elif not out.size:
        ev["settling_time"] = 0.0
    return j_fit


def _event_rate(ev, tt, sig, floors, j_fit):
    """The decay rate of the event (mode fit, matrix pencil or peaks, the first good one), set
    in ev; returns (peak fit, modal fit or None) for the verdict's reasons."""
    fl = floors["psi2"]["floor"]
    tf0, tf1 = ev["fit_window"]
    # peak fit on psi2: floor = the noise floor, so peaks in the noise are not fitted
    pf = analysis.fit_decay_rate(tt[:j_fit], sig["psi2"][:j_fit], floor=fl, name="psi2") \
        if j_fit >= 10 else {"rate": None, "message": "window too short"}
    ev["peak_fit"] = {k: pf.get(k) for k in ("rate", "method", "points", "r2", "t_from",
                                             "t_to", "omega", "amplitude", "message")}
    modal = None
    if j_fit >= 20 and tf1 - tf0 > 0.2:
        modal = analysis.modal_fit_auto(tt, [sig[s] for s in SIGNALS], tf0, tf1)
        ev["modal"] = {k: modal.get(k) for k in ("rate", "omega", "poles", "order", "t_from",
                                                 "t_to", "residual", "message")}
    use_modal = modal is not None and modal["rate"] is not None and \
        modal["residual"] is not None and modal["residual"] < MODAL_RESIDUAL
    # the headline: a few slow modes fitted to psi2, psi1, Y after the push (free_response)
    mf = None
    j_skip = int(np.searchsorted(tt, tf0 + SKIP))
    if j_fit - j_skip >= 50 and tf1 - tt[j_skip] > 1.0:
        guesses = []
        if pf.get("rate") is not None and pf.get("omega"):
            guesses.append((pf["rate"], pf["omega"]))
        if use_modal:
            guesses.append((modal["rate"], modal["omega"] or 0.0))
        ts = tt[j_skip:j_fit] - tt[j_skip]
        mf = free_response.fit_modes(ts, [sig[s][j_skip:j_fit] for s in SIGNALS],
                                     [floors[s]["floor"] for s in SIGNALS], guesses)
        if mf is not None:
            mf["t_from"], mf["t_to"] = float(tt[j_skip]), tf1
            ev["mode_fit"] = mf
    if mf is not None and mf["residual"] < MODE_RESIDUAL:
        ev.update(decay_rate=mf["rate"], omega=mf["omega"], rate_method="mode fit (%s)"
                  % mf["model"])
    elif use_modal:
        ev.update(decay_rate=modal["rate"], omega=modal["omega"], rate_method="matrix pencil")
    elif pf.get("rate") is not None and (pf.get("r2") or 0) > 0.9:
        ev.update(decay_rate=pf["rate"], omega=pf.get("omega"), rate_method="peaks")
    return pf, modal


def _event_verdict(ev, a2, fl, pf, modal):
    """The verdict and its reason from the rate and the amplitudes: the peak against the end of
    the window, both compared above the floor fl."""
    rate = ev["decay_rate"]
    tf0, tf1 = ev["fit_window"]
    tail = a2[max(0, int(0.9 * a2.size)):]
    a_end = float(np.max(tail)) if tail.size else 0.0
    a_pk = float(a2.max())
    if rate is not None and rate > 1e-3:
        if a_end > a_pk and a_end > fl:
            ev["verdict"], ev["reason"] = "inconclusive", (
                "fitted decay %.4g 1/s but |psi2| is larger at the end of the window (%.3g rad) "
                "than at its peak after the onset (%.3g rad): a second push or a disturbance "
                "inside the window" % (rate, a_end, a_pk))
        else:
            ev["verdict"], ev["reason"] = "stable", (
                "decay rate %.4g 1/s (%s), |psi2| from %.3g rad to %s" % (
                    rate, ev["rate_method"], a_pk,
                    "the noise floor" if a_end <= fl else "%.3g rad" % a_end))
    elif rate is not None and rate < -1e-3:
        ev["verdict"], ev["reason"] = "unstable", "growth rate %.4g 1/s (%s)" % (
            -rate, ev["rate_method"])
    elif rate is not None:
        ev["verdict"], ev["reason"] = "marginal", "rate %.3g 1/s within +-0.001 of zero" % rate
    elif a_end <= fl and ev["settling_time"] is not None:
        ev["verdict"], ev["reason"] = "stable", (
            "|psi2| fell from %.3g rad into the noise floor %.3g rad (settled after %.2f s; no "
            "clean exponential to fit)" % (a_pk, fl, ev["settling_time"]))
    elif a_end > 2 * a_pk:
        ev["verdict"], ev["reason"] = "unstable", "amplitude more than doubled within the window"
    else:
        ev["reason"] = ("no clean exponential in the %.2f s window (peak fit: %s; pencil "
                        "residual %s): record longer between pushes" % (
                            tf1 - tf0, pf.get("message") or "r^2 %.3f" % (pf.get("r2") or 0),
                            "n/a" if modal is None or modal["residual"] is None
                            else "%.3g" % modal["residual"]))


def analyse_event(t, run, floors, i0, i1, jackknife_limit=1.2, number=0, onset=None):
    """Free response of one event on samples [i0, i1). Returns the event dict."""
    tt = t[i0:i1]
    ev, sig = _new_event(t, run, floors, i0, i1, number, onset)
    fl = floors["psi2"]["floor"]
    a2 = np.abs(sig["psi2"])
    flag = run["jackknifed"][i0:i1]
    if flag.size and flag[0]:
        flag = None  # the flag is still set from before this event (latched): |psi2| decides
    jk = analysis.jackknife_events(tt, run["psi2"][i0:i1], flag, jackknife_limit)
    span = float(tt[-1] - tt[0])
    if jk:
        ev["jackknife"] = jk[0]
        ev["verdict"] = "jackknife"
        ev["reason"] = "jackknife %.2f s after the onset (%s)" % (jk[0]["t"] - tt[0],
                                                                  jk[0]["source"])
    j_fit = _event_windows(ev, tt, sig, floors, jk)
    a_pk = a2.max()
    if a_pk < MIN_PEAK_FLOORS * fl and not jk:
        ev["reason"] = ("the response peaks at |psi2| = %.3g rad, only %.1f x the noise floor "
                        "%.3g rad: push harder (at least %.3g rad) to get a decay rate"
                        % (a_pk, a_pk / fl, fl, 2 * MIN_PEAK_FLOORS * fl))
        return ev
    if span < MIN_WINDOW and not jk:
        ev["reason"] = ("only %.2f s recorded after this onset (until the next push or the end "
                        "of the recording): leave at least %.1f s after each push"
                        % (span, 2 * MIN_WINDOW))
        return ev
    pf, modal = _event_rate(ev, tt, sig, floors, j_fit)
    if not jk:
        _event_verdict(ev, a2, fl, pf, modal)
    return ev


def analyse_events(run, jackknife_limit=1.2, t_end=None, skip_single_start=False):
    """All events of a run (bag_io.read_run's dict). Returns dict floors, onsets, events, summary,
    single_start (the run is one perturbation at its start: a simulation).
    t_end: analyse only up to this time (a lane change starts there). skip_single_start: do not
    analyse the event of such a run (the whole-run analysis covers it)."""
    t = np.asarray(run["t"], dtype=float)
    n_all = t.size
    if t_end is not None:
        n_all = int(np.searchsorted(t, t_end, side="right"))
    t = t[:n_all]
    signals = {s: np.asarray(run[s], dtype=float)[:n_all] for s in SIGNALS}
    jk = np.asarray(run["jackknifed"], dtype=bool)[:n_all] | \
        (np.abs(signals["psi2"]) > jackknife_limit)
    floors, quiet = noise_floors(t, signals, exclude=jk)
    onsets = detect_onsets(t, signals, floors)
    sub = dict(run)
    for s in SIGNALS:
        sub[s] = signals[s]
    sub["jackknifed"] = np.asarray(run["jackknifed"], dtype=bool)[:n_all]
    events = []
    single = len(onsets) == 1 and onsets[0]["kind"] == "start"
    for k, o in enumerate([] if single and skip_single_start else onsets):
        i0 = o["index"]
        i1 = onsets[k + 1].get("step_index", onsets[k + 1]["index"]) \
            if k + 1 < len(onsets) else n_all
        if i1 - i0 < 10:
            continue
        events.append(analyse_event(t, sub, floors, i0, i1, jackknife_limit, len(events) + 1, o))
    return {"floors": floors, "quiet_fraction": float(np.mean(quiet)) if quiet.size else 0.0,
            "onsets": onsets, "events": events, "summary": summarise(events, floors, t),
            "single_start": single}


def summarise(events, floors, t):
    """Run summary over the events: verdict, median rate, spread."""
    s = {"events": len(events), "verdicts": {}, "median_rate": None, "rate_spread": None,
         "rate_min": None, "rate_max": None, "rate_iqr": None, "median_omega": None,
         "median_peak_psi2": None, "median_settling_time": None, "verdict": None, "reason": ""}
    for e in events:
        s["verdicts"][e["verdict"]] = s["verdicts"].get(e["verdict"], 0) + 1
    if not events:
        f = floors.get("psi2", {})
        s["verdict"] = "quiet"
        s["reason"] = ("no perturbation in the %.1f s recording: psi2, psi1 and Y stay within "
                       "their noise floors (psi2 +-%.3g rad); push the trailer (or use "
                       "rig_emulated.launch perturb:=A) to measure a decay"
                       % (float(t[-1] - t[0]) if len(t) else 0.0, f.get("floor", 0.0)))
        return s
    rates = np.array([e["decay_rate"] for e in events if e["decay_rate"] is not None
                      and e["verdict"] in ("stable", "unstable", "marginal")])
    if rates.size:
        s["median_rate"] = float(np.median(rates))
        s["rate_min"], s["rate_max"] = float(rates.min()), float(rates.max())
        s["rate_spread"] = float(np.std(rates, ddof=1)) if rates.size > 1 else 0.0
        q1, q3 = np.percentile(rates, [25, 75])
        s["rate_iqr"] = float(q3 - q1)
    om = [e["omega"] for e in events if e["omega"] is not None and e["verdict"] == "stable"]
    if om:
        s["median_omega"] = float(np.median(om))
    s["median_peak_psi2"] = float(np.median([abs(e["peak_psi2"]) for e in events]))
    st = [e["settling_time"] for e in events if e["settling_time"] is not None]
    if st:
        s["median_settling_time"] = float(np.median(st))
    v = s["verdicts"]
    bad = v.get("unstable", 0) + v.get("jackknife", 0)
    good = v.get("stable", 0)
    if bad and not good:
        s["verdict"] = "unstable"
        s["reason"] = "%d of %d events unstable or jackknifed" % (bad, len(events))
    elif good and not bad:
        s["verdict"] = "stable"
        s["reason"] = "%d of %d events stable, median decay rate %s 1/s" % (
            good, len(events), "n/a" if s["median_rate"] is None else "%.4g" % s["median_rate"])
    elif good and bad:
        s["verdict"] = "inconclusive"
        s["reason"] = ("events disagree: %d stable, %d unstable or jackknifed: the gain point "
                       "is near the boundary or the pushes differ in size (see the event table)"
                       % (good, bad))
    elif v.get("marginal"):
        s["verdict"] = "marginal"
        s["reason"] = "%d events with a rate within +-0.001 1/s of zero" % v["marginal"]
    else:
        s["verdict"] = "inconclusive"
        s["reason"] = "; ".join(sorted(set(e["reason"] for e in events)))
    return s
