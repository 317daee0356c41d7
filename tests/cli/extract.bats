#!/usr/bin/env bats
# extract: features -> .anime, .glb, .vdb through hand-built dictionaries with known fields
# (tests/fixtures/extract-dicts.cpp: octahedra |x|+|y|+|z| = 0.6 and 0.4, moving +0.05 x per frame).
load helpers

FIXTURES="$DNF_BIN/../tests/fixtures"

setup_file() {
  export FIX="$BATS_FILE_TMPDIR/fix"
  mkdir -p "$FIX"
  "$DNF_BIN/../tests/fixtures/extract-dicts" "$FIX/shape.h5" "$FIX/motion.h5" "$FIX/generated.h5" 4 "$FIX/norm.h5"
}

# check_glb FILE FRAMES: the glTF 2.0 binary structure (header, chunks, views, accessors, morph
# targets, animation) checked from the spec with python3.
check_glb() {
  python3 - "$1" "$2" <<'PY'
import json, struct, sys
b = open(sys.argv[1], "rb").read(); frames = int(sys.argv[2])
magic, version, length = struct.unpack_from("<III", b, 0)
assert magic == 0x46546C67 and version == 2 and length == len(b), (hex(magic), version, length, len(b))
jlen, jtype = struct.unpack_from("<II", b, 12)
assert jtype == 0x4E4F534A and jlen % 4 == 0
g = json.loads(b[20:20 + jlen])
blen, btype = struct.unpack_from("<II", b, 20 + jlen)
assert btype == 0x004E4942 and 28 + jlen + blen == len(b) and g["buffers"][0]["byteLength"] == blen
assert g["asset"]["version"] == "2.0"
for v in g["bufferViews"]:
    assert v["byteOffset"] % 4 == 0 and v["byteOffset"] + v["byteLength"] <= blen
size = {"SCALAR": 1, "VEC3": 3}
for a in g["accessors"]:
    assert a["count"] * size[a["type"]] * 4 == g["bufferViews"][a["bufferView"]]["byteLength"]
p = g["meshes"][0]["primitives"][0]
nv = g["accessors"][p["attributes"]["POSITION"]]["count"]
assert len(p["targets"]) == frames - 1
assert all(g["accessors"][t["POSITION"]]["count"] == nv for t in p["targets"])
assert all("min" in g["accessors"][t["POSITION"]] for t in p["targets"])
s = g["animations"][0]["samplers"][0]
assert g["accessors"][s["input"]]["count"] == frames
assert g["accessors"][s["output"]]["count"] == frames * (frames - 1)
assert g["animations"][0]["channels"][0]["target"]["path"] == "weights"
print(nv)
PY
}

@test "extract --help exits 0 and names inputs and outputs" {
  run extract --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* ]]
  [[ "$output" == *"--shape-dict"* ]]
}

@test "extract of generated features writes .anime, .glb, .vdb that anim-info reads" {
  run extract "$FIX/generated.h5" --shape-dict "$FIX/shape.h5" --motion-dict "$FIX/motion.h5" \
    --only big,small --resolution 40 -o out --quiet
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  for n in big small; do
    [ -s out/$n.anime ] && [ -s out/$n.glb ] && [ -s out/$n.vdb ]
  done
  [ "$(head -c 4 out/big.vdb | od -An -tx1 | tr -d ' ')" = "20424456" ]  # OpenVDB magic
  run anim-info --json out/big.anime
  [ "$status" -eq 0 ]
  echo "$output" >info.json
  [ "$(json_get info.json '["frames"]')" = 4 ]
  [ "$(json_get info.json '["topology"]["closed"]')" = True ]
  nv=$(json_get info.json '["vertices"]')
  [ "$(check_glb out/big.glb 4)" = "$nv" ]
  # The shape is the octahedron |x|+|y|+|z| = 0.6 (within a voxel, 2/39), moved 0.05 x per frame.
  python3 - out/big.anime <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
nf, nv, nt = struct.unpack_from("<3i", b, 0)
v0 = struct.unpack_from("<%df" % (3 * nv), b, 12)
off = 12 + 12 * nv + 12 * nt
last = struct.unpack_from("<%df" % (3 * nv), b, off + 12 * nv * (nf - 2))
err = max(abs(abs(v0[3*i]) + abs(v0[3*i+1]) + abs(v0[3*i+2]) - 0.6) for i in range(nv))
assert err < 2 / 39, err
assert all(abs(last[3*i] - 0.15) < 1e-5 and abs(last[3*i+1]) < 1e-6 for i in range(nv))
PY
  [ "$(awk -F'\t' 'NR == 1 {print $1} NR > 1 {print $1}' out/manifest.tsv | tr '\n' ' ')" = "file big.anime small.anime " ]
  [ "$(json_get out/extract.json '["samples"][0]["dense_evaluations"]')" = 64000 ]
}

