#!/usr/bin/env bats
# mesh-sample: correspondence samples (dnf.motion-samples) and the normalised sequence.
load helpers

# write_box_anime FILE FRAMES [NAN]: a 2 x 1 x 1 box at (5, 5, 5) turning about z, as .anime;
# with NAN set, vertex 3 of the last frame is NaN.
write_box_anime() {
  python3 - "$@" <<'PY'
import math, struct, sys
path, frames = sys.argv[1], int(sys.argv[2])
nan = len(sys.argv) > 3
v = [(x, y, z) for z in (-0.5, 0.5) for y in (-0.5, 0.5) for x in (-1, 1)]
quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
f = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
def frame(k):
    c, s = math.cos(0.2 * k), math.sin(0.2 * k)
    return [(5 + c * x - s * y, 5 + s * x + c * y, 5 + z) for x, y, z in v]
with open(path, "wb") as out:
    out.write(struct.pack("<3i", frames, len(v), len(f)))
    for p in frame(0): out.write(struct.pack("<3f", *p))
    for t in f: out.write(struct.pack("<3i", *t))
    for k in range(1, frames):
        for i, (p, q) in enumerate(zip(frame(k), frame(0))):
            d = [a - b for a, b in zip(p, q)]
            if nan and k == frames - 1 and i == 3: d[0] = float("nan")
            out.write(struct.pack("<3f", *d))
PY
}

@test "mesh-sample --help exits 0 and lists reads, writes and options" {
  run mesh-sample --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* ]]
  [[ "$output" == *"Writes:"* ]]
  for opt in --points --offset-dist --offset-sigma --surface-fraction --frames --frame-stride --pad --mesh-out --preset --seed --threads; do
    [[ "$output" == *"$opt"* ]] || { echo "missing $opt"; return 1; }
  done
}

@test "mesh-sample writes [F, N, 3] points and the normalised sequence" {
  write_box_anime box.anime 6
  run mesh-sample box.anime -o box.motion.h5 --mesh-out box.seq.h5 --frames 6 --points 1000 --seed 3
  [ "$status" -eq 0 ]
  anim-info --json box.motion.h5 >m.json
  [ "$(json_get m.json '["format"]')" = dnf.motion-samples ]
  [ "$(json_get m.json '["datasets"]["points"]["shape"]')" = "[6, 1000, 3]" ]
  [ "$(json_get m.json '["datasets"]["tri_ids"]["shape"]')" = "[1000]" ]
  [ "$(json_get m.json '["datasets"]["tri_ids"]["dtype"]')" = int32 ]
  [ "$(json_get m.json '["datasets"]["bary"]["shape"]')" = "[1000, 3]" ]
  [ "$(json_get m.json '["datasets"]["offsets"]["dtype"]')" = float32 ]
  [ "$(json_get m.json '["attributes"]["seed"]')" = 3 ]
  # Root attributes the format requires (anim-info lists only the standard ones).
  for a in name normalization_translation normalization_scale source_frames; do
    grep -q "$a" box.motion.h5 || { echo "no attribute $a"; return 1; }
  done
  anim-info --json box.seq.h5 >s.json
  [ "$(json_get s.json '["format"]')" = dnf.mesh-sequence ]
  [ "$(json_get s.json '["frames"]')" = 6 ]
  [ "$(json_get s.json '["attributes"]["name"]')" = box ]
  # Frame 0 is centred with its longest side 1.8; translation is the input box centre.
  python3 - <<'PY'
import json
s = json.load(open("s.json"))
b = s["bbox"][0]
side = [hi - lo for lo, hi in zip(b["min"], b["max"])]
assert abs(max(side) - 1.8) < 1e-5, side
assert all(abs(lo + hi) < 1e-5 for lo, hi in zip(b["min"], b["max"])), b
a = s["attributes"]
assert all(abs(t - 5) < 1e-5 for t in a["normalization_translation"]), a
assert abs(a["normalization_scale"] - 0.9) < 1e-6, a
assert a["source_frames"] == [0, 1, 2, 3, 4, 5], a
PY
}

@test "mesh-sample: a short sequence is exit 3 with its frame count, --pad repeats the last frame" {
  write_box_anime short.anime 4
  run mesh-sample short.anime -o out.h5 --frames 16 --points 100
  assert_error 3
  [[ "$output" == *"sequence has 4 frames"* ]]
  [[ "$output" == *"short.anime"* ]]
  [ ! -e out.h5 ]
  run mesh-sample short.anime -o out.h5 --frames 16 --points 100 --pad --mesh-out seq.h5
  [ "$status" -eq 0 ]
  [[ "$output" == *"warning"* ]]
  [ "$(anim-info --json out.h5 | python3 -c 'import json,sys; print(json.load(sys.stdin)["datasets"]["points"]["shape"])')" = "[16, 100, 3]" ]
  anim-info --json seq.h5 >s.json
  [ "$(json_get s.json '["attributes"]["source_frames"][15]')" = 3 ]
}

