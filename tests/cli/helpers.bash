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

# tiny_run DIR: the pipeline's outputs with the tiny preset (3 identities x 2 motions x 8 frames,
# 2 samples) into DIR under make -j2, for a setup_file; MAKEVARS repeats the settings for later
# make calls.
tiny_run() {
  export MAKEVARS="OUT=$1 PRESET=tiny IDENTITIES=3 MOTIONS=2 FRAMES=8 SAMPLES=2 BUILD=$(dirname "$DNF_BIN")"
  make -C "$DNF_ROOT" --no-print-directory -j2 outputs $MAKEVARS >"$BATS_FILE_TMPDIR/first.log" 2>&1 ||
    { tail -n 40 "$BATS_FILE_TMPDIR/first.log" >&3; return 1; }
}
