#!/usr/bin/env bash
# Runs the unit tests (GoogleTest through ctest) and the Bats tests of the programs, then
# prints one summary line "N passed, N failed".
set -u
build=${1:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=$(cd "$build" && pwd)
jobs=${JOBS:-$(nproc)}

echo "== unit tests (ctest)"
ctest_log="$build/ctest.log"
(cd "$build" && ctest --output-on-failure -j "$jobs" --timeout 1500) 2>&1 | tee "$ctest_log"
unit_total=$(grep -oE 'tests failed out of [0-9]+' "$ctest_log" | grep -oE '[0-9]+$' || echo 0)
unit_failed=$(grep -oE '[0-9]+ tests failed out of' "$ctest_log" | grep -oE '^[0-9]+' || echo 0)
if [ -z "$unit_total" ] || [ "$unit_total" = 0 ]; then
  if ! grep -q 'No tests were found' "$ctest_log"; then unit_failed=1; unit_total=1; fi
  unit_total=${unit_total:-0}
fi

echo "== program tests (bats)"
bats_log="$build/bats.log"
export DNF_BIN="$build/bin" DNF_ROOT="$root"
export PATH="$DNF_BIN:$PATH"
if compgen -G "tests/cli/*.bats" >/dev/null; then
  bats --tap tests/cli 2>&1 | tee "$bats_log"
else
  : >"$bats_log"
fi
cli_passed=$(grep -cE '^ok ' "$bats_log" || true)
cli_failed=$(grep -cE '^not ok ' "$bats_log" || true)

passed=$((unit_total - unit_failed + cli_passed))
failed=$((unit_failed + cli_failed))
echo
echo "unit: $((unit_total - unit_failed)) passed, $unit_failed failed; programs: $cli_passed passed, $cli_failed failed"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
