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
  "$b" >"$build/bench/$name.json.tmp"
  mv "$build/bench/$name.json.tmp" "$build/bench/$name.json"
  echo "bench: wrote $build/bench/$name.json"
done
