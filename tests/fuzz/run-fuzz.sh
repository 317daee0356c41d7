#!/usr/bin/env bash
# run-fuzz.sh BUILD SECONDS [TARGET...]: build the fuzz targets (clang-15, ASan + UBSan) into
# BUILD and run each for SECONDS on its corpus: the committed seeds and regression inputs of
# tests/fuzz/corpus/<target>/ plus what earlier runs found (BUILD/corpus/<target>/). SECONDS 0
# only runs every corpus input once (the regression check). Writes BUILD/fuzz-report.json
# (executions, executions per second, corpus size, coverage per target, and each target's total
# over every run in BUILD/fuzz-history.tsv). A crash, leak, timeout or out-of-memory leaves its
# input in BUILD/crashes/ and makes the script exit 1: fix the reader, then add the input to
# tests/fuzz/corpus/<target>/ as a regression case (named regress-*).
# FUZZ_JOBS=N runs N workers per target (libFuzzer -fork), FUZZ_FLAGS adds libFuzzer flags,
# FUZZ_CORPUS replaces tests/fuzz/corpus (the seeds' root), FUZZ_CHUNK_S (300) is the longest one
# libFuzzer process runs (a longer run is several, each a line of the history).
set -euo pipefail
build=$1 seconds=$2
shift 2
root=$(cd "$(dirname "$0")/../.." && pwd)
src=$root/tests/fuzz
cxx=${FUZZ_CXX:-clang++-15} cc=${FUZZ_CC:-clang-15}
command -v "$cxx" >/dev/null || { echo "run-fuzz: $cxx not found (make deps installs clang-15 and libfuzzer-15-dev)" >&2; exit 2; }
targets=("$@")
if [ ${#targets[@]} = 0 ]; then
  for t in "$src"/targets/*.cpp; do targets+=("$(basename "$t" .cpp)"); done
fi
# An unknown target is a usage error, found before anything is built or made.
corpus=${FUZZ_CORPUS:-$src/corpus}
for t in "${targets[@]}"; do
  seeds=$corpus/$t
  [ -d "$seeds" ] || { echo "run-fuzz: no corpus for $t ($seeds)" >&2; exit 2; }
done
# Campaigns started side by side share the build: one configures and builds while the others
# wait (a target started while another run relinks it fails with "Text file busy").
mkdir -p "$build"
(
  flock 9
  if [ ! -f "$build/build.ninja" ]; then
    CC=$cc CXX=$cxx cmake -S "$src" -B "$build" -G Ninja >"$build/configure.log" 2>&1 ||
      { cat "$build/configure.log" >&2; exit 1; }
    rm -f "$build/configure.log"
  fi
  cmake --build "$build" -j "${JOBS:-$(nproc)}" >"$build/build.log" 2>&1 || { tail -n 40 "$build/build.log" >&2; exit 1; }
) 9>"$build/.build-lock" || exit 1

mkdir -p "$build/crashes" "$build/logs"
history=$build/fuzz-history.tsv
[ -f "$history" ] || printf 'target\tseconds\texecutions\texec_per_s\tresult\n' >"$history"
failed=()
for t in "${targets[@]}"; do
  seeds=$corpus/$t
  work=$build/corpus/$t
  mkdir -p "$work"
  log=$build/logs/$t.$$.log  # renamed to $t.log when done (runs in parallel do not mix)
  # What this run writes goes to a folder of its own, moved to BUILD/crashes/ as <target>-* when
  # the run fails: a run that passed, and what it wrote, cannot touch another run's findings.
  found=$build/crashes/.run-$t-$$
  rm -rf "$found" && mkdir -p "$found"
  flags=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 -max_len=65536
         -artifact_prefix="$found/")
  # Targets that reach HDF5 or OpenVDB: their libraries leak on their own error paths (suppressed
  # in lsan.supp), and a leak check after every such input (symbolising it to match the
  # suppressions) costs more than the input. Leaks are then checked once, when the run ends.
  # They also trial-read each input in a child process: a malloc larger than any trial's memory
  # limit (64 MiB + 1100 x 64 KiB) fails there (HDF5 reports it, and the child serves on) instead
  # of ending it; a new child costs more than most inputs.
  asan=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0:quarantine_size_mb=16}
  case "$t" in
    anime|obj|ply|off|checkpoint|preset) ;;
    *) flags+=(-detect_leaks=0)
       [ -n "${ASAN_OPTIONS:-}" ] || asan=detect_leaks=1:allocator_may_return_null=1:max_allocation_size_mb=160:quarantine_size_mb=16 ;;
  esac
  # One libFuzzer process runs at most FUZZ_CHUNK_S seconds (300); a longer run is several in a
  # row on the same corpus. The .vdb target's process grows by about 1.5 KB an input (OpenVDB
  # leaks what it allocated when it throws; suppressed in lsan.supp), which at 2,000 inputs a
  # second passed -rss_limit_mb in about 15 minutes.
  chunk_s=${FUZZ_CHUNK_S:-300}
  left=$seconds total=0 rc=0
  while :; do
    chunk=$left
    [ "$chunk" -le "$chunk_s" ] || chunk=$chunk_s
    run_flags=("${flags[@]}")
    if [ "$seconds" = 0 ]; then
      run_flags+=(-runs=0)
    else
      run_flags+=(-max_total_time="$chunk")
      [ "${FUZZ_JOBS:-1}" -gt 1 ] && run_flags+=(-fork="$FUZZ_JOBS" -ignore_crashes=0)
    fi
    # LD_BIND_NOW and a small quarantine make the readers' trial-parse child cheaper to fork
    # (it then resolves no symbols and copies fewer page tables): about 1.5x the executions.
    LD_BIND_NOW=1 ASAN_OPTIONS=$asan \
      LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$src/lsan.supp:print_suppressions=0} \
      ASAN_SYMBOLIZER_PATH=${ASAN_SYMBOLIZER_PATH:-$(command -v llvm-symbolizer-15 || command -v llvm-symbolizer || true)} \
      "$build/bin/fuzz-$t" "${run_flags[@]}" ${FUZZ_FLAGS:-} "$work" "$seeds" >"$log" 2>&1 || rc=$?
    execs=$( (grep -ao 'stat::number_of_executed_units: *[0-9]*' "$log" || true) | grep -o '[0-9]*$' | tail -1 || true)
    rate=$( (grep -ao 'stat::average_exec_per_sec: *[0-9]*' "$log" || true) | grep -o '[0-9]*$' | tail -1 || true)
    if [ -z "$execs" ]; then  # -fork prints no final stats: the last status line has the counts
      execs=$( (grep -ao '^#[0-9]*' "$log" || true) | tail -1 | tr -d '#')
      rate=$(( ${execs:-0} / (chunk > 0 ? chunk : 1) ))
    fi
    result=ok
    [ "$rc" = 0 ] || result=failed
    printf '%s\t%s\t%s\t%s\t%s\n' "$t" "$chunk" "${execs:-0}" "${rate:-0}" "$result" >>"$history"
    total=$((total + ${execs:-0}))
    left=$((left - chunk))
    [ "$rc" = 0 ] && [ "$left" -gt 0 ] || break
  done
  [ "$rc" = 0 ] || failed+=("$t")
  # Inputs written during a run that passed come from the readers' trial-parse children (a
  # damaged file crashing a child is the reader working): not findings.
  if [ "$rc" != 0 ]; then
    for f in "$found"/*; do
      if [ -e "$f" ]; then mv -f "$f" "$build/crashes/$t-$(basename "$f")"; fi
    done
  fi
  rm -rf "$found"
  [ "$seconds" = 0 ] || rate=$((total / seconds))
  printf 'fuzz-%-15s %8s executions %7s/s  %s\n' "$t" "$total" "${rate:-0}" "$result" >&2
  [ "$rc" = 0 ] || grep -a -m 3 -E 'ERROR|SUMMARY|reader |message ' "$log" >&2 || true
  mv -f "$log" "$build/logs/$t.log"
done

python3 - "$history" "$build/fuzz-report.json" <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
report = {}
for r in rows:
    t = report.setdefault(r["target"], {"runs": 0, "seconds": 0, "executions": 0, "failed_runs": 0})
    t["runs"] += 1
    t["seconds"] += int(r["seconds"])
    t["executions"] += int(r["executions"] or 0)
    t["failed_runs"] += r["result"] != "ok"
    t["last_exec_per_s"] = int(r["exec_per_s"] or 0)
json.dump(report, open(sys.argv[2], "w"), indent=2)
PY
if [ ${#failed[@]} -gt 0 ]; then
  echo "run-fuzz: failed: ${failed[*]} (inputs in $build/crashes/, logs in $build/logs/)" >&2
  exit 1
fi