@test "mesh-sample --frame-stride keeps every n-th frame" {
  write_box_anime box.anime 9
  run mesh-sample box.anime -o out.h5 --frames 0 --frame-stride 4 --points 100 --mesh-out seq.h5
  [ "$status" -eq 0 ]
  anim-info --json seq.h5 >s.json
  [ "$(json_get s.json '["attributes"]["source_frames"]')" = "[0, 4, 8]" ]
}

@test "mesh-sample pipes: '-' for input and output" {
  write_box_anime box.anime 3
  run bash -c "cat box.anime | mesh-sample - -o - --frames 3 --points 200 -q | anim-info --json - > m.json"
  [ "$status" -eq 0 ]
  [ "$(json_get m.json '["format"]')" = dnf.motion-samples ]
  [ "$(json_get m.json '["datasets"]["points"]["shape"]')" = "[3, 200, 3]" ]
}

@test "mesh-sample: a NaN vertex or a bad file is exit 3 and leaves no output" {
  write_box_anime nan.anime 3 nan
  run mesh-sample nan.anime -o out.h5 --frames 3 --points 100 --mesh-out seq.h5
  assert_error 3
  [[ "$output" == *"not finite"* ]]
  [ ! -e out.h5 ] && [ ! -e seq.h5 ]
  python3 -c "import struct; open('bad.anime','wb').write(struct.pack('<3i',16,100,50)+b'x'*40)"
  run mesh-sample bad.anime -o out.h5 --frames 1
  assert_error 3
  [ ! -e out.h5 ]
  echo "not hdf5" >bad.h5
  run mesh-sample bad.h5 -o out.h5 --frames 1
  assert_error 3
  [ ! -e out.h5 ]
  ls -A | grep -v -e nan.anime -e bad.anime -e bad.h5 && return 1 || true
}

@test "mesh-sample refuses to replace an output without --force" {
  write_box_anime box.anime 2
  echo keep >out.h5
  run mesh-sample box.anime -o out.h5 --frames 2 --points 10
  [ "$status" -ne 0 ]
  [ "$(cat out.h5)" = keep ]
  run mesh-sample box.anime -o out.h5 --frames 2 --points 10 --force
  [ "$status" -eq 0 ]
}

@test "mesh-sample on a synth-animals sequence" {
  require_program synth-animals
  run synth-animals --out data --identities 1 --motions 1 --frames 4 --seed 2 -q
  [ "$status" -eq 0 ]
  seq=$(ls data/*.anime | head -1)
  run mesh-sample "$seq" -o m.h5 --frames 4 --preset tiny --mesh-out s.h5
  [ "$status" -eq 0 ]
  [ "$(anim-info --json m.h5 | python3 -c 'import json,sys; print(json.load(sys.stdin)["datasets"]["points"]["shape"])')" = "[4, 2000, 3]" ]
  anim-info --json s.h5 >s.json
  [ "$(json_get s.json '["frames"]')" = 4 ]
}

@test "mesh-sample on faerie.md2 imported by anim-import" {
  require_program anim-import
  run bash -c "anim-import $ASSIMP_MODELS/MD2/faerie.md2 -o - | mesh-sample - -o m.h5 --frames 8 --points 500 -q"
  [ "$status" -eq 0 ]
  [ "$(anim-info --json m.h5 | python3 -c 'import json,sys; print(json.load(sys.stdin)["datasets"]["points"]["shape"])')" = "[8, 500, 3]" ]
}

@test "mesh-sample: same seed gives the same samples for any --threads" {
  write_box_anime box.anime 4
  mesh-sample box.anime -o - --frames 4 --points 20000 --seed 8 --threads 1 -q >t1.h5
  mesh-sample box.anime -o - --frames 4 --points 20000 --seed 8 --threads 2 -q >t2.h5
  mesh-sample box.anime -o - --frames 4 --points 20000 --seed 9 --threads 2 -q >s9.h5
  # The files differ only in HDF5 object timestamps and the command line's thread count (a few
  # bytes); different samples change thousands of bytes of compressed data.
  [ "$(cmp -l t1.h5 t2.h5 | wc -l)" -le 24 ]
  [ "$(cmp -l t2.h5 s9.h5 | wc -l)" -gt 1000 ]
}
