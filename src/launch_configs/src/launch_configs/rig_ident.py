"""The rig's own loop: latency measured from the bag, and an effective feedback delay and actuator
lag identified from the measured free responses by fitting the linear theory to them.

Latency (read_link): state stamp -> command (SteeringCommand.header.stamp - state_stamp: the
PC's share), and the driver's command round trip (RigRaw.latency per measurement packet, or the
"round trip median [ms]" of the driver's rig-link diagnostics when rig_raw was not recorded).

Delay and lag (identify): the echoed servo pulse is the setpoint, not the servo's position, so
the actuator's lag cannot be read off command against delta. Instead, the linear closed loop
with a feedback delay tau and a first-order actuator lag T_a (trailer_stability roots --delay
--lag, the same engine as the stability charts) is fitted to the poles of the measured free
responses (the mode fit of each event, events.analyse_event): for every (tau, T_a) of a grid
the theory's roots are computed once per gain point, each event's dominant pole is matched with
its nearest theoretical root, and the cost is the sum of the squared relative errors of the
decay (the real part; the frequency only picks the root). The minimum over the grid is refined
by a parabola through its neighbours. Every event also gets its own (tau, T_a), and the uncertainty is the standard
error of those across events (the spread of the rig's responses, not of the optimiser).
"""
import math
import os
import shlex
import sys

import numpy as np

from . import theory

TAU_GRID = np.round(np.arange(0.0, 0.0801, 0.008), 6)  # [s]
LAG_GRID = np.round(np.arange(0.0, 0.1001, 0.01), 6)  # [s]
MIN_SHARE = 0.05  # measured poles carrying less of the response are not fitted [-]


def _stats(x):
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return None
    return {"median": float(np.median(x)), "mean": float(np.mean(x)),
            "p99": float(np.percentile(x, 99)), "max": float(np.max(x)), "n": int(x.size)}


def read_link(path):
    """Latency figures of a rig bag [s]: dict controller (stats of header.stamp - state_stamp),
    round_trip (stats of RigRaw.latency, or the diagnostics' median), source, state_age (stats
    of the bag's receive time - the state stamp). Missing topics give None entries."""
    from .bag_io import open_bag

    out = {"controller": None, "round_trip": None, "round_trip_source": None,
           "state_age": None}
    bag = open_bag(path)
    ctrl, rtt, diag, age = [], [], [], []
    try:
        topics = bag.get_type_and_topic_info().topics
        want = {n: i.msg_type for n, i in topics.items() if i.msg_type in (
            "trailer_msgs/SteeringCommand", "trailer_msgs/RigRaw",
            "diagnostic_msgs/DiagnosticArray", "trailer_msgs/CarTrailerState")}
        state_topics = [n for n, ty in want.items() if ty == "trailer_msgs/CarTrailerState"]
        state_topic = "/state" if "/state" in state_topics else (
            state_topics[0] if len(state_topics) == 1 else None)
        for topic, msg, bt in bag.read_messages(topics=list(want)):
            ty = want[topic]
            if ty == "trailer_msgs/SteeringCommand":
                d = msg.header.stamp.to_sec() - msg.state_stamp.to_sec()
                if msg.state_stamp.to_sec() > 0 and 0 <= d < 10:
                    ctrl.append(d)
            elif ty == "trailer_msgs/RigRaw":
                if msg.latency >= 0 and math.isfinite(msg.latency):
                    rtt.append(msg.latency)
            elif ty == "diagnostic_msgs/DiagnosticArray":
                for st in msg.status:
                    if "rig link" not in st.name:
                        continue
                    for kv in st.values:
                        if kv.key == "round trip median [ms]":
                            try:
                                v = float(kv.value) * 1e-3
                            except ValueError:
                                continue
                            if math.isfinite(v) and v >= 0:
                                diag.append(v)
            elif topic == state_topic and msg.header.stamp.to_sec() > 0:
                age.append(bt.to_sec() - msg.header.stamp.to_sec())
    except Exception:  # a damaged bag: what was read is reported, read_run names the damage
        pass
    finally:
        bag.close()
    out["controller"] = _stats(ctrl)
    if rtt:
        out["round_trip"], out["round_trip_source"] = _stats(rtt), "rig_raw latency"
    elif diag:
        out["round_trip"], out["round_trip_source"] = _stats(diag), "rig link diagnostics"
    out["state_age"] = _stats(age)
    return out


