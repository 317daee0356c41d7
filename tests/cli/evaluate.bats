#!/usr/bin/env bats
# evaluate: MMD / COV / 1-NNA between two small sets of .anime sequences.
load helpers

# make_set DIR SCALE...: one 3-frame box sequence per scale (x stretched by SCALE, growing per frame).
make_set() {
  python3 - "$@" <<'PY'
import os, struct, sys
d = sys.argv[1]; os.makedirs(d, exist_ok=True)
faces = [(0,2,1),(0,3,2),(4,5,6),(4,6,7),(0,1,5),(0,5,4),(2,3,7),(2,7,6),(1,2,6),(1,6,5),(0,4,7),(0,7,3)]
for i, s in enumerate(sys.argv[2:]):
    s = float(s)
    v = [(x * s, y, z) for x in (-0.5, 0.5) for y in (-0.4, 0.4) for z in (-0.3, 0.3)]
    v = [v[0], v[4], v[6], v[2], v[1], v[5], v[7], v[3]]
    with open(os.path.join(d, "seq%d.anime" % i), "wb") as out:
        out.write(struct.pack("<3i", 3, 8, 12))
        for p in v: out.write(struct.pack("<3f", *p))
        for f in faces: out.write(struct.pack("<3i", *f))
        for t in (1, 2):
            for p in v: out.write(struct.pack("<3f", 0.1 * t * p[0], 0, 0))
PY
}

@test "evaluate --help exits 0 and names inputs and outputs" {
  run evaluate --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* ]]
  [[ "$output" == *"--generated"* ]]
}

@test "evaluate on two small sets writes every metric, counts and settings" {
  make_set gen 1.0 2.0 3.0
  make_set ref 1.1 2.2 4.0 5.0
  run evaluate --generated gen --reference ref --train gen --points 256 --emd --seed 3 -o metrics.json
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  python3 - metrics.json <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
for k in ("MMD-CD", "COV-CD", "1-NNA-CD", "MMD-EMD", "COV-EMD", "1-NNA-EMD"):
    assert isinstance(m[k], float) and m[k] >= 0, k
assert 0 <= m["COV-CD"] <= 1 and 0 <= m["1-NNA-CD"] <= 1
assert m["points"] == 256 and m["frames"] == 3 and m["seed"] == 3
assert m["counts"] == {"generated": 3, "reference": 4, "train": 3}
assert m["format"] == "dnf.metrics" and "normalization" in m and m["normalization"]["target"] == 0.95
assert len(m["per_sample"]) == 3 and "scale" in m["per_sample"][0]
# The generated set is its own training set: every sample is an exact copy of one.
assert all(p["nearest_train_cd"] == 0.0 for p in m["per_sample"])
assert m["copy_report"]["likely_copies"] == 3
PY
}

@test "identical sets: MMD 0, COV 1; a manifest with --split selects rows" {
  make_set a 1.0 1.5 2.5
  printf 'file\tsplit\na/seq0.anime\ttrain\na/seq1.anime\ttest\na/seq2.anime\ttest\n' >manifest.tsv
  run evaluate --generated a --reference a -o same.json --points 128 --quiet
  [ "$status" -eq 0 ]
  [ "$(json_get same.json '["MMD-CD"]')" = 0.0 ]
  [ "$(json_get same.json '["COV-CD"]')" = 1.0 ]
  run evaluate --generated a --reference manifest.tsv --split test -o split.json --points 128 --quiet
  [ "$status" -eq 0 ]
  [ "$(json_get split.json '["counts"]["reference"]')" = 2 ]
  [ "$(json_get split.json '["references"][0]["name"]')" = seq1 ]
}

@test "evaluate rejects a missing folder and a bad .anime with exit 3, leaving no output" {
  make_set a 1.0
  run evaluate --generated nowhere --reference a -o m.json
  assert_error 3
  [ ! -e m.json ]
  mkdir bad && head -c 30 a/seq0.anime >bad/x.anime
  run evaluate --generated bad --reference a -o m.json
  assert_error 3
  [[ "$output" == *"x.anime"* ]]
  [ ! -e m.json ]
}

@test "evaluate --train-draws without --train is a usage error naming the option, leaving no output" {
  make_set a 1.0
  run evaluate --generated a --reference a --train-draws 5 -o m.json
  assert_error 2
  [[ "$output" == *"--train-draws"* ]]
  [ ! -e m.json ]
}
