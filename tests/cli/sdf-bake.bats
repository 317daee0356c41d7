#!/usr/bin/env bats
# sdf-bake: signed-distance samples (dnf.sdf-samples) and the optional level set.
load helpers

# write_sphere_anime FILE [NAN]: an icosphere of radius 2 at (1, 2, 3) (2 frames); with NAN, one
# frame-0 coordinate is NaN. Also writes a copy with 6 triangles removed (a hole) as FILE.holed.anime.
write_sphere_anime() {
  python3 - "$@" <<'PY'
import math, struct, sys
path = sys.argv[1]
nan = len(sys.argv) > 2
t = (1 + 5 ** 0.5) / 2
v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
     (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
norm = lambda p: tuple(c / math.sqrt(sum(x * x for x in p)) for c in p)
v = [norm(p) for p in v]
for _ in range(3):
    mid, nf = {}, []
    def m(a, b):
        k = (min(a, b), max(a, b))
        if k not in mid:
            v.append(norm(tuple((x + y) / 2 for x, y in zip(v[a], v[b]))))
            mid[k] = len(v) - 1
        return mid[k]
    for a, b, c in f:
        ab, bc, ca = m(a, b), m(b, c), m(c, a)
        nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
    f = nf
pts = [(1 + 2 * x, 2 + 2 * y, 3 + 2 * z) for x, y, z in v]
def write(name, faces, bad):
    with open(name, "wb") as out:
        out.write(struct.pack("<3i", 2, len(pts), len(faces)))
        for i, p in enumerate(pts):
            out.write(struct.pack("<3f", float("nan") if bad and i == 5 else p[0], p[1], p[2]))
        for tri in faces: out.write(struct.pack("<3i", *tri))
        for p in pts: out.write(struct.pack("<3f", 0.1, 0, 0))
write(path, f, nan)
write(path.replace(".anime", ".holed.anime"), f[6:], False)
PY
}

@test "sdf-bake --help exits 0 and lists reads, writes and options" {
  run sdf-bake --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* ]]
  [[ "$output" == *"Writes:"* ]]
  for opt in --resolution --uniform --near --near-dist --band --grid --preset --seed --threads; do
    [[ "$output" == *"$opt"* ]] || { echo "missing $opt"; return 1; }
  done
}

@test "sdf-bake writes points, sdf and kind; --grid writes a level set" {
  write_sphere_anime ball.anime
  run sdf-bake ball.anime -o ball.sdf.h5 --grid ball.vdb --resolution 32 --uniform 1000 --near 3000 --seed 5
  [ "$status" -eq 0 ]
  anim-info --json ball.sdf.h5 >s.json
  [ "$(json_get s.json '["format"]')" = dnf.sdf-samples ]
  [ "$(json_get s.json '["datasets"]["points"]["shape"]')" = "[4000, 3]" ]
  [ "$(json_get s.json '["datasets"]["sdf"]["shape"]')" = "[4000]" ]
  [ "$(json_get s.json '["datasets"]["kind"]["dtype"]')" = uint8 ]
  [ "$(json_get s.json '["attributes"]["config"]["resolution"]')" = 32 ]
  for a in name normalization_translation normalization_scale resolution; do
    grep -q "$a" ball.sdf.h5 || { echo "no attribute $a"; return 1; }
  done
  # An OpenVDB file (magic number 0x56444220) holding the grid "sdf" with our metadata.
  python3 -c "import struct,sys; d=open('ball.vdb','rb').read(); sys.exit(0 if struct.unpack('<i', d[:4])[0] == 0x56444220 else 1)"
  grep -q "dnf.level-set" ball.vdb
  grep -q "normalization_scale" ball.vdb
}

