#!/usr/bin/env bash
# Runs every benchmark executable (tests/bench/*_bench.cpp) and stores its JSON output in
# build/bench/<name>.json. Benchmarks print JSON on stdout and notes on stderr.
set -eu
build=${1:-build}
mkdir -p "$build/bench"
shopt -s nullglob
benches=("$build"/bench/bin/*_bench)
if [ ${#benches[@]} -eq 0 ]; then
  echo "bench: no benchmarks built"
  exit 0
fi
for b in "${benches[@]}"; do
  name=$(basename "$b")
  echo "bench: $name"
  # The reference harness's workloads: one JSON line per workload.
  out="$build/bench/$name.json"
  [ "$name" = reference_workloads_bench ] && out="$build/bench/reference-workloads.jsonl"
  "$b" >"$out.tmp"
  mv "$out.tmp" "$out"
  echo "bench: wrote $out"
done
