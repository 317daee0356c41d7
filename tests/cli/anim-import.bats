#!/usr/bin/env bats
# anim-import: real assets (assimp test models) to mesh sequences.
load helpers

STATS="$BATS_TEST_DIRNAME/anime_stats.py"
FAERIE=$ASSIMP_MODELS/MD2/faerie.md2
WUSON=$ASSIMP_MODELS/X/Testwuson.X

@test "anim-import --help exits 0 and names inputs and outputs" {
  run anim-import --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* ]]
  [[ "$output" == *"--animation"* ]]
  [[ "$output" == *"--list"* ]]
}

@test "anim-import --list shows the MD2 keyframes and the bison's animations" {
  run anim-import --list "$FAERIE"
  [ "$status" -eq 0 ]
  [[ "$output" == *"keyframes: 198"* ]]
  run anim-import --list --json "$WUSON"
  [ "$status" -eq 0 ]
  echo "$output" >list.json
  [ "$(json_get list.json '["animations"][1]["name"]')" = Wuson_Walk ]
  [ "$(json_get list.json '["meshes"][0]["bones"]')" -gt 10 ]
}

@test "anim-import faerie.md2: 198 frames, one topology, welded, moving vertices" {
  run anim-import "$FAERIE" -o faerie.anime
  [ "$status" -eq 0 ]
  [[ "$output" == *"welded"* ]]
  anim-info --json faerie.anime >info.json
  [ "$(json_get info.json '["frames"]')" = 198 ]
  # Welding UV seams: far fewer vertices than the 1962 triangle corners assimp gives.
  [ "$(json_get info.json '["vertices"]')" -lt 1000 ]
  [ "$(json_get info.json '["triangles"]')" -gt 600 ]
  python3 "$STATS" faerie.anime >stats.json
  python3 -c "import json; s = json.load(open('stats.json')); assert s['disp_ratio'] > 0.05, s"
}

@test "anim-import Testwuson.X walk: frames differ and edge lengths stay within a few percent" {
  run anim-import "$WUSON" --animation Wuson_Walk --fps 15 --end 24 -o walk.anime
  [ "$status" -eq 0 ]
  anim-info --json walk.anime >info.json
  [ "$(json_get info.json '["frames"]')" = 24 ]
  python3 "$STATS" walk.anime >stats.json
  cat stats.json
  python3 - stats.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["frames_differ"], s
assert 0.02 < s["disp_ratio"] < 0.6, s
assert s["edge_median"] < 0.02 and s["edge_p95"] < 0.05, s
PY
  # By index, the run: a different sequence.
  anim-import "$WUSON" --animation 0 --end 3 -o run.anime --quiet
  ! cmp -s <(head -c 20000 run.anime) <(head -c 20000 walk.anime)
}

@test "anim-import evaluates glTF morph targets (AnimatedMorphCube)" {
  run anim-import "$ASSIMP_MODELS/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf" --fps 10 -o cube.anime
  [ "$status" -eq 0 ]
  python3 "$STATS" cube.anime >stats.json
  python3 -c "import json; s = json.load(open('stats.json')); assert s['frames'] > 30 and s['disp_ratio'] > 0.1, s"
  anim-info --json cube.anime >info.json
  [ "$(json_get info.json '["topology"]["closed"]')" = True ]
}

@test "anim-import writes HDF5 with source, fps and animation attributes (also to stdout)" {
  run bash -c "anim-import '$WUSON' --animation Wuson_Walk --end 3 -o - --quiet > walk.h5"
  [ "$status" -eq 0 ]
  anim-info --json walk.h5 >info.json
  [ "$(json_get info.json '["attributes"]["animation"]')" = Wuson_Walk ]
  [ "$(json_get info.json '["attributes"]["fps"]')" = 30.0 ]
  [[ "$(json_get info.json '["attributes"]["source"]')" == *Testwuson.X ]]
  [ "$(json_get info.json '["root_attributes"]["format"]')" = dnf.mesh-sequence ]
}

@test "anim-import of an OBJ list: one sequence; a mismatched frame fails with exit 3 naming it" {
  python3 - <<'PY'
# A tetrahedron moving along x in 3 frames, and a frame with a different vertex count.
v = [(0,0,0),(1,0,0),(0,1,0),(0,0,1)]
f = [(1,3,2),(1,2,4),(1,4,3),(2,3,4)]
for k in range(3):
    with open(f"f{k}.obj", "w") as o:
        for p in v: o.write("v %g %g %g\n" % (p[0] + 0.25 * k, p[1], p[2]))
        for t in f: o.write("f %d %d %d\n" % t)
with open("bad.obj", "w") as o:
    for p in v + [(1,1,1)]: o.write("v %g %g %g\n" % p)
    for t in f: o.write("f %d %d %d\n" % t)
PY
  run anim-import f0.obj f1.obj f2.obj -o tet.anime
  [ "$status" -eq 0 ]
  anim-info --json tet.anime >info.json
  [ "$(json_get info.json '["frames"]')" = 3 ]
  [ "$(json_get info.json '["topology"]["closed"]')" = True ]
  [ "$(json_get info.json '["bbox"][2]["min"][0]')" = 0.5 ]
  run anim-import f0.obj f1.obj bad.obj -o broken.anime
  assert_error 3
  [[ "$output" == *"frame 2"* ]]
  [[ "$output" == *"bad.obj"* ]]
  [ ! -e broken.anime ]
}

@test "anim-import rejects missing files, unknown animations and empty ranges with exit 3" {
  run anim-import nothing.md2 -o x.anime
  assert_error 3
  run anim-import "$WUSON" --animation Wuson_Fly -o x.anime
  assert_error 3
  [[ "$output" == *"Wuson_Walk"* ]]
  run anim-import "$FAERIE" --start 500 -o x.anime
  assert_error 3
  [ ! -e x.anime ]
  run anim-import "$FAERIE"
  assert_error 2
}

@test "anim-import warns about open meshes but imports them" {
  run anim-import "$ASSIMP_MODELS/MD2/sydney.md2" --end 2 -o s.anime
  [ "$status" -eq 0 ]
  [[ "$output" == *"warning: the mesh is not closed"* ]]
  [ -f s.anime ]
}
