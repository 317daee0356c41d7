#!/usr/bin/env bats
# The whole pipeline through make with the tiny preset: outputs, incrementality, make -j.
load helpers

# One run for the file: tiny preset, 3 identities x 2 motions x 8 frames, built-in animals.
setup_file() {
  export RUN="$BATS_FILE_TMPDIR/run"
  tiny_run "$RUN"
}

@test "tiny pipeline under make -j2 makes every output" {
  for f in manifest.tsv fields/shape-field.h5 fields/motion-field.h5 dict/shape-dict.h5 dict/motion-dict.h5 \
           priors/shape-prior.h5 priors/motion-prior.h5 generated.h5 generated/manifest.tsv metrics.json preview.png; do
    [ -s "$RUN/$f" ] || { echo "missing $f"; return 1; }
  done
  [ "$(ls "$RUN"/generated/*.glb | wc -l)" -eq 2 ]
  [ "$(ls "$RUN"/generated/*.anime | wc -l)" -eq 2 ]
  run anim-info --json "$(ls "$RUN"/generated/*.anime | head -n 1)"
  [ "$status" -eq 0 ]
  [[ "$output" == *'"frames": 8'* ]]
  # Only train sequences were fitted.
  n_train=$(awk -F'\t' 'NR > 1 && $6 == "train"' "$RUN/manifest.tsv" | wc -l)
  anim-info --json "$RUN/fields/shape-field.h5" >field.json
  [ "$(json_get field.json '["datasets"]["codes"]["shape"][0]')" -eq "$n_train" ]
  # Every metric is there, finite and in its range (a broken evaluation must not pass).
  python3 - "$RUN/metrics.json" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))
assert m["format"] == "dnf.metrics"
for name in ("MMD-CD", "COV-CD", "1-NNA-CD"):
    v = m[name]
    assert isinstance(v, (int, float)) and math.isfinite(v), (name, v)
assert m["MMD-CD"] >= 0, m["MMD-CD"]
assert 0 <= m["COV-CD"] <= 1 and 0 <= m["1-NNA-CD"] <= 1, (m["COV-CD"], m["1-NNA-CD"])
assert m["counts"]["generated"] == 2 and m["counts"]["reference"] >= 1, m["counts"]
PY
}

@test "every file the pipeline wrote matches docs/formats.md (datasets and attributes)" {
  files=$(find "$RUN" -name '*.h5' | sort)
  [ "$(wc -l <<<"$files")" -ge 8 ]
  run python3 "$DNF_ROOT/tests/cli/formats_doc.py" "$DNF_ROOT/docs/formats.md" $files
  [ "$status" -eq 0 ] || fail "$output"
  # The check fails for an undocumented dataset.
  sed 's/| `loss` | float32 | \[epochs\] | mean step loss of each epoch |//' "$DNF_ROOT/docs/formats.md" >formats.md
  run python3 "$DNF_ROOT/tests/cli/formats_doc.py" formats.md "$RUN/fields/shape-field.h5"
  [ "$status" -eq 1 ]
  [[ "$output" == *"dataset loss is not documented"* ]] || fail "$output"
}

@test "a second run has nothing to do" {
  run make -C "$DNF_ROOT" --no-print-directory outputs $MAKEVARS
  [ "$status" -eq 0 ]
  [[ "$output" == *"Nothing to be done for 'outputs'"* ]]
  run make -C "$DNF_ROOT" -q outputs $MAKEVARS
  [ "$status" -eq 0 ]
}

@test "touching one sequence reruns only what depends on it" {
  seq=$(awk -F'\t' 'NR > 1 && $6 == "train" {print $1; exit}' "$RUN/manifest.tsv")
  name=$(basename "${seq%.*}")
  test_seq=$(awk -F'\t' 'NR > 1 && $6 == "test" {print $2; exit}' "$RUN/manifest.tsv")
  touch "$seq"
  run make -C "$DNF_ROOT" --no-print-directory -n outputs $MAKEVARS
  [ "$status" -eq 0 ]
  [[ "$output" == *"samples/$name.sdf.h5"* ]]
  [[ "$output" == *"fit-shape"* ]]
  # Other sequences' samples are not redone.
  [ "$(grep -c 'build/bin/sdf-bake\|/sdf-bake ' <<<"$output")" -eq 1 ]
  [[ "$output" != *"$test_seq.sdf.h5 "* ]]
}

# Last in the file: it changes the run's preset stamps.
@test "changing one preset section reruns only the stages that read it" {
  cp "$DNF_ROOT/pipelines/presets/tiny.json" my.json
  make -C "$DNF_ROOT" --no-print-directory outputs $MAKEVARS >/dev/null 2>&1  # redo what the test above touched
  # The same settings from a file: still up to date.
  run make -C "$DNF_ROOT" -q outputs $MAKEVARS PRESET="$PWD/my.json"
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  python3 - my.json <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["motion_diffusion"]["epochs"] += 1
json.dump(p, open(sys.argv[1], "w"), indent=1)
PY
  run make -C "$DNF_ROOT" --no-print-directory -n outputs $MAKEVARS PRESET="$PWD/my.json"
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  for stage in train-motion sample extract evaluate render; do
    [[ "$output" == *"/$stage "* ]] || { echo "$stage not rerun: $output"; return 1; }
  done
  for stage in sdf-bake mesh-sample fit-shape fit-motion svd-compress train-shape; do
    [[ "$output" != *"/$stage "* ]] || { echo "$stage rerun: $output"; return 1; }
  done
}
