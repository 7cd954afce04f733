#!/usr/bin/python3
"""record_rig_bags: records the emulated-rig bags that test_rig_bags.py analyses, small.

  record_rig_bags.py [--out DIR] [--force] [--compression bz2|lz4] [--work DIR] [--keep]
                     [--timeout S] [--reuse WORK]

The emulated rig runs on the wall clock, so its bags are recorded once and committed
(test/data/rig_bags). Four runs of rig_emulated.launch (launch_configs.rig_recording: sensor
noise, 5 % packet loss both ways, armed at once, pushes by rig_perturb): two stable points
(3 pushes, 39 s each), an unstable point (3 pushes, 33 s) and a quiet bag (15 s), each with
its own master, at nice -10 when the OS allows it, all under the heavy-test lock
(/tmp/trailer_suite_heavy.lock), the machine otherwise left alone if you can.

Each bag is then made small: only the topics bag_report reads are kept (the state, run_info,
steering_cmd, rig_raw), compressed. bag_report of every small bag, and bag_report --batch of
the folder, must equal that of the full bags (paths aside); otherwise nothing is written.
DIR (default: test/data/rig_bags of this package) gets the four bags, manifest.json (what
test_rig_bags.py checks the bags against: sha256, and how they were made) and MANIFEST.md:
the git commit recorded from (and whether the tree was dirty), date, machine (nproc, load
average), the exact commands, rig_rt's loop statistics (missed ticks, jitter) from the launch
logs. Commit DIR afterwards.

Progress on stderr. Takes about 6 minutes (2 min of recording). Exit status 0 ok, 1 a recording
or the report check failed (the work folder with the full bags, launch logs and reports is
kept and named), 2 bad arguments. Needs the workspace's devel space sourced; run it with
/usr/bin/python3.
"""
import argparse
import datetime
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PKG = os.path.dirname(HERE)
try:
    import launch_configs  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(PKG, "src"))

from launch_configs import rig_recording  # noqa: E402

BAG_REPORT = os.path.join(HERE, "bag_report")
DEFAULT_OUT = os.path.join(PKG, "test", "data", "rig_bags")
PY = "/usr/bin/python3"


class Failure(Exception):
    """A recording or check that failed; the message says what and where."""


def say(msg):
    sys.stderr.write("record_rig_bags: %s\n" % msg)
    sys.stderr.flush()


def git_state():
    def git(*args):
        r = subprocess.run(["git", "-C", PKG] + list(args), capture_output=True, text=True)
        if r.returncode != 0:
            raise Failure("git %s failed in %s: %s" % (" ".join(args), PKG, r.stderr.strip()))
        return r.stdout

    changes = git("status", "--porcelain", "--untracked-files=no").splitlines()
    return {"commit": git("rev-parse", "HEAD").strip(), "dirty": bool(changes),
            "changes": changes, "root": git("rev-parse", "--show-toplevel").strip()}


def loadavg():
    return [round(x, 2) for x in os.getloadavg()]


def record_all(full, timeout):
    """The four recordings into folder full, under the heavy lock. Returns dict name -> info."""
    infos = {}
    say("waiting for the heavy-test lock %s" % rig_recording.HEAVY_LOCK)
    with rig_recording.heavy_lock():
        for k, (name, args) in enumerate(rig_recording.RECORDINGS):
            bag = os.path.join(full, name + ".bag")
            say("[%d/%d] recording %s (%s)" % (k + 1, len(rig_recording.RECORDINGS), name,
                                               " ".join(args)))
            before, t0 = loadavg(), time.time()
            try:
                rc = rig_recording.record(bag, args, timeout=timeout)
            except subprocess.TimeoutExpired:
                raise Failure("%s: roslaunch did not end within %g s (log %s.log)"
                              % (name, timeout, bag))
            if not os.path.isfile(bag):
                raise Failure("%s: no bag written (roslaunch exit %d; log %s.log)"
                              % (name, rc, bag))
            st = rig_recording.loop_stats(bag + ".log")
            say("  %.0f s, %s" % (time.time() - t0, rig_recording.describe_stats(st)))
            infos[name] = {"launch": " ".join(rig_recording.launch_command(bag, args)),
                           "roslaunch_exit": rc, "wall_s": round(time.time() - t0, 1),
                           "loadavg_before": before, "loadavg_after": loadavg(),
                           "loop_stats": st, "full_bytes": os.path.getsize(bag)}
    return infos


