#!/usr/bin/env bash
# The test command (README, .ci/run): install what is missing, check formatting and catkin_lint,
# build with -Wall -Wextra, run the tests of a tier (scripts/test_tiers.tsv says which test is in
# which tier and class; scripts/test_scheduler.py runs them, the independent ones at the same
# time), and end with the line
#   N passed, N failed
# Exits non-zero when anything fails (a build error counts as a failure).
#   bash scripts/run_tests.sh            the full tier (CI)
#   bash scripts/run_tests.sh --quick    the quick tier: no Xvfb, no wall clock, no heavy lock
# Other options: --jobs N (tests at a time; default nproc), --only TEST (repeatable), --help.
set -uo pipefail
export ORIGINAL_PATH="${ORIGINAL_PATH:-$PATH}"  # the user's PATH, for the install-space test
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$WS"

tier=full
sched_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) tier=quick ;;
    --jobs | --only)
      [ $# -ge 2 ] || { echo "run_tests: $1 needs a value" >&2; exit 2; }
      sched_args+=("$1" "$2")
      shift ;;
    --jobs=* | --only=*) sched_args+=("$1") ;;
    -h | --help)
      sed -n '2,/^set -uo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'
      exit 0 ;;
    *) echo "run_tests: unknown option '$1' (allowed: --quick, --jobs N, --only TEST, --help)" >&2
      exit 2 ;;
  esac
  shift
done
t_start=$(date +%s)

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
# Build the test executables on every core.
make -C "$BUILD_DIR" -j"${BUILD_JOBS:-$(nproc)}" tests >"$RUN_HOME/tests_build.log" 2>&1 \
  || { tail -40 "$RUN_HOME/tests_build.log" >&2; summary_fail "building the tests failed"; }
t_built=$(date +%s)
results="$BUILD_DIR/test_results"
rm -rf "$results"
mkdir -p "$results"
# Every test of the tier: the serial class one at a time, beside it the parallel class on nproc
# workers (niceness 5); the workspace checks and the install-space test are rows of the list.
/usr/bin/python3 "$WS/scripts/test_scheduler.py" --ws "$WS" --build "$BUILD_DIR" \
  --devel "$DEVEL_DIR" --classes "$WS/scripts/test_tiers.tsv" --tier "$tier" \
  --results "$results" --run-home "$RUN_HOME" "${sched_args[@]}"
sched_rc=$?
[ "$sched_rc" -ne 2 ] || summary_fail "the test scheduler refused the class list (see above)"
[ "$sched_rc" -eq 0 ] || echo "run_tests: some tests returned non-zero" >&2
t_end=$(date +%s)
echo "run_tests: tier $tier: install and build $((t_built - t_start)) s, tests $((t_end - t_built)) s," \
  "total $((t_end - t_start)) s (per test: $results/timing.tsv)"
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
if [ "$sched_rc" -ne 0 ] && [ "$failed" -eq 0 ]; then
  echo "run_tests: a test exited non-zero without a failure in its result (see above)" >&2
  failed=1
fi
passed=$((tests - failed - skipped))
rm -rf "$RUN_HOME"
if [ "$skipped" -gt 0 ]; then
  echo "$passed passed, $failed failed, $skipped skipped"
else
  echo "$passed passed, $failed failed"
fi
if [ "$failed" -gt 0 ] || [ "$rc" -ne 0 ] || [ "$tests" -eq 0 ]; then exit 1; fi
exit 0
