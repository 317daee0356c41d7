#!/usr/bin/env bats
# docs/stages.md stays in sync with every program's --help.
load helpers

programs() {
  for p in "$DNF_BIN"/*; do [ -x "$p" ] && basename "$p"; done
}

@test "every program has --help that exits 0 and says what it reads and writes" {
  for p in $(programs); do
    run "$p" --help
    [ "$status" -eq 0 ] || { echo "$p --help exited $status"; return 1; }
    [[ "$output" == *"Reads:"* && "$output" == *"Writes:"* ]] || { echo "$p --help lacks Reads:/Writes:"; return 1; }
  done
}

@test "every long option of every --help is documented in its docs/stages.md section" {
  missing=""
  for p in $(programs); do
    section=$(awk -v h="## $p" '$0 == h {on = 1; next} /^## / {on = 0} on' "$DNF_ROOT/docs/stages.md")
    [ -n "$section" ] || { missing="$missing $p(no section)"; continue; }
    for opt in $("$p" --help | grep -oE -- '--[a-z][a-z0-9-]+' | sort -u); do
      [ "$opt" = "--help" ] && continue
      grep -qe "\`$opt\`" <<<"$section" || missing="$missing $p:$opt"
    done
  done
  [ -z "$missing" ] || { echo "undocumented in docs/stages.md:$missing"; return 1; }
}
