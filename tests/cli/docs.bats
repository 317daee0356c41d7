#!/usr/bin/env bats
# docs/ stay in sync with the programs: every stage is built and documented, every --help says
# what it reads and writes, docs/stages.md's option tables are what the programs declare, and the
# module rules of docs/architecture.md hold.
load helpers

programs() {
  for d in "$DNF_ROOT"/stages/*/; do basename "$d"; done
}

@test "every program of stages/ is built" {
  missing=""
  for p in $(programs); do [ -x "$DNF_BIN/$p" ] || missing="$missing $p"; done
  [ -z "$missing" ] || fail "not built:$missing"
  [ "$(programs | wc -l)" -ge 14 ]
}

@test "every program has --help that exits 0 and says what it reads and writes" {
  for p in $(programs); do
    run "$DNF_BIN/$p" --help
    [ "$status" -eq 0 ] || fail "$p --help exited $status"
    [[ "$output" == *"Reads:"* && "$output" == *"Writes:"* ]] || fail "$p --help lacks Reads:/Writes:"
    [[ "$output" != *"SPEC"* ]] || fail "$p --help cites SPEC (users have the paper and docs/, not SPEC.md)"
  done
}

@test "docs/stages.md has a section for every program and its option tables are up to date" {
  for p in $(programs); do
    grep -qx "## $p" "$DNF_ROOT/docs/stages.md" || fail "no '## $p' section in docs/stages.md"
  done
  run python3 "$DNF_ROOT/docs/gen-options.py" "$DNF_BIN" --check
  [ "$status" -eq 0 ] || fail "$output"
}

@test "the option tables fail the check when a declaration changes" {
  cp "$DNF_ROOT/docs/stages.md" stages.md
  sed -i 's/| `--epochs` | `shape_field.epochs` | \[1, /| `--epochs` | `shape_field.epochs` | [2, /' stages.md
  ! cmp -s stages.md "$DNF_ROOT/docs/stages.md" || fail "the edit did not apply"
  run python3 "$DNF_ROOT/docs/gen-options.py" "$DNF_BIN" --check --doc stages.md
  [ "$status" -eq 1 ]
  [[ "$output" == *"out of date"* ]]
}

@test "modules depend as they include, stages only on common/, one owner per format" {
  run python3 "$DNF_ROOT/tests/cli/architecture.py" "$DNF_ROOT"
  [ "$status" -eq 0 ] || fail "$output"
}
