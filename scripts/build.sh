#!/usr/bin/env bash
# Builds the workspace with Debian's ROS, -Wall -Wextra, Release, the pinned /usr/bin/python3.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$WS"
jobs="${BUILD_JOBS:-$(nproc)}"
# catkin caches the devel environment (build/catkin_generated/setup_cached.sh, which every test
# and rosrun from the build runs under) at the first configure, and puts the devel Python path
# into it only when that directory already exists: on a fresh clone it did not, so the cache held
# PYTHONPATH='' and no test could import a message or package module. Make it exist first.
mkdir -p "$DEVEL_DIR/lib/python3/dist-packages"
# __FILE__ (in ROS_* log macros and the generated dynamic_reconfigure headers) would otherwise
# compile the source, build and devel paths into the installed programs; name them relative to
# the workspace instead, as a Debian package build does.
prefix_maps=""
for d in "$WS/src" "$BUILD_DIR" "$DEVEL_DIR"; do
  for p in "$d" "$(realpath -m "$d")"; do
    prefix_maps+=" -ffile-prefix-map=$p/=$(basename "$d")/"
  done
done
catkin_make --source "$WS/src" --build "$BUILD_DIR" \
  -DCATKIN_DEVEL_PREFIX="$DEVEL_DIR" \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 \
  -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="-Wall -Wextra$prefix_maps" \
  -DCMAKE_C_FLAGS="$prefix_maps" \
  -DCATKIN_ENABLE_TESTING=ON \
  "$@" -j"$jobs"
