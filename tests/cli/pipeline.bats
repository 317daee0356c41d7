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
# The training-data yardstick: 200 draws of 2 training sequences, scored like the samples.
d = m["train_draws"]
assert d["draws"] == 200 and d["size"] == 2, d
sp = m["spread"]
assert 1 <= sp["distinct_nearest_train"] <= 2 and 1 <= sp["expected_for_training_draws"] <= 2, sp
for name in ("MMD-CD", "COV-CD", "1-NNA-CD", "amplitude_ratio"):
    lo, hi = d[name]["range"]
    assert math.isfinite(d[name]["mean"]) and lo <= d[name]["mean"] <= hi, (name, d[name])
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

@test "make -j2 ablation trains the baselines on the same fields, phase by phase, and prints one table with intervals" {
  # The shared stages are not run again: only the variants' dictionaries and what follows them.
  run make -C "$DNF_ROOT" --no-print-directory -n "$RUN/ablation.md" $MAKEVARS
  [ "$status" -eq 0 ] || fail "$output"
  for stage in sdf-bake mesh-sample fit-shape fit-motion; do
    [[ "$output" != *"/$stage "* ]] || fail "$stage rerun for the ablation: $output"
  done
  [[ "$output" == *"--variant latent"* && "$output" == *"--variant svd"* ]] || fail "$output"
  run make -C "$DNF_ROOT" --no-print-directory -j2 ablation $MAKEVARS JOBS=4
  [ "$status" -eq 0 ] || fail "$output"
  # Under -j2 too, one many-core stage at a time: the dictionaries one after the other, then the
  # priors two at a time on half the cores (before, make started any two: on the real preset
  # both priors then trained on every core, 4-6x slower).
  priors=$(grep -E '/train-(shape|motion) .*/ablation/' <<<"$output") || fail "no baseline prior trained: $output"
  [ "$(wc -l <<<"$priors")" -eq 4 ] || fail "expected the baselines' 4 priors: $priors"
  ! grep -v -- '--threads 2' <<<"$priors" || fail "a prior trained on every core"
  last_dict=$(grep -n '/svd-compress ' <<<"$output" | tail -n 1 | cut -d: -f1)
  first_prior=$(grep -nE '/train-(shape|motion) ' <<<"$output" | head -n 1 | cut -d: -f1)
  [ -n "$last_dict" ] && [ "$last_dict" -lt "$first_prior" ] || fail "a prior started before the last dictionary: $output"
  # Printed and written: markdown with the three rows, CSV with a header and three rows.
  for row in latent dict-no-ft DNF; do
    grep -q "^| $row |" "$RUN/ablation.md" || fail "no row $row: $(cat "$RUN/ablation.md")"
    [[ "$output" == *"| $row |"* ]] || fail "row $row not printed"
  done
  # Beside the runs, the training-data yardstick (evaluate --train-draws): its own last row.
  grep -q "^| training data (200 draws) |" "$RUN/ablation.md" || fail "no yardstick row: $(cat "$RUN/ablation.md")"
  [ "$(wc -l <"$RUN/ablation.csv")" -eq 5 ]
  python3 - "$RUN/ablation.json" <<'PY'
import json, math, sys
t = json.load(open(sys.argv[1]))
rows = {r["name"]: r for r in t["rows"]}
assert set(rows) == {"latent", "dict-no-ft", "DNF", "training data (200 draws)"}, rows.keys()
yard = rows.pop("training data (200 draws)")
assert yard["baseline"] and yard["draws"] == 200 and "reconstruction" not in yard, yard
for m in ("MMD-CD", "COV-CD", "1-NNA-CD"):
    lo, hi = yard["intervals"][m]
    assert lo <= yard["metrics"][m] <= hi, (m, yard)
for name, r in rows.items():
    for m in ("MMD-CD", "COV-CD", "1-NNA-CD"):
        v = r["metrics"][m]
        lo, hi = r["intervals"][m]
        assert math.isfinite(v) and lo <= v <= hi, (name, m, v, lo, hi)
    for kind in ("shape", "motion"):
        q = r["reconstruction"][kind]
        assert math.isfinite(q["after"]) and q["after"] >= 0, (name, kind, q)
    assert 0 <= r["one_component"] <= 1, (name, r)
# latent decodes with the whole code-only field: its error is the field's; no fine-tuning in
# either baseline; each dictionary says which variant it is.
for kind in ("shape", "motion"):
    q = rows["latent"]["reconstruction"][kind]
    assert abs(q["after"] - q["field"]) <= 1e-4 * max(1.0, q["field"]), q
    assert rows["dict-no-ft"]["reconstruction"][kind]["after"] == rows["dict-no-ft"]["reconstruction"][kind]["before"]
    for name, variant in (("latent", "latent"), ("dict-no-ft", "svd"), ("DNF", "dnf")):
        assert rows[name]["reconstruction"][kind]["variant"] == variant, (name, kind)
assert set(t["separated"]) >= {"MMD-CD", "COV-CD", "1-NNA-CD"}, t["separated"].keys()
PY
}