@test "sparse evaluation matches the dense mesh with fewer evaluations" {
  run extract "$FIX/generated.h5" --shape-dict "$FIX/shape.h5" --motion-dict "$FIX/motion.h5" --only small \
    --resolution 64 --coarse-stride 4 --safety 2 --compare-dense --no-glb --no-vdb -o out --quiet
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [ "$(json_get out/extract.json '["samples"][0]["dense_check"]["same_topology"]')" = True ]
  python3 - out/extract.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["samples"][0]
assert s["dense_check"]["max_vertex_difference"] < 1e-4, s["dense_check"]
assert s["dense_check"]["hausdorff_voxels"] < 0.5, s["dense_check"]
assert s["evaluations"] * 2 < s["dense_evaluations"] == 64 ** 3, s
assert s["frames"] == 4
PY
}

@test "extract --precision bf16 gives the fp32 meshes: values near the surface are computed again in fp32" {
  for p in fp32 bf16; do
    run extract "$FIX/generated.h5" --shape-dict "$FIX/shape.h5" --motion-dict "$FIX/motion.h5" --only big,small \
      --resolution 48 --precision $p --no-glb --no-vdb -o $p --quiet
    [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  done
  python3 - fp32 bf16 <<'PY'
import json, struct, sys
def read(path):
    b = open(path, "rb").read()
    nf, nv, nt = struct.unpack_from("<3i", b, 0)
    return struct.unpack_from("<%df" % (3 * nv), b, 12), struct.unpack_from("<%di" % (3 * nt), b, 12 + 12 * nv)
a, b = sys.argv[1], sys.argv[2]
ra, rb = json.load(open(a + "/extract.json")), json.load(open(b + "/extract.json"))
assert ra["precision"] == "fp32" and ra["recomputed_fp32"] == 0, ra
assert rb["precision"] == "bf16" and 0 < rb["recomputed_fp32"] < rb["evaluations"] / 2, rb
assert ra["evaluations"] == rb["evaluations"]
for n in ("big", "small"):
    (va, fa), (vb, fb) = read(a + "/" + n + ".anime"), read(b + "/" + n + ".anime")
    assert fa == fb, n  # the same triangles
    d = max(abs(x - y) for x, y in zip(va, vb))
    assert d < 1e-5, (n, d)  # float32 round-off of a different batch, not bf16's 1e-3
PY
}

@test "extract --denormalize maps the meshes back with the recorded normalisation" {
  run extract "$FIX/generated.h5" --shape-dict "$FIX/shape.h5" --only big --resolution 32 --no-glb --no-vdb \
    --denormalize "$FIX/norm.h5" -o out --quiet
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  anim-info --json out/big.anime >info.json
  # input = normalised / 2 + (1, 2, 3): the octahedron of radius 0.6 spans 0.3 around (1, 2, 3).
  python3 - info.json <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))["bbox"][0]
for k, c in enumerate((1, 2, 3)):
    assert abs(b["min"][k] - (c - 0.3)) < 0.04 and abs(b["max"][k] - (c + 0.3)) < 0.04, b
PY
}

@test "extract --instances reconstructs the dictionary's training instances, frames as OBJ" {
  run extract --instances --shape-dict "$FIX/shape.h5" --motion-dict "$FIX/motion.h5" --resolution 32 \
    --frames-format obj --no-vdb -o rec --quiet
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [ -s rec/big.anime ] && [ -s rec/small.anime ] && [ -s rec/small.glb ]
  [ "$(ls rec/small/*.obj | wc -l)" -eq 4 ]
  run anim-info --json rec/small/frame003.obj
  [ "$status" -eq 0 ]
}

@test "a field without a zero crossing exits 3 with 'no surface' and writes no file for it" {
  run extract "$FIX/generated.h5" --shape-dict "$FIX/shape.h5" --motion-dict "$FIX/motion.h5" \
    --only empty --resolution 24 -o out
  assert_error 3
  [[ "$output" == *"no surface"* ]]
  [[ "$output" == *"empty"* ]]
  [ ! -e out/empty.anime ] && [ ! -e out/empty.glb ] && [ ! -e out/manifest.tsv ]
}

@test "extract refuses existing outputs without --force and rejects mismatched inputs" {
  extract "$FIX/generated.h5" --shape-dict "$FIX/shape.h5" --only big --resolution 16 -o out --quiet
  [ "$(json_get out/extract.json '["samples"][0]["frames"]')" = 1 ]  # no --motion-dict: the shape only
  run extract "$FIX/generated.h5" --shape-dict "$FIX/shape.h5" --only big --resolution 16 -o out
  [ "$status" -ne 0 ]
  run extract "$FIX/generated.h5" --shape-dict "$FIX/shape.h5" --only big --resolution 16 -o out --force --quiet
  [ "$status" -eq 0 ]
  # A motion dictionary given as the shape dictionary.
  run extract "$FIX/generated.h5" --shape-dict "$FIX/motion.h5" -o bad
  assert_error 3
  run extract --shape-dict "$FIX/shape.h5" -o bad
  assert_error 2
}
