#!/usr/bin/env bash
# Builds the workspace with Debian's ROS, -Wall -Wextra, Release, the pinned /usr/bin/python3.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$WS"
jobs="${BUILD_JOBS:-$(nproc)}"
catkin_make --source "$WS/src" --build "$BUILD_DIR" \
  -DCATKIN_DEVEL_PREFIX="$DEVEL_DIR" \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 \
  -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="-Wall -Wextra" \
  -DCATKIN_ENABLE_TESTING=ON \
  "$@" -j"$jobs"
