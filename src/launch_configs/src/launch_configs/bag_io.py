"""Reading the bag of a run (simulation or rig) and the parameters it was run with.

The bag is read with Debian's python3-rosbag. Messages are deserialised from the definitions
stored in the bag itself, so an analysis laptop needs rosbag but not this workspace's packages.
Every problem with a bag is a BagError whose message names the file and what is missing or
wrong (and how to repair it where that is possible).
"""
import math
import os

import numpy as np
import yaml

STATE_TYPE = "trailer_msgs/CarTrailerState"
COMMAND_TYPE = "trailer_msgs/SteeringCommand"
RUN_INFO_TYPE = "trailer_msgs/RunInfo"
VEHICLE_TYPE = "trailer_msgs/VehicleState"  # paper 003's single vehicle (vsc_delay)
VEHICLE_FIELDS = ("v", "r", "beta", "a_y", "delta", "u", "M_z")
STATE_FIELDS = ("X", "Y", "psi1", "psi2", "sigma1", "sigma2", "sigma3", "delta", "V")
VEHICLE_KEYS = ("m1", "m2", "J1", "J2", "e_f", "e_r", "b", "l_c", "l_2", "C_F", "C_R", "C_T")
GAIN_KEYS = ("P_Y", "P_psi1", "P_psi2")
MIN_STATES = 20


class BagError(Exception):
    """A bag that cannot be analysed; the message says why."""


def _topic_table(topics):
    return ", ".join("%s [%s, %d msgs]" % (name, info.msg_type, info.message_count)
                     for name, info in sorted(topics.items())) or "(none)"


def open_bag(path):
    import rosbag  # Debian python3-rosbag

    if not os.path.exists(path):
        raise BagError("%s: no such file" % path)
    if os.path.isdir(path):
        raise BagError("%s is a directory, not a bag (use --batch for a folder of bags)" % path)
    if path.endswith(".active"):
        raise BagError("%s is still being recorded or the recorder was killed; repair a copy with "
                       "`rosbag reindex` and rename it to .bag" % path)
    try:
        return rosbag.Bag(path, "r")
    except rosbag.ROSBagUnindexedException:
        raise BagError("%s is truncated or was not closed (unindexed); repair a copy with "
                       "`rosbag reindex %s`" % (path, path))
    except rosbag.ROSBagFormatException as e:
        raise BagError("%s is not a readable bag (format error: %s)" % (path, e))
    except rosbag.ROSBagException as e:
        raise BagError("%s is not a readable bag (%s)" % (path, e))
    except (OSError, ValueError, EOFError) as e:
        raise BagError("%s cannot be read (%s: %s)" % (path, type(e).__name__, e))
    except Exception as e:  # struct.error and other decoding failures of damaged files
        raise BagError("%s is damaged or truncated (%s: %s)" % (path, type(e).__name__, e))


def _pick_topic(path, topics, wanted_type, explicit, role, required):
    if explicit:
        if explicit not in topics:
            raise BagError("%s: %s topic %s is missing (topics in the bag: %s)"
                           % (path, role, explicit, _topic_table(topics)))
        if topics[explicit].msg_type != wanted_type:
            raise BagError("%s: %s topic %s has type %s, expected %s"
                           % (path, role, explicit, topics[explicit].msg_type, wanted_type))
        return explicit
    cands = sorted(n for n, i in topics.items() if i.msg_type == wanted_type)
    if len(cands) == 1:
        return cands[0]
    if len(cands) > 1:
        raise BagError("%s: several %s topics of type %s (%s); choose one with --%s-topic"
                       % (path, role, wanted_type, ", ".join(cands), role.replace(" ", "-")))
    if not required:
        return None
    same_name = [n for n in topics if n.rstrip("/").split("/")[-1] == role.split(" ")[0]]
    hint = ""
    if same_name:
        hint = "; %s has type %s, not %s" % (same_name[0], topics[same_name[0]].msg_type,
                                             wanted_type)
    raise BagError("%s: no %s topic of type %s%s (topics in the bag: %s)"
                   % (path, role, wanted_type, hint, _topic_table(topics)))