def default_tool(tool=None):
    """The trailer_stability command: tool, $TRAILER_STABILITY, the executable in the catkin
    workspaces (no rosrun per call: the grid makes hundreds of calls), else rosrun."""
    if tool or os.environ.get("TRAILER_STABILITY"):
        return tool or os.environ["TRAILER_STABILITY"]
    try:
        from catkin.find_in_workspaces import find_in_workspaces

        found = find_in_workspaces(project="trailer_control", path="trailer_stability",
                                   first_match_only=True)
        if found and os.access(found[0], os.X_OK):
            return shlex.quote(found[0])
    except Exception:
        pass
    return None


def measured_poles(ev):
    """The pole of an event's free response that is fitted: its dominant (rightmost) pole, as a
    list of one complex (upper half-plane for a pair), from its mode fit (free_response), else
    from its matrix-pencil fit. (The other, faster poles are measured much less well: fitting
    them pulls the decay off.)"""
    mf = ev.get("mode_fit") or {}
    if mf.get("poles") and mf.get("residual") is not None and mf["residual"] < 0.3:
        p = [complex(re, im) for re, im in mf["poles"] if -15.0 < re < 5.0]
        return [max(p, key=lambda z: z.real)] if p else []
    m = ev.get("modal") or {}
    if not m.get("poles") or m.get("residual") is None or m["residual"] > 0.05:
        return []
    out = []
    for re, im, share in m["poles"]:
        if share < MIN_SHARE or im < 0 or not (-15.0 < re < 5.0) or im > 30.0:
            continue
        out.append(complex(re, im))
    return [max(out, key=lambda z: z.real)] if out else []


def _cost(meas, th_roots):
    """Relative error of the measured dominant decay against the theory's dominant root
    (its spectral abscissa: what the theory calls the decay rate). The frequency is not fitted:
    the emulated and the real rig oscillate a little slower than any delay and lag explain."""
    if not meas:
        return float("nan")
    th = max(r[0] for r in th_roots)
    c = 0.0
    for s in meas:
        e = (th - s.real) / max(abs(s.real), 1e-3)
        # robust (Cauchy) loss at the 5 % scale: one disturbed event does not pull the fit
        c += math.log1p((e / 0.05) ** 2)
    return c


class TheoryGrid(object):
    """Rightmost roots of one gain point over the (tau, T_a) grid (one tool call per node)."""

    def __init__(self, params_file, V, gains, T_f=0.0, T_s=0.0, tool=None, progress=True,
                 taus=TAU_GRID, lags=LAG_GRID):
        self.taus, self.lags = np.asarray(taus), np.asarray(lags)
        self.roots = {}
        self.args = (params_file, V, gains, T_f, T_s)
        self.tool = default_tool(tool)
        n = len(taus) * len(lags)
        k = 0
        for a, tau in enumerate(taus):
            for b, lag in enumerate(lags):
                r = theory.roots(params_file, V, gains, tau, T_f, T_s, count=6, tool=self.tool,
                                 T_a=lag)
                self.roots[(a, b)] = r["roots"]
                k += 1
            if progress:
                sys.stderr.write("identify: theory grid %d/%d (P_Y %g, P_psi1 %g)\n"
                                 % (k, n, gains[0], gains[1]))

    def cost(self, meas):
        C = np.full((len(self.taus), len(self.lags)), np.nan)
        for (a, b), r in self.roots.items():
            C[a, b] = _cost(meas, r)
        return C


def _argmin_refined(C, taus, lags):
    """Grid minimum refined by a parabola along each axis through its neighbours."""
    a, b = np.unravel_index(int(np.nanargmin(C)), C.shape)

    def refine(vals, grid, i):
        if 0 < i < len(grid) - 1 and np.all(np.isfinite(vals)):
            c0, c1, c2 = vals
            den = c0 - 2 * c1 + c2
            if den > 0:
                h = grid[1] - grid[0]
                return float(grid[i] + 0.5 * h * (c0 - c2) / den)
        return float(grid[i])

    tau = refine(C[a - 1:a + 2, b] if 0 < a < C.shape[0] - 1 else [np.nan] * 3, taus, a)
    lag = refine(C[a, b - 1:b + 2] if 0 < b < C.shape[1] - 1 else [np.nan] * 3, lags, b)
    at_edge = a in (0, C.shape[0] - 1) or b in (0, C.shape[1] - 1)
    return tau, lag, float(C[a, b]), at_edge