@test "tuning a dictionary's fine-tuning retrains the DNF chain, not the ablation's baselines" {
  [ -s "$RUN/ablation/latent/metrics.json" ] || skip "needs the ablation test's baselines"
  cp -a "$RUN" copy  # the stamps are rewritten even by make -n: leave the run's own alone
  cp "$DNF_ROOT/pipelines/presets/tiny.json" my.json
  run make -C "$DNF_ROOT" -q "$PWD/copy/ablation.md" $MAKEVARS OUT="$PWD/copy" PRESET="$PWD/my.json"
  [ "$status" -eq 0 ] || fail "not up to date with the same settings: $output"
  python3 - my.json <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["shape_dict"]["lr"] *= 0.5
p["motion_dict"]["points_per_instance"] += 1
json.dump(p, open(sys.argv[1], "w"), indent=1)
PY
  run make -C "$DNF_ROOT" --no-print-directory -n "$PWD/copy/ablation.md" $MAKEVARS OUT="$PWD/copy" PRESET="$PWD/my.json"
  [ "$status" -eq 0 ] || fail "$output"
  [ "$(grep -c -- '--variant dnf' <<<"$output")" -eq 2 ] || fail "the DNF dictionaries are not remade: $output"
  [[ "$output" != *"--variant latent"* && "$output" != *"--variant svd"* ]] || fail "a baseline is remade: $output"
  [[ "$output" != *"/ablation/latent/priors"* ]] || fail "$output"
  # k is what the svd baseline reads: changing it remakes that baseline, not the latent one
  # (which keeps every component whatever k is).
  python3 - my.json <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["shape_dict"]["k"] -= 1
json.dump(p, open(sys.argv[1], "w"), indent=1)
PY
  run make -C "$DNF_ROOT" --no-print-directory -n "$PWD/copy/ablation.md" $MAKEVARS OUT="$PWD/copy" PRESET="$PWD/my.json"
  [[ "$output" == *"--variant svd"* ]] || fail "k changed and the svd baseline is not remade: $output"
  [[ "$output" != *"--variant latent"* && "$output" != *"/ablation/latent/priors"* ]] || fail "k changed and the latent baseline is remade: $output"
}

@test "compare-runs rejects a bad row with exit 2 and a missing run with exit 3" {
  run compare-runs latent
  assert_error 2
  [[ "$output" == *"NAME=RUN_DIR"* ]]
  run compare-runs a="$BATS_TEST_TMPDIR/nowhere"
  assert_error 3
  [[ "$output" == *"nowhere"* ]]
}