def _state_kind(topics, state_topic):
    """"vehicle" (paper 003's VehicleState) or "car_trailer" (CarTrailerState) states."""
    n_ct = sum(1 for i in topics.values() if i.msg_type == STATE_TYPE)
    n_v = sum(1 for i in topics.values() if i.msg_type == VEHICLE_TYPE)
    if (state_topic and state_topic in topics and
            topics[state_topic].msg_type == VEHICLE_TYPE) or (not state_topic and n_ct == 0
                                                               and n_v > 0):
        return "vehicle"
    return "car_trailer"


def _read_messages(path, bag, state_topic, run_info_topic):
    """The raw messages of the bag: a dict topics, kind, fields, st, ri (topics chosen), rows
    (stamp + fields per state), flags (jackknifed), bag_stamps, cmds, infos, zero_stamps."""
    try:
        topics = bag.get_type_and_topic_info().topics
    except Exception as e:
        raise BagError("%s: cannot read the topic index (%s)" % (path, e))
    kind = _state_kind(topics, state_topic)
    st = _pick_topic(path, topics, VEHICLE_TYPE if kind == "vehicle" else STATE_TYPE,
                     state_topic, "state", True)
    fields = VEHICLE_FIELDS if kind == "vehicle" else STATE_FIELDS
    ri = _pick_topic(path, topics, RUN_INFO_TYPE, run_info_topic, "run_info", False)
    cmd = _pick_topic(path, topics, COMMAND_TYPE, None, "steering_cmd", False) \
        if sum(1 for i in topics.values() if i.msg_type == COMMAND_TYPE) == 1 else None
    wanted = [x for x in (st, ri, cmd) if x]
    raw = {"topics": topics, "kind": kind, "fields": fields, "st": st, "ri": ri, "rows": [],
           "flags": [], "bag_stamps": [], "cmds": [], "infos": [], "zero_stamps": 0}
    n_read = 0
    try:
        for topic, msg, bt in bag.read_messages(topics=wanted):
            n_read += 1
            if topic == st:
                if msg.header.stamp.to_sec() <= 0:
                    raw["zero_stamps"] += 1
                raw["rows"].append([msg.header.stamp.to_sec()] + [getattr(msg, f) for f in fields])
                raw["flags"].append(bool(getattr(msg, "jackknifed", False)))
                raw["bag_stamps"].append(bt.to_sec())
            elif topic == cmd:
                raw["cmds"].append((msg.header.stamp.to_sec(), msg.steering_angle,
                                    msg.state_stamp.to_sec()))
            elif topic == ri:
                raw["infos"].append(msg)
    except BagError:
        raise
    except Exception as e:
        raise BagError("%s is truncated or damaged: reading stopped after %d messages (%s: %s)"
                       % (path, n_read, type(e).__name__, e))
    return raw


def _usable_states(path, raw, min_states, warnings):
    """(data, jackknifed) of the states: stamped, finite, sorted, without repeated stamps."""
    rows, st, zero_stamps = raw["rows"], raw["st"], raw["zero_stamps"]
    if len(rows) < min_states:
        raise BagError("%s: state topic %s has %d messages, at least %d are needed"
                       % (path, st, len(rows), min_states))
    data = np.array(rows, dtype=float)
    if zero_stamps == len(rows):
        # a recorder without stamps in the messages: the bag's receive times are what there is
        warnings.append("no state message has a header stamp; the bag's receive times are used")
        data[:, 0] = np.array(raw["bag_stamps"])
    elif zero_stamps > 1:
        warnings.append("%d state messages have a zero header stamp" % zero_stamps)
    jk = np.array(raw["flags"], dtype=bool)
    finite = np.all(np.isfinite(data), axis=1)
    if not np.all(finite):
        warnings.append("%d state messages with NaN/Inf were dropped" % int(np.sum(~finite)))
        data, jk = data[finite], jk[finite]
    order = np.argsort(data[:, 0], kind="stable")
    data, jk = data[order], jk[order]
    keep = np.concatenate([[True], np.diff(data[:, 0]) > 0])
    if not np.all(keep):
        warnings.append("%d state messages with a repeated stamp were dropped"
                        % int(np.sum(~keep)))
        data, jk = data[keep], jk[keep]
    if data.shape[0] < min_states:
        raise BagError("%s: only %d usable state messages on %s, at least %d are needed"
                       % (path, data.shape[0], st, min_states))
    warnings.extend(stamp_gaps(data[:, 0]))
    return data, jk