def run_report(args, out):
    r = subprocess.run([PY, BAG_REPORT] + args + ["--out", out, "--force", "--json"],
                       capture_output=True, text=True, timeout=900)
    if r.returncode != 0:
        raise Failure("bag_report %s failed (exit %d): %s"
                      % (" ".join(args), r.returncode, r.stderr[-2000:]))
    return r.stdout


def normalised(path, dirs):
    """A report file's text with the given folders replaced by their placeholders."""
    with open(path) as f:
        text = f.read()
    for d, tag in sorted(dirs.items(), key=lambda kv: -len(kv[0])):
        text = text.replace(d, tag)
    return text


def compare_reports(work, names):
    """bag_report of each full and small bag, and --batch of both folders: equal, paths aside."""
    full, small, reps = (os.path.join(work, d) for d in ("full", "small", "reports"))
    dirs = {full: "<bags>", small: "<bags>", os.path.join(reps, "full"): "<reports>",
            os.path.join(reps, "small"): "<reports>"}
    jobs = [(n, ["{bags}/%s.bag" % n, "--no-chart"], ("summary.json", "report.md"))
            for n in names]
    jobs.append(("batch", ["--batch", "{bags}"], ("points.csv", "batch.md")))
    for sub, args, files in jobs:
        for kind, bags in (("full", full), ("small", small)):
            say("bag_report %s (%s)" % (sub, kind))
            out = os.path.join(reps, kind, sub)
            stdout = run_report([a.format(bags=bags) for a in args], out)
            with open(os.path.join(out, "stdout.json"), "w") as f:
                f.write(stdout)
        for name in files + ("stdout.json",):
            a, b = (normalised(os.path.join(reps, k, sub, name), dirs) for k in ("full", "small"))
            if a != b:
                raise Failure("the report of the small bag%s differs from that of the full: "
                              "compare %s and %s" % ("s" if sub == "batch" else "",
                                                     os.path.join(reps, "full", sub, name),
                                                     os.path.join(reps, "small", sub, name)))


def make_small(work, infos, compression):
    full, small = os.path.join(work, "full"), os.path.join(work, "small")
    os.makedirs(small)
    topics = None
    for name, info in infos.items():
        kept = rig_recording.slim(os.path.join(full, name + ".bag"),
                                  os.path.join(small, name + ".bag"), compression)
        if topics is not None and kept != topics:
            raise Failure("%s keeps topics %s, the others %s" % (name, kept, topics))
        topics = kept
        info["bytes"] = os.path.getsize(os.path.join(small, name + ".bag"))
        say("%s: %d -> %d bytes (%s)" % (name, info["full_bytes"], info["bytes"],
                                         ", ".join(kept)))
    return topics


def message_counts(bag):
    import rosbag

    with rosbag.Bag(bag) as b:
        return {n: i.message_count for n, i in sorted(b.get_type_and_topic_info().topics.items())}


