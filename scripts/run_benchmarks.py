#!/usr/bin/python3
"""Runs every benchmark of the workspace, prints one table of figures with their targets and
writes the same table to doc/benchmarks.md, the one home of the suite's measured figures.

Google Benchmark programs (devel/lib/<pkg>/bench_*, not *.sh) are run with JSON output; shell
and Python benchmarks (bench_*.sh, bench_*.py) print lines `name  text`. Targets come from
scripts/benchmark_targets.tsv (benchmark name prefix <TAB> target text). Each row carries the
date (UTC) and the 1-minute load average at the start of its program, and the machine (nproc,
CPU model), so that a figure says what it was measured under.

One figure is measured here: closed_loop_step_instructions, the instructions of one closed-loop
step of trailer_batch (plant, controller, delay buffer, run metrics; tau = 0.1 s, T_f = 0.05 s),
counted by valgrind's callgrind as the difference of two runs of different duration, so start-up
cancels. Unlike times it does not depend on the load: it is the figure to compare across commits.

Usage: run_benchmarks.py [RAW_DIR] [--doc FILE] [--no-doc]
"""
import argparse
import datetime
import glob
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
WS = os.path.dirname(HERE)
# Google Benchmark JSON keys that are not figures.
NOT_FIGURES = ("name", "run_name", "run_type", "repetitions", "repetition_index", "threads",
               "iterations", "real_time", "cpu_time", "time_unit", "family_index",
               "per_family_instance_index", "aggregate_name", "aggregate_unit", "label",
               "error_occurred", "error_message")


def load_targets(path):
    targets = []
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if not line or line.startswith("#"):
                continue
            name, target = line.split("\t", 1)
            targets.append((name, target))
    return targets


def target_for(name, targets):
    best = ""
    for prefix, text in targets:
        if name.startswith(prefix) and len(prefix) > len(best):
            best = prefix
    return dict(targets).get(best, "-")


def fmt_time(ns):
    if ns >= 1e9:
        return "%.3f s" % (ns / 1e9)
    if ns >= 1e6:
        return "%.3f ms" % (ns / 1e6)
    if ns >= 1e3:
        return "%.2f us" % (ns / 1e3)
    return "%.1f ns" % ns


def machine():
    """nproc and the CPU model, e.g. `nproc 2, Intel(R) Xeon(R) CPU @ 2.20GHz`."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "nproc %d, %s" % (os.cpu_count() or 0, re.sub(r"\s+", " ", model))


def now():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M")


def load():
    return "%.1f" % os.getloadavg()[0]


def script_rows(pkg, prog, out_dir, targets):
    """Rows of a bench_*.sh / bench_*.py program (lines `name  text`)."""
    base = os.path.basename(prog)
    r = subprocess.run(["bash", prog] if base.endswith(".sh") else ["/usr/bin/python3", prog],
                       capture_output=True, text=True)
    with open(os.path.join(out_dir, base + ".txt"), "w") as f:
        f.write(r.stdout + r.stderr)
    rows = []
    for line in r.stdout.splitlines():
        parts = line.split(None, 1)
        if len(parts) == 2:
            rows.append((pkg, parts[0], parts[1], target_for(parts[0], targets)))
    if r.returncode != 0:
        rows.append((pkg, base, "FAILED (exit %d), see %s" % (r.returncode, out_dir), "-"))
    return rows


def gbench_figure(b):
    """The value text of one Google Benchmark result: time, then its counters and label."""
    unit = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
    extra = ["%s=%.4g" % (k, v) for k, v in b.items()
             if k not in NOT_FIGURES and isinstance(v, (int, float))]
    if b.get("label"):
        extra.append(b["label"])
    return fmt_time(b["real_time"] * unit) + ("  " + " ".join(extra) if extra else "")


def gbench_rows(pkg, prog, out_dir, targets):
    """Rows of a Google Benchmark program (its JSON output; aggregates: the median only)."""
    base = os.path.basename(prog)
    jpath = os.path.join(out_dir, base + ".json")
    r = subprocess.run([prog, "--benchmark_out=" + jpath, "--benchmark_out_format=json"],
                       capture_output=True, text=True)
    with open(os.path.join(out_dir, base + ".txt"), "w") as f:
        f.write(r.stdout + r.stderr)
    if r.returncode != 0 or not os.path.exists(jpath):
        return [(pkg, base, "FAILED (exit %d)" % r.returncode, "-")]
    with open(jpath) as f:
        data = json.load(f)
    return [(pkg, b["name"], gbench_figure(b), target_for(b["name"], targets))
            for b in data.get("benchmarks", [])
            if not (b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median")]


def callgrind_instructions(argv):
    """Instructions valgrind's callgrind counts for one run of argv (Ir of the whole process)."""
    r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null"] + argv,
                       capture_output=True, text=True)
    m = re.search(r"Collected\s*:\s*(\d+)", r.stderr)
    if r.returncode != 0 or not m:
        raise RuntimeError("callgrind on %s: exit %d: %s" % (argv[0], r.returncode,
                                                             r.stderr[-500:]))
    return int(m.group(1)), r.stdout


