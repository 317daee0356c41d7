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
