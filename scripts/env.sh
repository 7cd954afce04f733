# Sourced by the scripts: pins Debian's python3 (it has the ROS modules) and a per-run ROS home.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:${PATH}"
export ROS_PYTHON_VERSION=3
export PYTHONNOUSERSITE=1
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export WS
BUILD_DIR="${BUILD_DIR:-$WS/build}"
DEVEL_DIR="${DEVEL_DIR:-$WS/devel}"
export BUILD_DIR DEVEL_DIR
