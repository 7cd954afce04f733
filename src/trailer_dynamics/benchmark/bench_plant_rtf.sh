#!/usr/bin/env bash
# Real-time factor of the plant node with sim time, publishing every step at dt = 1 ms
# (target >= 20x on 2 cores). Starts its own master on a free port; prints one figure line.
set -euo pipefail
export PATH="/usr/bin:$PATH"
sim_seconds="${1:-20}"
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOME="$(mktemp -d)"
roscore -p "$port" >/dev/null 2>&1 &
core=$!
trap 'kill $core 2>/dev/null; wait $core 2>/dev/null || true' EXIT
for _ in $(seq 50); do rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
rosparam set /use_sim_time true
rosparam load "$(rospack find trailer_dynamics)/config/car_trailer_full.yaml" /trailer_plant
rosparam set /trailer_plant/duration "$sim_seconds"
rosparam set /trailer_plant/initial/psi2 0.001
# A subscriber on every output so that each step is serialised and sent.
rostopic hz -w 2 /state >/dev/null 2>&1 &
hz=$!
sleep 1
start=$(date +%s.%N)
rosrun trailer_dynamics trailer_plant >/dev/null 2>&1
end=$(date +%s.%N)
kill $hz 2>/dev/null || true
/usr/bin/python3 -c "w=$end-$start; print('plant_node_rtf  sim %.1f s in %.2f s wall: %.1fx real time (target >= 20x)' % ($sim_seconds, w, $sim_seconds/w))"