def step_instructions_row(devel, targets):
    """closed_loop_step_instructions: (Ir(40 s) - Ir(20 s)) / (steps(40 s) - steps(20 s)) of a
    2-point trailer_batch sweep without early stop, one thread."""
    name = "closed_loop_step_instructions"
    tool = os.path.join(devel, "lib", "trailer_control", "trailer_batch")
    params = os.path.join(WS, "src", "trailer_dynamics", "config", "car_trailer_full.yaml")
    if not shutil.which("valgrind"):
        return ("trailer_control", name, "skipped: valgrind not installed", "-")
    if not (os.path.exists(tool) and os.path.exists(params)):
        return ("trailer_control", name, "skipped: %s or %s missing" % (tool, params), "-")
    d = tempfile.mkdtemp(prefix="bench_instr_")
    counts = []
    try:
        for duration in ("20", "40"):
            ir, out = callgrind_instructions([
                tool, "sweep", "--params", params, "--speed", "-1", "--gains", "-0.6566,6.182,10",
                "--vary", "PY=-0.7:-0.6:2", "--delay", "0.1", "--filter", "0.05", "--psi2-0",
                "0.05", "--duration", duration, "--dt", "0.001", "--threads", "1",
                "--no-early-stop", "--out", os.path.join(d, "s.csv"), "--json"])
            counts.append((ir, json.loads(out.strip().splitlines()[-1])["steps"]))
    except (RuntimeError, ValueError, KeyError, IndexError) as e:
        return ("trailer_control", name, "FAILED: %s" % str(e)[:200], "-")
    finally:
        shutil.rmtree(d, ignore_errors=True)
    (ir0, s0), (ir1, s1) = counts
    return ("trailer_control", name, "%.0f instructions per step (callgrind, %d steps)" %
            ((ir1 - ir0) / float(s1 - s0), s1 - s0), target_for(name, targets))


def run_all(devel, out_dir, targets):
    """[(package, benchmark, value, target, date, load)] of every benchmark program."""
    rows = []
    for prog in sorted(glob.glob(os.path.join(devel, "lib", "*", "bench_*"))):
        pkg = os.path.basename(os.path.dirname(prog))
        base = os.path.basename(prog)
        print("run_benchmarks: %s/%s" % (pkg, base), file=sys.stderr)
        date, at = now(), load()
        if base.endswith((".sh", ".py")):
            found = script_rows(pkg, prog, out_dir, targets)
        else:
            found = gbench_rows(pkg, prog, out_dir, targets)
        rows += [r + (date, at) for r in found]
    print("run_benchmarks: closed_loop_step_instructions (callgrind)", file=sys.stderr)
    date, at = now(), load()
    rows.append(step_instructions_row(devel, targets) + (date, at))
    return rows


def md_cell(text):
    return text.replace("|", "\\|")


def write_doc(path, rows, mach):
    lines = [
        "# Benchmarks",
        "",
        "Written by `bash scripts/run_benchmarks.sh` (scripts/run_benchmarks.py); do not edit by",
        "hand: run it again and commit this file. This is the one home of the suite's measured",
        "speed figures; the READMEs and package docs link here. Targets come from",
        "[scripts/benchmark_targets.tsv](../scripts/benchmark_targets.tsv); what each benchmark",
        "measures is said in its source (`src/<package>/benchmark/`) and in the package's docs.",
        "`date` (UTC) and `load` (1-minute load average) are taken when the benchmark program",
        "started: wall times grow with the load, CPU times less so, and the instruction count",
        "not at all (it is the figure to compare across commits).",
        "",
        "| package | figure | value | target | date | machine | load |",
        "|---|---|---|---|---|---|---|",
    ]
    for pkg, name, value, target, date, at in rows:
        lines.append("| %s | `%s` | %s | %s | %s | %s | %s |" % (
            pkg, name, md_cell(value), md_cell(target), date, md_cell(mach), at))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def print_table(rows):
    head = ("package", "benchmark", "figure", "target", "date", "load")
    w = [max(len(r[i]) for r in rows + [head]) for i in range(len(head))]
    print("  ".join(h.ljust(w[i]) for i, h in enumerate(head)))
    print("  ".join("-" * w[i] for i in range(len(head))))
    for r in rows:
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("raw_dir", nargs="?", default="out/benchmarks", help="raw outputs")
    ap.add_argument("--doc", default=os.path.join(WS, "doc", "benchmarks.md"),
                    help="the Markdown table to write (default: doc/benchmarks.md)")
    ap.add_argument("--no-doc", action="store_true", help="print the table only")
    a = ap.parse_args(argv)
    devel = os.environ.get("DEVEL_DIR") or os.path.join(WS, "devel")
    os.makedirs(a.raw_dir, exist_ok=True)
    targets = load_targets(os.path.join(HERE, "benchmark_targets.tsv"))
    mach = machine()
    rows = run_all(devel, a.raw_dir, targets)
    if not any(not r[2].startswith(("skipped", "FAILED")) for r in rows):
        print("run_benchmarks: no benchmark programs found under %s/lib" % devel, file=sys.stderr)
        return 1
    print("machine: %s" % mach)
    print_table(rows)
    print("\nraw outputs: %s" % os.path.abspath(a.raw_dir))
    if not a.no_doc:
        write_doc(a.doc, rows, mach)
        print("written: %s" % a.doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