def manifest(rec, topics, small, compression):
    git, bags = rec["git"], {}
    for name, info in rec["infos"].items():
        path = os.path.join(small, name + ".bag")
        bags[name + ".bag"] = dict(info, sha256=rig_recording.sha256(path),
                                   messages=message_counts(path))
    return {
        "about": "emulated-rig bags of test_rig_bags.py, made by "
                 "src/launch_configs/scripts/record_rig_bags.py; the test checks each bag's "
                 "sha256 against this file",
        "command": rec["command"], "made_small_by": rec.get("made_small_by"),
        "git": {k: git[k] for k in ("commit", "dirty", "changes")},
        "date_utc": rec["date_utc"],
        "machine": rec["machine"], "compression": compression, "topics": topics,
        "report_check": "bag_report of every bag here (--no-chart), and bag_report --batch of "
                        "the folder, equal those of the full recordings, paths aside",
        "bags": bags, "total_bytes": sum(b["bytes"] for b in bags.values())}


def write_markdown(m, path):
    L = ["# Emulated-rig bags of test_rig_bags.py", "",
         "Recorded in real time by `src/launch_configs/scripts/record_rig_bags.py` (do not edit "
         "by hand: record again with that script and commit this folder). `manifest.json` holds "
         "the same and is what the test checks the bags against (sha256).", "",
         "| | |", "|---|---|",
         "| command | `%s` |" % m["command"],
         "| git commit | `%s` (%s) |" % (m["git"]["commit"], "tree dirty: %d uncommitted "
                                          "changes, listed at the end" % len(m["git"]["changes"])
                                          if m["git"]["dirty"] else "clean tree"),
         "| date (UTC) | %s (recording start) |" % m["date_utc"],
         "| machine | %s, nproc %d, load average %s before, %s after; recordings at niceness "
         "%d |" % (m["machine"]["uname"], m["machine"]["nproc"], m["machine"]["loadavg_before"],
                   m["machine"]["loadavg_after"], m["machine"]["niceness"]),
         "| topics kept | %s (%s compression) |" % (", ".join(m["topics"]), m["compression"]),
         "| report check | %s |" % m["report_check"],
         "| total size | %d bytes |" % m["total_bytes"], ""]
    for name, b in m["bags"].items():
        L += ["## %s" % name, "",
              "- sha256 `%s`, %d bytes (%d recorded)" % (b["sha256"], b["bytes"], b["full_bytes"]),
              "- `%s`" % b["launch"],
              "- roslaunch exit %d after %.1f s; load average %s before, %s after"
              % (b["roslaunch_exit"], b["wall_s"], b["loadavg_before"], b["loadavg_after"]),
              "- %s" % rig_recording.describe_stats(b["loop_stats"]),
              "- messages: %s" % ", ".join("%s %d" % kv for kv in b["messages"].items()), ""]
    if m["git"]["dirty"]:
        L += ["## Uncommitted changes at the recording (`git status --porcelain`)", ""]
        L += ["    %s" % c for c in m["git"]["changes"]] + [""]
    if m.get("made_small_by"):
        L += ["Made small and checked again from the kept recordings by `%s`." % m["made_small_by"],
              ""]
    with open(path, "w") as f:
        f.write("\n".join(L))


def parse(argv):
    ap = argparse.ArgumentParser(prog="record_rig_bags.py", description=__doc__.split("\n\n")[0],
                                 epilog=__doc__.split("\n\n", 2)[2],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", metavar="DIR", default=DEFAULT_OUT,
                    help="folder of the bags (default %(default)s)")
    ap.add_argument("--force", action="store_true", help="replace the bags already in --out")
    ap.add_argument("--compression", choices=("bz2", "lz4"), default="bz2",
                    help="rosbag chunk compression (default %(default)s)")
    ap.add_argument("--work", metavar="DIR", help="work folder: full bags, launch logs, "
                    "reports (default: a new temporary folder, removed on success unless --keep)")
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    ap.add_argument("--reuse", metavar="WORK", help="no recording: make small and check the "
                    "full recordings of an earlier run's kept work folder WORK again")
    ap.add_argument("--timeout", metavar="S", type=float, default=150.0,
                    help="seconds one recording may take (default %(default)s)")
    a = ap.parse_args(argv)
    if a.timeout <= 0:
        ap.error("--timeout must be > 0")
    existing = [f for f in ("manifest.json", "MANIFEST.md") + tuple(
        n + ".bag" for n, _ in rig_recording.RECORDINGS) if os.path.exists(os.path.join(a.out, f))]
    if existing and not a.force:
        ap.error("%s already holds %s; --force replaces them" % (a.out, ", ".join(existing)))
    if a.reuse and a.work:
        ap.error("--reuse WORK is the work folder; give no --work")
    if a.reuse and not os.path.isfile(os.path.join(a.reuse, "full", "recordings.json")):
        ap.error("--reuse %s: no full/recordings.json there (not a kept work folder)" % a.reuse)
    a.work = a.work or a.reuse
    if a.work and not a.reuse and os.path.exists(a.work) and os.listdir(a.work):
        ap.error("--work %s is not empty" % a.work)
    if not shutil.which("roslaunch"):
        ap.error("roslaunch not found: source the workspace's devel/setup.bash first")
    return a


