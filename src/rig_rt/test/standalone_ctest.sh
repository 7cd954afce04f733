#!/usr/bin/env bash
# The standalone build of rig_rt as on the rig's computer: configure, build and ctest with ROS
# not sourced (env -i: nothing of the ROS environment), writing ctest's JUnit result to $3 so
# the workspace's test summary counts every ctest test. BUILD_DIR is kept from run to run: the
# first run builds it whole, later runs rebuild what changed (cmake and make track the sources,
# the flags and the configuration as in any build tree), so the test builds nothing twice.
#   standalone_ctest.sh SOURCE_DIR BUILD_DIR JUNIT_FILE
set -uo pipefail
src="$1" build="$2" junit="$3"
mkdir -p "$(dirname "$junit")"
fail() {  # $1 = what failed, $2 = log
  msg="$(tail -40 "$2" | sed 's/&/\&amp;/g; s/</\&lt;/g; s/>/\&gt;/g')"
  printf '<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name="rig_rt_standalone" tests="1" failures="1" errors="0">\n<testcase classname="rig_rt_standalone" name="%s"><failure message="%s failed">%s</failure></testcase>\n</testsuite>\n' \
    "$1" "$1" "$msg" >"$junit"
  tail -40 "$2" >&2
  exit 1
}
mkdir -p "$build"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
clean_env=(env -i HOME="${HOME:-/tmp}" PATH=/usr/bin:/bin)
"${clean_env[@]}" cmake -S "$src" -B "$build" -DRIG_RT_STANDALONE=ON -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="-Wall -Wextra -Werror" "${launcher[@]}" >"$build/configure.log" 2>&1 \
  || fail configure "$build/configure.log"
"${clean_env[@]}" cmake --build "$build" -j"${BUILD_JOBS:-2}" >"$build/build.log" 2>&1 \
  || fail build "$build/build.log"
# -Werror: a warning fails the build, and keeps failing it in later (incremental) runs.
if grep -q "warning:" "$build/build.log"; then fail compiler_warnings "$build/build.log"; fi
cd "$build" && "${clean_env[@]}" ctest --output-on-failure --output-junit "$junit" >"$build/ctest.log" 2>&1
rc=$?
cat "$build/ctest.log"
[ -s "$junit" ] || fail ctest "$build/ctest.log"
# catkin's result check wants an errors attribute, which ctest's JUnit writer leaves out.
grep -q 'errors=' "$junit" || sed -i '0,/<testsuite /s//<testsuite errors="0" /' "$junit"
exit $rc