@test "make animate moves a mesh that is not in the training set, keeping its vertices and faces" {
  # A sequence of the test split (frame 0) and an OBJ from nowhere near the data: an ellipsoid
  # body written here, with its own vertex order.
  test_seq=$(awk -F'\t' 'NR > 1 && $6 == "test" {print $1; exit}' "$RUN/manifest.tsv")
  [ -n "$test_seq" ] || fail "no test sequence in the manifest"
  [ -f "$test_seq" ] || test_seq="$RUN/data/$(basename "$test_seq")"
  python3 - blob.obj <<'PY'
import math, sys
rings, segs = 10, 16
with open(sys.argv[1], "w") as f:
    f.write("v 0 0 0.5\n")
    for i in range(1, rings):
        th = math.pi * i / rings
        for j in range(segs):
            ph = 2 * math.pi * j / segs
            f.write("v %.5f %.5f %.5f\n" % (0.9 * math.sin(th) * math.cos(ph), 0.35 * math.sin(th) * math.sin(ph), 0.5 * math.cos(th)))
    f.write("v 0 0 -0.5\n")
    last = 1 + (rings - 1) * segs + 1
    ring = lambda i, j: 2 + (i - 1) * segs + j % segs
    for j in range(segs):
        f.write("f 1 %d %d\n" % (ring(1, j), ring(1, j + 1)))
        f.write("f %d %d %d\n" % (last, ring(rings - 1, j + 1), ring(rings - 1, j)))
    for i in range(1, rings - 1):
        for j in range(segs):
            f.write("f %d %d %d\n" % (ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)))
            f.write("f %d %d %d\n" % (ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)))
PY
  for mesh in "$test_seq" "$PWD/blob.obj"; do
    name=$(basename "${mesh%.*}")
    run make -C "$DNF_ROOT" --no-print-directory animate MESH="$mesh" RUN="$RUN" PRESET=tiny FRAMES=8 \
      BUILD="$(dirname "$DNF_BIN")"
    [ "$status" -eq 0 ] || fail "$output"
    out="$RUN/animate/$name/animated"
    [[ "$output" == *"animate: $out/"* ]] || fail "$output"
    anime=$(ls "$out"/*.anime | head -n 1)
    [ -s "${anime%.anime}.glb" ] || fail "no .glb in $out"
    python3 - "$mesh" "$anime" "$BATS_TEST_DIRNAME" <<'PY'
import sys
sys.path.insert(0, sys.argv[3])
from anime_stats import read_anime
src, out = sys.argv[1], sys.argv[2]
if src.endswith(".obj"):
    V, F = [], []
    for line in open(src):
        p = line.split()
        if p and p[0] == "v": V.append(tuple(map(float, p[1:4])))
        if p and p[0] == "f": F.append(tuple(int(x.split("/")[0]) - 1 for x in p[1:4]))
    nv, faces, v0 = len(V), [i for f in F for i in f], [c for v in V for c in v]
else:
    _, nv, _, X, faces = read_anime(src)
    v0 = X[0]
nf, onv, _, Y, ofaces = read_anime(out)
assert onv == nv, ("vertices", onv, nv)
assert list(ofaces) == list(faces), "faces differ from the input's"
assert nf == 8, nf
lo = [min(v0[k::3]) for k in range(3)]
hi = [max(v0[k::3]) for k in range(3)]
diag = sum((h - l) ** 2 for h, l in zip(hi, lo)) ** 0.5
# Back in the input's space: frame 0 sits where the input does (within the field's motion at t 0).
c_in = [sum(v0[k::3]) / nv for k in range(3)]
c_out = [sum(Y[0][k::3]) / nv for k in range(3)]
assert max(abs(a - b) for a, b in zip(c_in, c_out)) < 0.25 * diag, (c_in, c_out)
move = max(abs(a - b) for f in range(1, nf) for a, b in zip(Y[f], Y[0]))
assert move > 1e-3 * diag, ("does not move", move, diag)
PY
  done
  # A run folder that is not finished, and no mesh: clear errors, nothing made.
  run make -C "$DNF_ROOT" --no-print-directory animate MESH="$PWD/blob.obj" RUN="$PWD/nowhere" BUILD="$(dirname "$DNF_BIN")"
  [ "$status" -ne 0 ] && [[ "$output" == *"not a finished run"* ]] || fail "$output"
  run make -C "$DNF_ROOT" --no-print-directory animate RUN="$RUN" BUILD="$(dirname "$DNF_BIN")"
  [ "$status" -ne 0 ] && [[ "$output" == *"give MESH="* ]] || fail "$output"
}
