#!/usr/bin/env bash
# The benchmark command: install what is missing, build (Release), run every benchmark of the
# suite, print one table of figures with their targets and write it to doc/benchmarks.md (the
# one home of the measured figures; commit it). Raw outputs go to out/benchmarks/. Arguments
# are passed to scripts/run_benchmarks.py (--no-doc: print only; --doc FILE: write elsewhere).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$WS"
bash "$WS/scripts/setup.sh"
mkdir -p "$WS/out"
bash "$WS/scripts/build.sh" >"$WS/out/build.log" 2>&1 || { tail -30 "$WS/out/build.log"; exit 1; }
true
export ROS_HOME="$(mktemp -d /tmp/trailer_ws_bench.XXXXXX)"
# shellcheck disable=SC1091
set +u  # ROS setup scripts read unset variables
source "$DEVEL_DIR/setup.bash"
set -u
/usr/bin/python3 "$WS/scripts/run_benchmarks.py" "$WS/out/benchmarks" "$@"