def _run_info(ri, infos, warnings):
    """The run_info dict of the last RunInfo message, or None (with a warning saying why)."""
    if ri is None:
        warnings.append("no run_info topic (%s): the run's parameters are unknown; pass "
                        "--params, --speed, --gains to get the theory" % RUN_INFO_TYPE)
        return None
    if not infos:
        warnings.append("run_info topic %s has no message" % ri)
        return None
    m = infos[-1]
    params = None
    try:
        params = yaml.safe_load(m.parameters_yaml) if m.parameters_yaml else None
        if params is not None and not isinstance(params, dict):
            warnings.append("run_info parameters_yaml is not a mapping; ignored")
            params = None
    except yaml.YAMLError as e:
        warnings.append("run_info parameters_yaml is not valid YAML (%s); ignored" % e)
    return {"scenario": m.scenario, "vehicle_file": m.vehicle_file,
            "git_revision": m.git_revision, "parameters": params or {}}


def read_run(path, state_topic=None, run_info_topic=None, min_states=MIN_STATES):
    """Reads a run. Returns a dict:
    path, state_topic, t (array [s]), one array per field of CarTrailerState, jackknifed (bool
    array), command (dict t, steering_angle, state_stamp or None), run_info (dict: scenario,
    vehicle_file, git_revision, parameters (dict) or None), warnings (list of str), topics.
    """
    bag = open_bag(path)
    warnings = []
    try:
        raw = _read_messages(path, bag, state_topic, run_info_topic)
    finally:
        bag.close()
    data, jk = _usable_states(path, raw, min_states, warnings)
    st = raw["st"]
    run = {"path": path, "state_topic": st, "topics": {n: (i.msg_type, i.message_count)
                                                       for n, i in raw["topics"].items()}}
    run["kind"] = raw["kind"]
    run["t"] = data[:, 0]
    for k, f in enumerate(raw["fields"]):
        run[f] = data[:, k + 1]
    run["jackknifed"] = jk
    run["command"] = None
    if raw["cmds"]:
        c = np.array(raw["cmds"], dtype=float)
        run["command"] = {"t": c[:, 0], "steering_angle": c[:, 1], "state_stamp": c[:, 2]}
    run["run_info"] = _run_info(raw["ri"], raw["infos"], warnings)
    run["warnings"] = warnings
    return run


def stamp_gaps(t):
    """A warning (list of 0 or 1 str) when the state stamps t [s] (sorted) have gaps: steps of
    1.9 or more times the median period, i.e. at least one state missing there."""
    dt = np.diff(t)
    if dt.size < 10:
        return []
    period = float(np.median(dt))
    gaps = dt >= 1.9 * period
    if period <= 0 or not np.any(gaps):
        return []
    missing = int(np.sum(np.round(dt[gaps] / period) - 1))
    worst = int(np.argmax(dt))
    return ["%d gaps in the state stamps, about %d states missing at the %.4g s period (the "
            "longest %.4g s after t = %.4g s): the recorder dropped messages or the publisher "
            "skipped; rosbag record drops when it falls behind, launch_configs' recorder "
            "(record.launch) keeps every message" % (int(np.sum(gaps)), missing, period,
                                                      float(dt[worst]), float(t[worst]))]


