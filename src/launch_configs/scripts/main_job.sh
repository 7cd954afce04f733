#!/usr/bin/env bash
# The main job (called by the root README's command after building and sourcing devel):
# reverses the Table 1 car-trailer at V = -1 m/s with the paper's gains (P_Y = -0.6566,
# P_psi1 = 6.182, P_psi2 = 10) from an initial hitch angle of 0.05 rad, then changes lane by
# 3.5 m from t = 60 s (scenario perturbed_lane_change, 110 s of sim time), headless, in sim
# time and lockstep; records a bag, runs bag_report (with the theory from trailer_stability)
# and prints a short summary and where the report is. No display, no hardware, own ROS master
# on a free port.
#
#   main_job.sh [OUT_DIR]        default: $WS/out (WS = the workspace root)
#
# Every run gets a new directory OUT_DIR/main_job_<UTC time>; nothing is overwritten.
# Extra launch arguments can be passed in MAIN_JOB_ARGS (e.g. "delay:=0.1 filter:=0.05").
set -euo pipefail
export PATH="/usr/bin:/bin:${PATH}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ws_default="$(cd "$here/../../.." && pwd)"
out_root="${1:-${WS:-$ws_default}/out}"

die() { echo "main_job: $*" >&2; exit 1; }
command -v roslaunch >/dev/null || die "roslaunch not found: source the workspace's devel/setup.bash"
rospack find launch_configs >/dev/null 2>&1 || die "package launch_configs not found: source devel/setup.bash"
for p in trailer_dynamics trailer_control; do
  rospack find "$p" >/dev/null 2>&1 || die "package $p not found (build the workspace first)"
done

run="$out_root/main_job_$(date -u +%Y%m%dT%H%M%SZ)"
[ -e "$run" ] && die "$run exists; not overwritten"
mkdir -p "$run"
run="$(cd "$run" && pwd)"
export ROS_HOME="$run/ros" ROS_LOG_DIR="$run/ros/log"
mkdir -p "$ROS_LOG_DIR"
port="$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1
unset DISPLAY
bag="$run/reversing_lane_change.bag"

echo "main_job: reversing (Table 1, V = -1 m/s, P_Y = -0.6566, P_psi1 = 6.182, P_psi2 = 10),"
echo "main_job: psi2(0) = 0.05 rad, lane change 3.5 m at t = 60 s; 110 s sim time, lockstep ..."
t0=$(date +%s.%N)
# shellcheck disable=SC2086
if ! timeout 900 roslaunch -p "$port" --no-summary launch_configs sim.launch \
      scenario:=perturbed_lane_change record:=true bag:="$bag" rviz:=false \
      record_topics:="state steering_cmd run_info /diagnostics" \
      ${MAIN_JOB_ARGS:-} >"$run/roslaunch.log" 2>&1; then
  tail -n 30 "$run/roslaunch.log" >&2
  die "the simulation failed (log: $run/roslaunch.log)"
fi
t1=$(date +%s.%N)
[ -f "$bag" ] || { tail -n 30 "$run/roslaunch.log" >&2; die "no bag was written (log: $run/roslaunch.log)"; }
echo "main_job: simulation done in $(/usr/bin/python3 -c "print('%.1f' % ($t1 - $t0))") s wall ($(du -h "$bag" | cut -f1))"

echo "main_job: bag_report ..."
/usr/bin/python3 "$here/bag_report" "$bag" --out "$run/report" --json >"$run/summary.json" \
  2>"$run/bag_report.log" || { cat "$run/bag_report.log" >&2; die "bag_report failed"; }
grep -v '^bag_report: warning' "$run/bag_report.log" >&2 || true

/usr/bin/python3 - "$run/summary.json" "$run/report/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
full = json.load(open(sys.argv[2]))
th = full.get("theory") or {}
f = lambda v, fmt="%.4g": "n/a" if v is None else fmt % v
print("main_job: ---------------------------------------------------------------")
print("main_job: verdict              %s (%s)" % (full["verdict"], full["verdict_reason"]))
print("main_job: decay rate, fitted   %s 1/s (%s)" % (f(s["decay_rate"]), full["fit_signal"]))
if th:
    rel = th.get("relative_error")
    print("main_job: decay rate, theory   %s 1/s (rightmost root %s%+.4gi)%s" % (
        f(th["decay_rate"]), f(th["roots"][0][0]), th["roots"][0][1],
        "" if rel is None else ", difference %+.2f %%" % (100 * rel)))
else:
    print("main_job: theory               %s" % full.get("theory_error", "n/a"))
print("main_job: settling time (2 %%)  %s s" % f(s["settling_time"], "%.2f"))
print("main_job: peak hitch angle     %.4f rad, jackknife events: %d" % (
    s["peak_hitch_angle"], s["jackknife_events"]))
lc = s.get("lane_change")
if lc:
    print("main_job: lane change          final error %.4g m, overshoot %.4g m, settled %s" % (
        lc["final_error"], lc["overshoot"],
        "after %.2f s" % lc["settling_time"] if lc["settling_time"] is not None else "no"))
print("main_job: report               %s" % s["report"])
PY
echo "main_job: bag                  $bag"
