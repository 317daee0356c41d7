#!/usr/bin/env bats
# The fuzz targets (tests/fuzz/): built with clang, ASan and UBSan, every corpus input (seeds and
# the regression inputs of crashes found earlier) accepted or refused cleanly, then a short
# bounded run of each target (the long campaigns are `make fuzz FUZZ_S=...`, not part of CI).
load helpers

setup_file() {
  export FUZZ_BUILD="$(dirname "$DNF_BIN")/fuzz"
}

@test "fuzz: every target survives its corpus and 10 s of fuzzing" {
  # A fixed seed: the same mutations every run, so a failure here reproduces.
  run env JOBS=2 FUZZ_FLAGS=-seed=1 "$DNF_ROOT/tests/fuzz/run-fuzz.sh" "$FUZZ_BUILD" 10
  echo "$output"
  [ "$status" -eq 0 ]
  # Every target ran and executed inputs beyond its corpus.
  for t in "$DNF_ROOT"/tests/fuzz/targets/*.cpp; do
    n=$(basename "$t" .cpp)
    line=$(grep "^fuzz-$n " <<<"$output")
    [[ "$line" == *" ok" ]]
    execs=$(awk '{print $2}' <<<"$line")
    [ "$execs" -gt 20 ]
  done
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert len(r) >= 14 and all(v["executions"] > 0 for v in r.values())' \
    "$FUZZ_BUILD/fuzz-report.json"
}

@test "fuzz: the seeds are accepted, so the fuzzing reaches past the first check" {
  for t in "$DNF_ROOT"/tests/fuzz/targets/*.cpp; do
    n=$(basename "$t" .cpp)
    for s in "$DNF_ROOT/tests/fuzz/corpus/$n"/*; do
      case "$(basename "$s")" in regress-*) continue ;; esac
      run env DNF_FUZZ_VERBOSE=1 "$FUZZ_BUILD/bin/fuzz-$n" "$s"
      [ "$status" -eq 0 ]
      if [[ "$output" == *"rejected:"* ]] && [ "$n" != checkpoint ]; then
        echo "seed $s rejected: $output"
        return 1
      fi
    done
  done
}

@test "fuzz: a crash fails the run, names the target and keeps its input; an unknown target is a usage error" {
  # DNF_FUZZ_SELFTEST makes the harness abort on inputs that start with CRASH (a stand-in for a
  # reader that crashes).
  mkdir -p "$BATS_TEST_TMPDIR/corpus/anime"
  printf 'CRASH' >"$BATS_TEST_TMPDIR/corpus/anime/boom"
  rm -f "$FUZZ_BUILD"/crashes/anime-crash-*
  run env DNF_FUZZ_SELFTEST=1 FUZZ_CORPUS="$BATS_TEST_TMPDIR/corpus" "$DNF_ROOT/tests/fuzz/run-fuzz.sh" "$FUZZ_BUILD" 0 anime
  echo "$output"
  [ "$status" -eq 1 ]
  [[ "$output" == *"failed: anime"* ]]
  kept=("$FUZZ_BUILD"/crashes/anime-crash-*)
  [ "$(cat "${kept[0]}")" = CRASH ]
  rm -f "$FUZZ_BUILD"/crashes/anime-crash-*
  rm -rf "$FUZZ_BUILD/corpus/no-such-target"
  run "$DNF_ROOT/tests/fuzz/run-fuzz.sh" "$FUZZ_BUILD" 0 no-such-target
  [ "$status" -eq 2 ]
  [[ "$output" == *"no corpus for no-such-target"* ]]
  # A usage error leaves nothing behind (it used to make the target's corpus folder first).
  [ ! -e "$FUZZ_BUILD/corpus/no-such-target" ]
}

@test "fuzz: a run that passes leaves alone what another run found meanwhile" {
  # Campaigns run side by side. A passing run used to delete every file that appeared in crashes/
  # while it ran (meant for its own trial children's), and with it another run's finding.
  mkdir -p "$BATS_TEST_TMPDIR/logs"
  planted="$FUZZ_BUILD/crashes/ply-crash-planted-$$"
  rm -f "$planted"
  "$DNF_ROOT/tests/fuzz/run-fuzz.sh" "$FUZZ_BUILD" 4 anime 2>"$BATS_TEST_TMPDIR/run.err" &
  runner=$!
  # The fuzzer has started once its log of this run exists.
  for _ in $(seq 1 600); do
    compgen -G "$FUZZ_BUILD/logs/anime.$runner.log" >/dev/null && break
    sleep 0.1
  done
  compgen -G "$FUZZ_BUILD/logs/anime.$runner.log" >/dev/null
  echo found >"$planted"
  wait "$runner"
  cat "$BATS_TEST_TMPDIR/run.err"
  [ -f "$planted" ]
  rm -f "$planted"
  # A run's own folder for what it writes is gone when it ends.
  [ -z "$(find "$FUZZ_BUILD/crashes" -name '.run-anime-*')" ]
}

@test "fuzz: a run longer than FUZZ_CHUNK_S is several libFuzzer runs, and the summary adds them up" {
  # (The .vdb target's process grows with every input OpenVDB throws on, past -rss_limit_mb in
  # one long run.)
  history="$FUZZ_BUILD/fuzz-history.tsv"
  before=$(wc -l <"$history")
  run env FUZZ_CHUNK_S=2 "$DNF_ROOT/tests/fuzz/run-fuzz.sh" "$FUZZ_BUILD" 5 anime
  echo "$output"
  [ "$status" -eq 0 ]
  # (Another target's campaign may add its lines meanwhile.)
  tail -n +$((before + 1)) "$history" | grep -P '^anime\t' >"$BATS_TEST_TMPDIR/new.tsv"
  cat "$BATS_TEST_TMPDIR/new.tsv"
  [ "$(cut -f1,2,5 "$BATS_TEST_TMPDIR/new.tsv" | tr '\t\n' ' ;')" = "anime 2 ok;anime 2 ok;anime 1 ok;" ]
  sum=$(awk -F'\t' '{s += $3} END {print s}' "$BATS_TEST_TMPDIR/new.tsv")
  line=$(grep '^fuzz-anime ' <<<"$output")
  [ "$(awk '{print $2}' <<<"$line")" = "$sum" ]
  [ "$sum" -gt 0 ]
}

@test "fuzz: a sanitizer error in a trial-read child is a finding, a damaged file's crash or size is an answer" {
  # The trial children's stderr goes to /dev/null, and a file whose trial fails is refused: a
  # memory error or undefined behaviour in code that runs in the child used to read as a refused
  # file ("failed (exit 1)"), hidden from the fuzzer.
  for zygote in "" 1; do
    for kind in overflow signed; do
      run env DNF_FUZZ_NO_ZYGOTE=$zygote "$FUZZ_BUILD/bin/trial-selftest" $kind
      echo "$kind (no zygote: ${zygote:-no}): $output"
      [ "$status" -eq 134 ]
      [[ "$output" == *"not a damaged file"* ]]
    done
    run env DNF_FUZZ_NO_ZYGOTE=$zygote "$FUZZ_BUILD/bin/trial-selftest" overflow
    [[ "$output" == *"ERROR: AddressSanitizer: heap-buffer-overflow"* ]]
    run env DNF_FUZZ_NO_ZYGOTE=$zygote "$FUZZ_BUILD/bin/trial-selftest" signed
    [[ "$output" == *"runtime error: signed integer overflow"* ]]
    # The damaged file's own answers, under the options the HDF5 and .vdb targets run with.
    for options in "" "allocator_may_return_null=1:max_allocation_size_mb=160"; do
      run env DNF_FUZZ_NO_ZYGOTE=$zygote ASAN_OPTIONS=$options "$FUZZ_BUILD/bin/trial-selftest" huge
      [ "$status" -eq 0 ]
      [ "$output" = "answer: failed (exit 1)" ]
    done
    run env DNF_FUZZ_NO_ZYGOTE=$zygote "$FUZZ_BUILD/bin/trial-selftest" crash
    [ "$status" -eq 0 ]
    [ "$output" = "answer: crashed (signal 11)" ]
    run env DNF_FUZZ_NO_ZYGOTE=$zygote "$FUZZ_BUILD/bin/trial-selftest" fine
    [ "$status" -eq 0 ]
    [ "$output" = "answer: (none)" ]
  done
}
