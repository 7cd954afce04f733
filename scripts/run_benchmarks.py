#!/usr/bin/env python3
"""Runs every benchmark of the workspace and prints one table of figures with their targets.

Google Benchmark programs (devel/lib/<pkg>/bench_*, not *.sh) are run with JSON output; shell
benchmarks (bench_*.sh) print lines `name  text`. Targets come from scripts/benchmark_targets.tsv
(benchmark name prefix <TAB> target text).
"""
import glob
import json
import os
import subprocess
import sys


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


def main():
    devel = os.environ.get("DEVEL_DIR") or os.path.join(os.path.dirname(__file__), "..", "devel")
    out_dir = sys.argv[1] if len(sys.argv) > 1 else "out/benchmarks"
    os.makedirs(out_dir, exist_ok=True)
    targets = load_targets(os.path.join(os.path.dirname(__file__), "benchmark_targets.tsv"))
    rows = []
    progs = sorted(glob.glob(os.path.join(devel, "lib", "*", "bench_*")))
    for prog in progs:
        pkg = os.path.basename(os.path.dirname(prog))
        base = os.path.basename(prog)
        print("run_benchmarks: %s/%s" % (pkg, base), file=sys.stderr)
        if base.endswith(".sh") or base.endswith(".py"):
            r = subprocess.run(["bash", prog] if base.endswith(".sh") else ["/usr/bin/python3", prog],
                               capture_output=True, text=True)
            open(os.path.join(out_dir, base + ".txt"), "w").write(r.stdout + r.stderr)
            for line in r.stdout.splitlines():
                parts = line.split(None, 1)
                if len(parts) == 2:
                    rows.append((pkg, parts[0], parts[1], target_for(parts[0], targets)))
            if r.returncode != 0:
                rows.append((pkg, base, "FAILED (exit %d), see %s" % (r.returncode, out_dir), "-"))
            continue
        jpath = os.path.join(out_dir, base + ".json")
        r = subprocess.run([prog, "--benchmark_out=" + jpath, "--benchmark_out_format=json"],
                           capture_output=True, text=True)
        open(os.path.join(out_dir, base + ".txt"), "w").write(r.stdout + r.stderr)
        if r.returncode != 0 or not os.path.exists(jpath):
            rows.append((pkg, base, "FAILED (exit %d)" % r.returncode, "-"))
            continue
        data = json.load(open(jpath))
        for b in data.get("benchmarks", []):
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
                continue
            unit = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
            fig = fmt_time(b["real_time"] * unit)
            extra = []
            for k, v in b.items():
                if k in ("name", "run_name", "run_type", "repetitions", "repetition_index",
                         "threads", "iterations", "real_time", "cpu_time", "time_unit",
                         "family_index", "per_family_instance_index", "aggregate_name",
                         "aggregate_unit", "label", "error_occurred", "error_message"):
                    continue
                if isinstance(v, (int, float)):
                    extra.append("%s=%.4g" % (k, v))
            if b.get("label"):
                extra.append(b["label"])
            rows.append((pkg, b["name"], fig + ("  " + " ".join(extra) if extra else ""),
                         target_for(b["name"], targets)))
    if not rows:
        print("run_benchmarks: no benchmark programs found under %s/lib" % devel, file=sys.stderr)
        return 1
    w = [max(len(r[i]) for r in rows + [("package", "benchmark", "figure", "target")])
         for i in range(4)]
    head = ("package", "benchmark", "figure", "target")
    print("  ".join(h.ljust(w[i]) for i, h in enumerate(head)))
    print("  ".join("-" * w[i] for i in range(4)))
    for r in rows:
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)))
    print("\nraw outputs: %s" % os.path.abspath(out_dir))
    return 0


if __name__ == "__main__":
    sys.exit(main())
