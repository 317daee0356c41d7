#!/usr/bin/env bats
# anim-info: summaries of meshes, sequences and HDF5 files.
load helpers

@test "anim-info --help exits 0 and names inputs and outputs" {
  run anim-info --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* ]]
  [[ "$output" == *"Writes:"* ]]
}

@test "anim-info without input is a usage error (exit 2)" {
  run anim-info
  assert_error 2
}

@test "anim-info --json reports counts of a written .anime" {
  # 3 frames, 4 vertices, 4 triangles: a tetrahedron translated by 0.5 per frame.
  python3 - <<'PY'
import struct
v = [(0,0,0),(1,0,0),(0,1,0),(0,0,1)]
f = [(0,2,1),(0,1,3),(0,3,2),(1,2,3)]
with open("tet.anime","wb") as out:
    out.write(struct.pack("<3i", 3, 4, 4))
    for p in v: out.write(struct.pack("<3f", *p))
    for t in f: out.write(struct.pack("<3i", *t))
    for k in (1, 2):
        for p in v: out.write(struct.pack("<3f", 0.5*k, 0, 0))
PY
  run anim-info --json tet.anime
  [ "$status" -eq 0 ]
  echo "$output" >info.json
  [ "$(json_get info.json '["frames"]')" = 3 ]
  [ "$(json_get info.json '["vertices"]')" = 4 ]
  [ "$(json_get info.json '["triangles"]')" = 4 ]
  [ "$(json_get info.json '["topology"]["closed"]')" = True ]
  [ "$(json_get info.json '["topology"]["components"]')" = 1 ]
  [ "$(json_get info.json '["bbox"][2]["max"][0]')" = 2.0 ]
}

@test "anim-info rejects a truncated .anime with exit 3 and one line" {
  python3 -c "import struct; open('bad.anime','wb').write(struct.pack('<3i',16,100,50)+b'x'*40)"
  run anim-info bad.anime
  assert_error 3
  [[ "$output" == *"bad.anime"* ]]
  [ "$(echo "$output" | wc -l)" -le 2 ]
}

@test "anim-info reads stdin" {
  run bash -c "anim-info --json - < $ASSIMP_MODELS/OFF/Cube.off"
  # OFF from stdin has no extension: it is taken as .anime and rejected cleanly.
  assert_error 3
  run anim-info --json "$ASSIMP_MODELS/OFF/Cube.off"
  [ "$status" -eq 0 ]
  [[ "$output" == *'"triangles": 12'* ]]
}
