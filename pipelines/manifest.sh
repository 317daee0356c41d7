#!/usr/bin/env bash
# Writes the pipeline's manifest (TSV on stdout) for a data set:
#   pipelines/manifest.sh DIR            DIR/manifest.tsv if present, else every .anime/.h5 in DIR
#   pipelines/manifest.sh FILE...        the given sequence files
# Columns: file (absolute path), name (unique, from the file name), identity, body_plan,
# motion, split (train/test). Without a manifest, the split holds out every 6th sequence in
# name order (about the paper's 700/135), so each animal tends to appear in both splits.
set -euo pipefail

die() { echo "manifest.sh: error: $*" >&2; exit 3; }
[ $# -ge 1 ] || die "no data given (pass a folder or sequence files)"

printf 'file\tname\tidentity\tbody_plan\tmotion\tsplit\n'

if [ $# -eq 1 ] && [ -d "$1" ] && [ -f "$1/manifest.tsv" ]; then
  dir=$(cd "$1" && pwd)
  awk -F'\t' -v dir="$dir" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i
              if (!("file" in col)) { print "manifest.sh: error: no file column (" dir "/manifest.tsv)" > "/dev/stderr"; exit 3 }
              next }
    NF == 0 { next }
    { f = $col["file"]; path = (substr(f, 1, 1) == "/") ? f : dir "/" f
      name = f; sub(/.*\//, "", name); sub(/\.[^.]*$/, "", name)
      printf "%s\t%s\t%s\t%s\t%s\t%s\n", path, name,
        ("identity" in col) ? $col["identity"] : name, ("body_plan" in col) ? $col["body_plan"] : "-",
        ("motion" in col) ? $col["motion"] : "-", ("split" in col) ? $col["split"] : "train" }' "$dir/manifest.tsv"
  exit 0
fi

files=()
for a in "$@"; do
  if [ -d "$a" ]; then
    while IFS= read -r f; do files+=("$f"); done < <(find "$a" -maxdepth 1 -type f \( -name '*.anime' -o -name '*.h5' \) | sort)
  elif [ -f "$a" ]; then
    files+=("$a")
  else
    die "no such file or folder ($a)"
  fi
done
[ ${#files[@]} -gt 0 ] || die "no .anime or .h5 sequences found ($*)"

i=0
for f in "${files[@]}"; do
  path=$(cd "$(dirname "$f")" && pwd)/$(basename "$f")
  name=$(basename "$f"); name=${name%.*}
  split=train; [ $((i % 6)) -eq 5 ] && split=test
  printf '%s\t%s\t%s\t-\t-\t%s\n' "$path" "$name" "${name%%_*}" "$split"
  i=$((i + 1))
done
