#!/usr/bin/env bash
# The test command (README, .ci/run): install what is missing, check formatting and catkin_lint,
# build with -Wall -Wextra, run every gtest/rostest/check of the workspace, and end with the line
#   N passed, N failed
# Exits non-zero when anything fails (a build error counts as a failure).
set -uo pipefail
export ORIGINAL_PATH="${ORIGINAL_PATH:-$PATH}"  # the user's PATH, for the install-space test
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$WS"

summary_fail() {  # $1 = reason
  echo "run_tests: $1" >&2
  echo "0 passed, 1 failed"
  exit 1
}

bash "$WS/scripts/setup.sh" || summary_fail "installing the Debian packages failed"

# Per-run ROS home and logs, so two runs on one machine do not collide (rostest picks free ports).
RUN_HOME="$(mktemp -d /tmp/trailer_ws_test.XXXXXX)"
export ROS_HOME="$RUN_HOME/ros" ROS_LOG_DIR="$RUN_HOME/log"
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"

bash "$WS/scripts/build.sh" 2>&1 | tee "$RUN_HOME/build.log"
[ "${PIPESTATUS[0]}" -eq 0 ] || summary_fail "build failed"

# shellcheck disable=SC1091
set +u  # ROS setup scripts read unset variables
source "$DEVEL_DIR/setup.bash"
set -u
# Build the test executables on every core, then run the tests one at a time (-k: a test target
# that fails does not stop the ones after it; every result is counted below).
make -C "$BUILD_DIR" -j"${BUILD_JOBS:-$(nproc)}" tests >"$RUN_HOME/tests_build.log" 2>&1 \
  || { tail -40 "$RUN_HOME/tests_build.log" >&2; summary_fail "building the tests failed"; }
results="$BUILD_DIR/test_results"
rm -rf "$results"
mkdir -p "$results/workspace_checks"
python3 "$WS/scripts/workspace_checks.py" --ws "$WS" --out "$results/workspace_checks" \
  --build-log "$RUN_HOME/build.log" --build-log "$RUN_HOME/tests_build.log" \
  || echo "run_tests: workspace checks reported failures" >&2

make -k -C "$BUILD_DIR" -j1 run_tests || echo "run_tests: some test targets returned non-zero" >&2
# The install space on its own (a temporary prefix, a clean shell with the user's PATH).
mkdir -p "$results/install_space"
/usr/bin/python3 "$WS/scripts/install_check.py" --ws "$WS" --build "$BUILD_DIR" \
  --devel "$DEVEL_DIR" --out "$results/install_space" \
  || echo "run_tests: the install-space test reported failures" >&2

out="$(catkin_test_results --all "$results" 2>&1)"
rc=$?
echo "$out" | grep -vE '^(Skipping|$)' | grep -E 'Failure|Error|failures|Summary|MISSING' | head -60
line="$(echo "$out" | grep -E '^Summary: ' | tail -1)"
[ -n "$line" ] || summary_fail "catkin_test_results printed no summary"
tests=$(echo "$line" | sed -E 's/^Summary: ([0-9]+) tests.*/\1/')
errors=$(echo "$line" | sed -E 's/.* ([0-9]+) errors.*/\1/')
failures=$(echo "$line" | sed -E 's/.* ([0-9]+) failures.*/\1/')
skipped=$(echo "$line" | sed -E 's/.* ([0-9]+) skipped.*/\1/')
failed=$((errors + failures))
passed=$((tests - failed - skipped))
rm -rf "$RUN_HOME"
if [ "$skipped" -gt 0 ]; then
  echo "$passed passed, $failed failed, $skipped skipped"
else
  echo "$passed passed, $failed failed"
fi
if [ "$failed" -gt 0 ] || [ "$rc" -ne 0 ] || [ "$tests" -eq 0 ]; then exit 1; fi
exit 0