def _walk(d, prefix=""):
    """Yields (path, mapping) for every mapping in a nested dict."""
    if isinstance(d, dict):
        yield prefix, d
        for k, v in d.items():
            yield from _walk(v, prefix + "/" + str(k))


def _num(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def run_parameters(run):
    """The parameters of a run, from its run_info (what the nodes were started with):
    dict with vehicle (dict of VEHICLE_KEYS or None), V, P_Y, P_psi1, P_psi2, tau, T_f, T_s,
    jackknife_limit, scenario, vehicle_file, lane_change (dict width/start/duration or None),
    initial (dict), sources (where each value came from)."""
    out = {"vehicle": None, "V": None, "P_Y": None, "P_psi1": None, "P_psi2": None,
           "tau": 0.0, "T_f": 0.0, "T_s": 0.0, "jackknife_limit": 1.2, "scenario": "",
           "vehicle_file": "", "lane_change": None, "initial": {}, "sources": {},
           "sim_time": False}
    info = run.get("run_info")
    if not info:
        return out
    out["scenario"] = info.get("scenario", "")
    out["vehicle_file"] = info.get("vehicle_file", "")
    params = info.get("parameters") or {}
    out["sim_time"] = bool(params.get("/use_sim_time", False))
    for path, d in _walk(params):
        if all(k in d for k in VEHICLE_KEYS) and out["vehicle"] is None:
            veh = {k: _num(d[k]) for k in VEHICLE_KEYS}
            if all(v is not None for v in veh.values()):
                out["vehicle"] = veh
                out["sources"]["vehicle"] = path or "/"
                if _num(d.get("V")) is not None:
                    out["V"] = _num(d["V"])
                    out["sources"]["V"] = path + "/V"
                if _num(d.get("jackknife_limit")) is not None:
                    out["jackknife_limit"] = _num(d["jackknife_limit"])
                if isinstance(d.get("initial"), dict):
                    out["initial"] = {k: _num(v) for k, v in d["initial"].items()}
        if all(k in d for k in GAIN_KEYS) and out["P_Y"] is None:
            for k in GAIN_KEYS:
                out[k] = _num(d[k])
            out["sources"]["gains"] = path or "/"
            if out["V"] is None and _num(d.get("V")) is not None:
                out["V"] = _num(d["V"])  # the rig: no plant, the controller knows V
                out["sources"]["V"] = path + "/V"
            for key, names in (("tau", ("tau", "delay")), ("T_f", ("T_f", "filter")),
                               ("T_s", ("T_s", "sample"))):
                for n in names:
                    if _num(d.get(n)) is not None:
                        out[key] = _num(d[n])
                        break
        if "width" in d and out["lane_change"] is None and _num(d.get("width")) is not None \
                and d.get("type", "lane_change") == "lane_change":
            # the controller's reference/{type, Y0, width, start, duration | length}
            y0 = _num(d.get("Y0")) or 0.0
            lc = {"width": y0 + _num(d["width"]), "Y0": y0}
            for n in ("start", "start_time", "t_start"):
                if _num(d.get(n)) is not None:
                    lc["start"] = _num(d[n])
                    break
            for n in ("duration", "length"):
                if _num(d.get(n)) is not None:
                    lc[n] = _num(d[n])
            if "start" in lc:
                out["lane_change"] = lc
                out["sources"]["lane_change"] = path
    if out["V"] is None and run.get("V") is not None and len(run["V"]):
        v = float(np.median(run["V"]))
        if v != 0.0:
            out["V"] = v  # as the plant or the rig driver reported it in the state
            out["sources"]["V"] = "state messages (median)"
    lc = out["lane_change"]
    if lc and "duration" not in lc and lc.get("length") and out["V"]:
        lc["duration"] = lc["length"] / abs(out["V"])
    return out
