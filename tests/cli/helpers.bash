# Shared setup for the Bats tests of the programs. Each test runs in its own temp folder.
# DNF_BIN (set by tests/run-tests.sh) points at build/bin; DNF_ROOT at the repository.

: "${DNF_ROOT:=$(cd "$BATS_TEST_DIRNAME/../.." && pwd)}"
: "${DNF_BIN:=$DNF_ROOT/build/bin}"
export PATH="$DNF_BIN:$PATH"
ASSIMP_MODELS=/usr/share/assimp/models

setup() {
  WORK=$(mktemp -d "${BATS_TMPDIR:-/tmp}/dnf-bats-XXXXXX")
  cd "$WORK"
}

teardown() {
  cd /
  rm -rf "$WORK"
}

# json_get FILE EXPR: reads a value from a JSON document with python3 (e.g. '["frames"]').
json_get() {
  python3 -c "import json,sys; print(json.load(open(sys.argv[1]))$2)" "$1"
}

# Asserts the last `run` failed with exit code $1 and printed "error:" on one line.
assert_error() {
  [ "$status" -eq "$1" ] || { echo "expected exit $1, got $status: $output"; return 1; }
  [[ "$output" == *"error:"* ]] || { echo "no error line: $output"; return 1; }
}

# A failure with a message (bats 1.8 has no `fail`).
fail() {
  echo "$*" >&2
  return 1
}

# Every named program must be built: a missing one fails the test (never a skip, which would
# turn a broken build green).
require_program() {
  local p
  for p in "$@"; do
    command -v "$p" >/dev/null || fail "$p is not built (make build)"
  done
}

# Skips only for a reason CI never has: tests/run-tests.sh fails the run on any other skip.
skip_unless_root() {
  [ "$(id -u)" = 0 ] || skip "needs root: $*"
}

# wait_for FILE PATTERN [SECONDS]: waits until FILE (a program's stderr) holds PATTERN, e.g. its
# own progress line, so signals in tests come at a known point instead of after a fixed sleep.
wait_for() {
  local i
  for ((i = 0; i < ${3:-120} * 10; i++)); do
    grep -q -- "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  fail "no '$2' in $1 after ${3:-120} s"
}

# wait_for_signal_handler PID: waits until process PID catches SIGTERM (its handler is installed).
wait_for_signal_handler() {
  local i mask
  for ((i = 0; i < 300; i++)); do
    mask=$(awk '/^SigCgt:/ {print $2}' "/proc/$1/status" 2>/dev/null) || true
    # SIGTERM is signal 15: bit 14 of the mask.
    [ -n "$mask" ] && (( (16#$mask >> 14) & 1 )) && return 0
    sleep 0.01
  done
  fail "process $1 never installed a SIGTERM handler"
}

# tiny_run DIR: the pipeline's outputs with the tiny preset (3 identities x 2 motions x 8 frames,
# 2 samples) into DIR under make -j2, for a setup_file; MAKEVARS repeats the settings for later
# make calls.
tiny_run() {
  export MAKEVARS="OUT=$1 PRESET=tiny IDENTITIES=3 MOTIONS=2 FRAMES=8 SAMPLES=2 BUILD=$(dirname "$DNF_BIN")"
  make -C "$DNF_ROOT" --no-print-directory -j2 outputs $MAKEVARS >"$BATS_FILE_TMPDIR/first.log" 2>&1 ||
    { tail -n 40 "$BATS_FILE_TMPDIR/first.log" >&3; return 1; }
}
