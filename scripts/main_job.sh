#!/usr/bin/env bash
# The main job (README): install what is missing, build, and run a headless closed-loop
# reversing run on defaults (Table 1, V = -1 m/s, the paper's gains, an initial hitch-angle
# perturbation, then a lane change) in sim time, record a bag and write its report.
# Usage: bash scripts/main_job.sh [OUTPUT_DIR]   (default: out/; each run gets out/main_job_<UTC time>/)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$WS"
out="${1:-$WS/out}"
bash "$WS/scripts/setup.sh"
mkdir -p "$WS/out"
echo "main_job: building (log: out/build.log)"
bash "$WS/scripts/build.sh" >"$WS/out/build.log" 2>&1 || { tail -40 "$WS/out/build.log"; exit 1; }
export ROS_HOME="${ROS_HOME:-$(mktemp -d /tmp/trailer_ws_main.XXXXXX)}"
# shellcheck disable=SC1091
set +u  # ROS setup scripts read unset variables
source "$DEVEL_DIR/setup.bash"
set -u
exec bash "$WS/src/launch_configs/scripts/main_job.sh" "$out"