def record_and_check(a, work):
    """Records (or takes the recordings of --reuse), makes small, checks the reports; returns
    the manifest. The recordings' facts go to work/full/recordings.json first."""
    facts = os.path.join(work, "full", "recordings.json")
    if a.reuse:
        say("reusing the recordings in %s" % os.path.dirname(facts))
        with open(facts) as f:
            rec = json.load(f)
        rec["made_small_by"] = " ".join([PY, os.path.relpath(os.path.abspath(sys.argv[0]),
                                                             rec["git"]["root"])] + sys.argv[1:])
    else:
        rec = {"git": git_state(), "date_utc": datetime.datetime.now(
            datetime.timezone.utc).isoformat(timespec="seconds")}
        if rec["git"]["dirty"]:
            say("warning: the tree has uncommitted changes (recorded in the manifest)")
        rec["machine"] = {"nproc": os.cpu_count(), "uname": " ".join(platform.uname()[:3]),
                          "niceness": rig_recording.recording_niceness(),
                          "loadavg_before": loadavg()}
        rec["infos"] = record_all(os.path.join(work, "full"), a.timeout)
        rec["machine"]["loadavg_after"] = loadavg()
        rec["command"] = " ".join([PY, os.path.relpath(os.path.abspath(sys.argv[0]),
                                                       rec["git"]["root"])] + sys.argv[1:])
        with open(facts, "w") as f:
            json.dump(rec, f, indent=1)
    for d in ("small", "reports"):
        shutil.rmtree(os.path.join(work, d), ignore_errors=True)
    topics = make_small(work, rec["infos"], a.compression)
    compare_reports(work, list(rec["infos"]))
    return manifest(rec, topics, os.path.join(work, "small"), a.compression)


def main(argv):
    a = parse(argv)
    work = os.path.abspath(a.work or tempfile.mkdtemp(prefix="record_rig_bags_"))
    os.makedirs(os.path.join(work, "full"), exist_ok=True)
    try:
        m = record_and_check(a, work)
    except Exception as e:  # a Failure names what failed; anything else also keeps the folder
        what = str(e) if isinstance(e, Failure) else "%s: %s" % (type(e).__name__, e)
        say("error: %s\nrecord_rig_bags: the work folder is kept: %s" % (what, work))
        return 1
    os.makedirs(a.out, exist_ok=True)
    for name in m["bags"]:
        shutil.copyfile(os.path.join(work, "small", name), os.path.join(a.out, name))
    with open(os.path.join(a.out, "manifest.json"), "w") as f:
        json.dump(m, f, indent=1, sort_keys=True)
        f.write("\n")
    write_markdown(m, os.path.join(a.out, "MANIFEST.md"))
    say("wrote %d bags (%d bytes in all), manifest.json and MANIFEST.md to %s"
        % (len(m["bags"]), m["total_bytes"], a.out))
    if a.keep or a.work:
        say("work folder kept: %s" % work)
    else:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