def _simplex(f, x0, step, iters=40):
    """Nelder-Mead minimum of f over 2 variables from x0 (initial simplex x0 + step)."""
    pts = [np.array(x0, dtype=float)]
    for k in range(len(x0)):
        q = np.array(x0, dtype=float)
        q[k] += step[k]
        pts.append(q)
    vals = [f(p) for p in pts]
    for _ in range(iters):
        order = np.argsort(vals)
        pts = [pts[i] for i in order]
        vals = [vals[i] for i in order]
        c = np.mean(pts[:-1], axis=0)
        xr = c + (c - pts[-1])
        fr = f(xr)
        if fr < vals[0]:
            xe = c + 2 * (c - pts[-1])
            fe = f(xe)
            pts[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < vals[-2]:
            pts[-1], vals[-1] = xr, fr
        else:
            xc = c + 0.5 * (pts[-1] - c)
            fc = f(xc)
            if fc < vals[-1]:
                pts[-1], vals[-1] = xc, fc
            else:
                pts = [pts[0] + 0.5 * (p - pts[0]) for p in pts]
                vals = [vals[0]] + [f(p) for p in pts[1:]]
        if max(np.max(np.abs(p - pts[0])) for p in pts) < 2e-4:
            break
    k = int(np.argmin(vals))
    return pts[k], vals[k]


def identify(points, tool=None, progress=True):
    """points: list of dicts {params_file, V, gains (P_Y, P_psi1, P_psi2), T_f, T_s, events
    (analyse_event dicts)}. Only stable events with a pencil fit enter. Returns dict tau, lag,
    tau_std_error, lag_std_error, sum (tau + lag) and its error, per_event [(bag?, number, tau,
    lag)], events_used, cost, at_grid_edge, grids (for reuse), message."""
    out = {"tau": None, "lag": None, "tau_error": None, "lag_error": None, "total": None,
           "total_error": None, "per_event": [], "events_used": 0, "cost": None,
           "at_grid_edge": False, "message": "", "method":
           "trailer_stability roots --delay --lag fitted to the poles of the events' mode fits"}
    grids, total = [], None
    for p in points:
        evs = [e for e in p["events"] if e["verdict"] == "stable" and measured_poles(e)]
        if not evs:
            continue
        g = TheoryGrid(p["params_file"], p["V"], p["gains"], p.get("T_f", 0.0),
                       p.get("T_s", 0.0), tool=tool, progress=progress)
        grids.append(g)
        for e in evs:  # every event counts alike (relative decay errors)
            C = g.cost(measured_poles(e))
            total = C if total is None else total + C
            tau, lag, c, edge = _argmin_refined(C, g.taus, g.lags)
            out["per_event"].append({"bag": p.get("bag", ""), "event": e["number"],
                                     "tau": tau, "lag": lag, "cost": c, "at_grid_edge": edge})
    if total is None:
        out["message"] = ("no stable event with a clean pole fit: the delay and lag cannot be "
                          "identified (record stable gain points with pushes)")
        return out
    tau, lag, c, edge = _argmin_refined(total, grids[0].taus, grids[0].lags)
    # polish off the grid: delay and lag act almost alike, the minimum is a valley between the
    # grid nodes; a small simplex search with the engine itself (one call per gain point)
    meas = [[measured_poles(e) for e in p["events"] if e["verdict"] == "stable" and
             measured_poles(e)] for p in points]
    meas = [m for m in meas if m]

    def f(x):
        if x[0] < 0 or x[1] < 0:
            return 1e9
        tot = 0.0
        for g, ms in zip(grids, meas):
            pf, V, gains, T_f, T_s = g.args
            r = theory.roots(pf, V, gains, x[0], T_f, T_s, count=6, tool=g.tool, T_a=x[1])
            tot += sum(_cost(m, r["roots"]) for m in ms)
        return tot

    x, fx = _simplex(f, [max(tau, 0.0), max(lag, 0.0)], [0.004, 0.005])
    if fx < c:
        tau, lag, c = float(x[0]), float(x[1]), float(fx)
        edge = tau <= 1e-4 or lag <= 1e-4
    n = len(out["per_event"])
    out.update(tau=tau, lag=lag, cost=c, at_grid_edge=edge, events_used=n, grids=grids)
    if n >= 2:
        ta = np.array([e["tau"] for e in out["per_event"]])
        la = np.array([e["lag"] for e in out["per_event"]])
        out["tau_error"] = float(np.std(ta, ddof=1) / math.sqrt(n))
        out["lag_error"] = float(np.std(la, ddof=1) / math.sqrt(n))
        out["total"] = tau + lag
        out["total_error"] = float(np.std(ta + la, ddof=1) / math.sqrt(n))
    else:
        out["total"] = tau + lag
        out["message"] = "one event only: no uncertainty (record at least 3 pushes)"
    if edge:
        out["message"] = (out["message"] + "; " if out["message"] else "") + (
            "the best fit lies on the edge of the grid (tau <= %g s, T_a <= %g s)"
            % (grids[0].taus[-1], grids[0].lags[-1]))
    return out