@test "sdf-bake accepts an open (holed) mesh and says so" {
  # Sign correctness on holed meshes is checked against the repaired shape in geometry_sdf_test.
  write_sphere_anime ball.anime
  run sdf-bake ball.holed.anime -o holed.h5 --resolution 32 --uniform 500 --near 500
  [ "$status" -eq 0 ]
  [[ "$output" == *"not a closed"*"boundary"* ]]
  [ "$(anim-info --json holed.h5 | python3 -c 'import json,sys; print(json.load(sys.stdin)["format"])')" = dnf.sdf-samples ]
  run sdf-bake ball.anime -o closed.h5 --uniform 100 --near 100
  [ "$status" -eq 0 ]
  [[ "$output" != *"not a closed"* ]]
}

@test "sdf-bake pipes: '-' for input and output" {
  write_sphere_anime ball.anime
  run bash -c "cat ball.anime | sdf-bake - -o - --uniform 100 --near 200 -q | anim-info --json - > s.json"
  [ "$status" -eq 0 ]
  [ "$(json_get s.json '["datasets"]["points"]["shape"]')" = "[300, 3]" ]
}

@test "sdf-bake: a NaN vertex or a bad file is exit 3 and leaves no output" {
  write_sphere_anime nan.anime nan
  run sdf-bake nan.anime -o out.h5 --grid out.vdb --uniform 10 --near 10
  assert_error 3
  [[ "$output" == *"not finite"* ]]
  [ ! -e out.h5 ] && [ ! -e out.vdb ]
  head -c 100 nan.anime >cut.anime
  run sdf-bake cut.anime -o out.h5
  assert_error 3
  [[ "$output" == *"cut.anime"* ]]
  [ ! -e out.h5 ]
  run sdf-bake missing.anime -o out.h5
  [ "$status" -ne 0 ]
  [ ! -e out.h5 ]
}

@test "sdf-bake rejects bad option values as usage errors" {
  write_sphere_anime ball.anime
  run sdf-bake ball.anime -o out.h5 --resolution 1
  assert_error 2
  run sdf-bake ball.anime -o out.h5 --uniform 0 --near 0
  assert_error 2
  [ ! -e out.h5 ]
}

@test "sdf-bake on a synth-animals sequence" {
  require_program synth-animals
  run synth-animals --out data --identities 1 --motions 1 --frames 2 --seed 4 -q
  [ "$status" -eq 0 ]
  seq=$(ls data/*.anime | head -1)
  run sdf-bake "$seq" -o s.h5 --preset tiny --grid s.vdb
  [ "$status" -eq 0 ]
  [ "$(anim-info --json s.h5 | python3 -c 'import json,sys; print(json.load(sys.stdin)["datasets"]["sdf"]["shape"])')" = "[4000]" ]
  [ -s s.vdb ]
}

@test "sdf-bake on faerie.md2 piped from anim-import" {
  require_program anim-import
  run bash -c "anim-import $ASSIMP_MODELS/MD2/faerie.md2 -o - | sdf-bake - -o s.h5 --uniform 500 --near 1500 -q"
  [ "$status" -eq 0 ]
  [ "$(anim-info --json s.h5 | python3 -c 'import json,sys; print(json.load(sys.stdin)["datasets"]["points"]["shape"])')" = "[2000, 3]" ]
}

@test "sdf-bake: same seed gives the same samples for any --threads" {
  write_sphere_anime ball.anime
  sdf-bake ball.anime -o - --uniform 4000 --near 12000 --seed 8 --threads 1 -q >t1.h5
  sdf-bake ball.anime -o - --uniform 4000 --near 12000 --seed 8 --threads 2 -q >t2.h5
  sdf-bake ball.anime -o - --uniform 4000 --near 12000 --seed 9 --threads 2 -q >s9.h5
  # The files differ only in HDF5 object timestamps and the command line's thread count (a few
  # bytes); different samples change thousands of bytes of compressed data.
  [ "$(cmp -l t1.h5 t2.h5 | wc -l)" -le 24 ]
  [ "$(cmp -l t2.h5 s9.h5 | wc -l)" -gt 1000 ]
}
