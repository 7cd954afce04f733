"""Emulated-rig recordings in real time, shared by scripts/record_rig_bags.py (the committed
bags of test/test_rig_bags.py, test/data/rig_bags) and test/test_rig_live.py:

- the launch arguments of the recordings (rig_emulated.launch: sensor noise and quantisation,
  5 % packet loss both ways, armed at once, pushes by rig_perturb);
- record(): one recording with its own master on an OS-chosen port (sweep.start_master), its
  own ROS_HOME, at a raised CPU priority (nice -10) when the OS allows it, the launch log (with
  rig_rt's loop statistics) next to the bag; heavy_lock(): the machine-wide lock of the heavy
  tests, under which real-time recordings take turns;
- loop_stats(): rig_rt's loop statistics (jitter, missed ticks) from a launch log;
- slim(): a copy of a bag with only the topics bag_report reads, compressed.
"""
import contextlib
import fcntl
import hashlib
import os
import re
import shutil
import subprocess
import tempfile

from . import sweep
from .bag_io import COMMAND_TYPE, RUN_INFO_TYPE, STATE_TYPE

# The machine-wide lock of the heavy tests (rig_rt's load test, the Slurm test, the long
# fuzzers, the rig_driver rostests that time the rig link): the emulated rig runs on the wall
# clock, and two recordings at once starve each other's emulated rigs, so they take turns.
HEAVY_LOCK = "/tmp/trailer_suite_heavy.lock"
COMMON = ["loss:=0.05", "arm:=true"]
# psi2 pushed by +-0.03 rad every 12 s from 3 s on, 3 pushes, the run ending after 39 s
PUSHES = ["perturb:=0.03", "perturb_every:=12", "perturb_first:=3", "perturb_count:=3",
          "duration:=39"]
UNSTABLE_PUSHES = ["perturb:=0.03", "perturb_every:=10", "perturb_first:=3",
                   "perturb_count:=3", "duration:=33"]
STABLE_GAINS = (["P_Y:=-12", "P_psi1:=11.5"], ["P_Y:=-14", "P_psi1:=11.5"])
UNSTABLE_GAINS = ["P_Y:=-10", "P_psi1:=12.5"]
# the committed bags: (name, launch arguments besides COMMON), in the order they are recorded
RECORDINGS = (("stable_0", PUSHES + STABLE_GAINS[0]), ("stable_1", PUSHES + STABLE_GAINS[1]),
              ("unstable", UNSTABLE_PUSHES + UNSTABLE_GAINS), ("quiet", ["duration:=15"]))
# What bag_report reads: the state, run_info and the steering command (bag_io.read_run), the
# command's stamps and RigRaw.latency (rig_ident.read_link; the rig link diagnostics only when
# rig_raw was not recorded).
REPORT_TYPES = (STATE_TYPE, COMMAND_TYPE, RUN_INFO_TYPE, "trailer_msgs/RigRaw")
NICE = -10

_STATS = re.compile(
    r"rig_rt: (?P<what>at exit(?: \(signal\))?|last period): loop jitter p50 (?P<p50>\d+) us, "
    r"p99 (?P<p99>\d+) us, max (?P<max>\d+) us \(n (?P<n>\d+)\); overruns (?P<overruns>\d+) of "
    r"(?P<ticks>\d+) ticks")


def raise_priority():
    """In the recording's processes (before exec): a higher CPU priority when the OS allows it
    (root, or CAP_SYS_NICE), as a rig PC gives its rig loop. The emulated rig is timed on the
    wall clock, so another test run's load on the same cores would otherwise change the loop's
    delay from push to push; without the privilege the priority stays as it is."""
    try:
        os.nice(NICE)
    except OSError:
        pass


def recording_niceness():
    """The niceness the recordings run at (raise_priority in a child: -10 when allowed)."""
    r = subprocess.run(["nice"], capture_output=True, text=True, preexec_fn=raise_priority)
    return int(r.stdout.strip())


@contextlib.contextmanager
def heavy_lock():
    """Holds the heavy tests' lock (waits for it)."""
    with open(HEAVY_LOCK, "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file is closed
        yield


def launch_command(bag, args):
    return ["roslaunch", "--no-summary", "launch_configs", "rig_emulated.launch",
            "record:=true", "bag:=" + bag] + COMMON + list(args)


def record(bag, args, timeout=150):
    """One emulated-rig run recorded to bag (launch log: bag + ".log"); own master and ROS_HOME.
    Returns roslaunch's exit status; subprocess.TimeoutExpired after timeout [s]."""
    master = sweep.start_master()
    home = tempfile.mkdtemp(prefix="rig_bag_")
    try:
        env = dict(os.environ, ROS_MASTER_URI=master.uri, ROS_HOME=home,
                   ROS_LOG_DIR=os.path.join(home, "log"))
        env.pop("DISPLAY", None)
        with open(bag + ".log", "w") as log:
            r = subprocess.run(launch_command(bag, args), env=env, stdout=log,
                               stderr=subprocess.STDOUT, timeout=timeout,
                               preexec_fn=raise_priority)
    finally:
        master.stop()
        shutil.rmtree(home, ignore_errors=True)
    return r.returncode


def loop_stats(log_path):
    """rig_rt's loop statistics in a launch log: the line at exit, else the last periodic one
    (its jitter covers that period only; the tick counts are always since the start). dict
    what, jitter_p50_us, jitter_p99_us, jitter_max_us, jitter_n, overruns (missed ticks),
    ticks, missed_share (overruns / ticks), line; None when the log has no such line."""
    try:
        with open(log_path, errors="replace") as f:
            found = [m for m in (_STATS.search(line) for line in f) if m]
    except OSError:
        return None
    if not found:
        return None
    at_exit = [m for m in found if m.group("what").startswith("at exit")]
    m = (at_exit or found)[-1]
    ticks, overruns = int(m.group("ticks")), int(m.group("overruns"))
    return {"what": m.group("what"), "jitter_p50_us": int(m.group("p50")),
            "jitter_p99_us": int(m.group("p99")), "jitter_max_us": int(m.group("max")),
            "jitter_n": int(m.group("n")), "overruns": overruns, "ticks": ticks,
            "missed_share": overruns / ticks if ticks else None,
            "line": m.string[m.start():].strip()}


def describe_stats(st):
    """One line for a failure message or a manifest."""
    if not st:
        return "rig_rt loop statistics: none in the launch log"
    share = "" if st["missed_share"] is None else " (%.2f %%)" % (100.0 * st["missed_share"])
    return ("rig_rt loop (%s): missed ticks (overruns) %d of %d%s, loop jitter p50 %d us, p99 "
            "%d us, max %d us" % (st["what"], st["overruns"], st["ticks"], share,
                                  st["jitter_p50_us"], st["jitter_p99_us"], st["jitter_max_us"]))


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def slim(src, dst, compression="bz2", types=REPORT_TYPES):
    """Copies the messages of the topics of the given types from bag src to bag dst (compressed:
    bz2, lz4 or none), raw and with their connection headers (latching, caller ids) and receive
    times. Returns the sorted list of the topics kept."""
    import rosbag

    with rosbag.Bag(src) as bag_in:
        topics = sorted(n for n, i in bag_in.get_type_and_topic_info().topics.items()
                        if i.msg_type in types)
        with rosbag.Bag(dst, "w", compression=compression) as bag_out:
            for topic, msg, t, header in bag_in.read_messages(
                    topics=topics, raw=True, return_connection_header=True):
                bag_out.write(topic, msg, t, raw=True, connection_header=header)
    return topics
