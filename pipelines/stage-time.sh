#!/usr/bin/env bash
# Runs one pipeline stage and, when it succeeds, appends "stage<TAB>target<TAB>seconds" to LOG
# (OUT/logs/stage-times.tsv, shown by the report). stage = the program's file name. Each stage
# appends one short line in a single write, so parallel stages (make -j) do not mix lines.
#   pipelines/stage-time.sh LOG TARGET PROGRAM [ARGS...]
set -euo pipefail
[ $# -ge 3 ] || { echo "stage-time.sh: error: usage: stage-time.sh LOG TARGET PROGRAM [ARGS...]" >&2; exit 2; }
log=$1 target=$2
shift 2
start=$(date +%s.%N)
"$@"
end=$(date +%s.%N)
mkdir -p "$(dirname "$log")"
line=$(LC_ALL=C awk -v s="$start" -v e="$end" -v stage="${1##*/}" -v target="$target" \
  'BEGIN { printf "%s\t%s\t%.3f", stage, target, e - s }')
printf '%s\n' "$line" >>"$log"
