#!/usr/bin/env bash
# Runs the unit tests (GoogleTest through ctest) and the Bats tests of the programs, then prints
# "N passed, N failed, N skipped". A skip is only acceptable for a reason CI never has (not being
# root); any other skip (a program not built, a package missing) fails the run, and under CI=true
# every skip does.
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
unit_skipped=$(grep -cE '\(Skipped\)$' "$ctest_log" || true)
if [ -z "$unit_total" ] || [ "$unit_total" = 0 ]; then
  # No unit test ran at all: that is a failure, not a pass.
  unit_failed=1
  unit_total=1
fi
unit_passed=$((unit_total - unit_failed - unit_skipped))

echo "== program tests (bats)"
bats_log="$build/bats.log"
export DNF_BIN="$build/bin" DNF_ROOT="$root"
export PATH="$DNF_BIN:$PATH"
if compgen -G "tests/cli/*.bats" >/dev/null; then
  bats --tap tests/cli 2>&1 | tee "$bats_log"
else
  : >"$bats_log"
fi
cli_skipped=$(grep -cE '^ok [0-9]+ .*# skip' "$bats_log" || true)
cli_passed=$(( $(grep -cE '^ok ' "$bats_log" || true) - cli_skipped ))
cli_failed=$(grep -cE '^not ok ' "$bats_log" || true)
cli_planned=$(grep -oE '^1\.\.[0-9]+' "$bats_log" | head -n 1 | cut -c4-)
# Bats stopping early (a crash in setup_file) leaves tests without a line: count them as failed.
if [ -n "$cli_planned" ] && [ $((cli_passed + cli_skipped + cli_failed)) -lt "$cli_planned" ]; then
  cli_failed=$((cli_planned - cli_passed - cli_skipped))
fi

# Skips CI should never see.
bad_skips=$( (grep -E '^ok [0-9]+ .*# skip' "$bats_log" || true) | grep -vE '# skip \(?needs root' || true; grep -E '\(Skipped\)$' "$ctest_log" | grep -v 'GPU' || true)
if [ "${CI:-}" = true ]; then
  bad_skips=$( (grep -E '^ok [0-9]+ .*# skip' "$bats_log" || true); grep -E '\(Skipped\)$' "$ctest_log" || true)
fi

passed=$((unit_passed + cli_passed))
failed=$((unit_failed + cli_failed))
skipped=$((unit_skipped + cli_skipped))
echo
echo "unit: $unit_passed passed, $unit_failed failed, $unit_skipped skipped; programs: $cli_passed passed, $cli_failed failed, $cli_skipped skipped"
if [ -n "$bad_skips" ]; then
  echo "skipped for a reason CI never has (these count as failures):"
  echo "$bad_skips"
  failed=$((failed + $(echo "$bad_skips" | wc -l)))
fi
echo "$passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
