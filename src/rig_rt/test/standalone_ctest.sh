#!/usr/bin/env bash
# The standalone build of rig_rt as on the rig's computer, from the source trees of rig_rt,
# trailer_model and sim_core alone: the three trees are copied out of the workspace into a
# directory of their own (nothing else of the workspace beside them), then configured, built
# with -Wall -Wextra -Werror and ctest'ed with ROS not sourced (env -i: nothing of the ROS
# environment), writing ctest's JUnit result to JUNIT_FILE so the workspace's test summary counts
# every ctest test. The build must have the simulated rig (trailer_model and sim_core found as
# subprojects) and link neither ROS nor yaml-cpp.
# BUILD_DIR is kept from run to run, and so is the copy (under the system's temporary directory,
# named after BUILD_DIR; cp -a keeps the sources' times): the first run builds it whole, later
# runs rebuild what changed (cmake and make track the sources, the flags and the configuration
# as in any build tree), so the test builds nothing twice.
#   standalone_ctest.sh BUILD_DIR JUNIT_FILE RIG_RT_SOURCE TRAILER_MODEL_SOURCE SIM_CORE_SOURCE
set -uo pipefail
build="$1" junit="$2"
shift 2
[ $# -eq 3 ] || { echo "usage: $0 BUILD_DIR JUNIT_FILE RIG_RT_SOURCE TRAILER_MODEL_SOURCE SIM_CORE_SOURCE" >&2; exit 2; }
mkdir -p "$(dirname "$junit")" "$build"
fail() {  # $1 = what failed, $2 = log
  msg="$(tail -40 "$2" | sed 's/&/\&amp;/g; s/</\&lt;/g; s/>/\&gt;/g')"
  printf '<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name="rig_rt_standalone" tests="1" failures="1" errors="0">\n<testcase classname="rig_rt_standalone" name="%s"><failure message="%s failed">%s</failure></testcase>\n</testsuite>\n' \
    "$1" "$1" "$msg" >"$junit"
  tail -40 "$2" >&2
  exit 1
}
build="$(realpath "$build")"
log="$build/copy.log"
: >"$log"
# The copy: outside the workspace, one per build folder (its path's checksum), stable.
tree="${TMPDIR:-/tmp}/rig_rt_standalone_$(id -u)_$(printf '%s' "$build" | md5sum | cut -c1-12)"
mkdir -p "$tree" || fail copy "$log"
for s in "$@"; do
  name="$(basename "$s")"
  [ -f "$s/CMakeLists.txt" ] || { echo "no source tree at $s" >>"$log"; fail copy "$log"; }
  rm -rf "${tree:?}/$name" && cp -a "$s" "$tree/$name" >>"$log" 2>&1 || fail copy "$log"
done
[ "$(ls "$tree")" = "$(for s in "$@"; do basename "$s"; done | sort)" ] \
  || { echo "the copy holds more than the given trees: $(ls "$tree")" >>"$log"; fail copy "$log"; }
bin="$build/build"
# A cache made from another source folder (an older layout of this test) cannot be reused.
if [ -f "$bin/CMakeCache.txt" ] &&
  ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$tree/rig_rt" "$bin/CMakeCache.txt"; then
  rm -rf "$bin"
fi
mkdir -p "$bin"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
clean_env=(env -i HOME="${HOME:-/tmp}" PATH=/usr/bin:/bin)
"${clean_env[@]}" cmake -S "$tree/rig_rt" -B "$bin" -DRIG_RT_STANDALONE=ON -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="-Wall -Wextra -Werror" "${launcher[@]}" >"$build/configure.log" 2>&1 \
  || fail configure "$build/configure.log"
"${clean_env[@]}" cmake --build "$bin" -j"${BUILD_JOBS:-2}" >"$build/build.log" 2>&1 \
  || fail build "$build/build.log"
# -Werror: a warning fails the build, and keeps failing it in later (incremental) runs.
if grep -q "warning:" "$build/build.log"; then fail compiler_warnings "$build/build.log"; fi
# What was built: the simulated rig on the model (its test is registered), and no link line
# names ROS or yaml-cpp (the rig computer's cross build has neither).
check="$build/check.log"
(cd "$bin" && "${clean_env[@]}" ctest -N) >"$check" 2>&1
grep -q "Test *#[0-9]*: simulated_rig$" "$check" \
  || { echo "no simulated_rig test: trailer_model or sim_core was not found" >>"$check"; fail simulated_rig "$check"; }
bad="$(find "$bin" -name link.txt -exec grep -lE "libros|roscpp|/opt/ros|yaml-cpp" {} +)"
if [ -n "$bad" ]; then
  printf '%s\n' "$bad" "the link lines above name ROS or yaml-cpp" >>"$check"
  fail no_ros_no_yaml "$check"
fi
if grep -E "YAMLCPP|yaml-cpp" "$bin/CMakeCache.txt" >>"$check"; then
  echo "the configuration above looked for yaml-cpp" >>"$check"
  fail no_ros_no_yaml "$check"
fi
cd "$bin" && "${clean_env[@]}" ctest --output-on-failure --output-junit "$junit" >"$build/ctest.log" 2>&1
rc=$?
cat "$build/ctest.log"
[ -s "$junit" ] || fail ctest "$build/ctest.log"
# catkin's result check wants an errors attribute, which ctest's JUnit writer leaves out.
grep -q 'errors=' "$junit" || sed -i '0,/<testsuite /s//<testsuite errors="0" /' "$junit"
exit $rc
