#!/usr/bin/env bash
# One task of the per-sequence job array: the sample files of manifest row SLURM_ARRAY_TASK_ID.
# Usage (from submit.sh): sequence-task.sh OUT [make variables...]
set -euo pipefail
out=$1
shift
row=$((SLURM_ARRAY_TASK_ID + 2))
name=$(awk -F'\t' -v r="$row" 'NR == 1 {for (i = 1; i <= NF; i++) c[$i] = i} NR == r {print $c["name"]}' "$out/manifest.tsv")
[ -n "$name" ] || { echo "sequence-task: error: no manifest row $row ($out/manifest.tsv)" >&2; exit 3; }
echo "sequence-task: $name (array task $SLURM_ARRAY_TASK_ID)"
exec make --no-print-directory "$@" "$out/samples/$name.sdf.h5" "$out/samples/$name.motion.h5"
