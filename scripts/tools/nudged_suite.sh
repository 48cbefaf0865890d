#!/usr/bin/env bash
# The gait tests with every start nudged: MJBOUND_TEST_NUDGE=k raises each simulated
# start's forward speed by k x 1e-9 m/s (tests/conftest.py), as another CPU's rounding
# would move a chaotic trajectory. Every k must pass.
#   bash scripts/tools/nudged_suite.sh            # k = 0..7
#   bash scripts/tools/nudged_suite.sh 1 3        # those k only
# Extra pytest arguments: PYTEST_ARGS="-n 2 -x" bash scripts/tools/nudged_suite.sh
# Other test files: TESTS="tests/test_gait.py tests/test_tracking.py" bash ...
set -uo pipefail
usage="usage: nudged_suite.sh [K ...]"
if [[ $# -ge 1 && ( $1 == -h || $1 == --help ) ]]; then
  echo "$usage"
  echo "Runs the gait tests once per K (default 0..7) with every start nudged by K x 1e-9 m/s; exits 1 if any K fails."
  exit 0
fi
for k in "$@"; do
  if ! [[ $k =~ ^[0-9]+$ ]]; then
    echo "nudged_suite.sh: K '$k' is not a whole number >= 0" >&2
    exit 2
  fi
done
cd "$(dirname "$0")/../.."
GAIT_TESTS=(tests/test_gait.py tests/test_tracking.py tests/test_stride_map.py
            tests/test_analysis.py tests/test_speed.py tests/test_floor.py
            tests/test_physics.py tests/test_batch.py tests/test_friction.py
            tests/test_gym.py tests/test_controller.py tests/test_bound.py
            tests/test_energetics_replay.py)
if [[ -n ${TESTS:-} ]]; then read -r -a GAIT_TESTS <<< "$TESTS"; fi
ks=("$@")
if [[ ${#ks[@]} -eq 0 ]]; then ks=(0 1 2 3 4 5 6 7); fi
failed=()
for k in "${ks[@]}"; do
  echo "== MJBOUND_TEST_NUDGE=$k"
  # shellcheck disable=SC2086
  if ! MJBOUND_TEST_NUDGE=$k python -m pytest -q -p no:cacheprovider ${PYTEST_ARGS:-} \
      "${GAIT_TESTS[@]}"; then
    failed+=("$k")
  fi
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "failed for k = ${failed[*]}"
  exit 1
fi
echo "passed for k = ${ks[*]}"
