#!/usr/bin/env bash
# rig_rt link figures (round trip with rig_rt's SO_TIMESTAMPNS, loop jitter idle and loaded):
# see benchmark/rig_rt_link_bench.cpp. Run by scripts/run_benchmarks.sh.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rig_rt="$(dirname "$here")/rig_rt/rig_rt"
config="$(rospack find rig_rt 2>/dev/null)/config/sim.conf"
exec "$here/rig_rt_link_bench" "$rig_rt" "$config" "$(command -v stress-ng)" "${RIG_RT_BENCH_SECONDS:-10}"
