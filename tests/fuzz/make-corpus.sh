#!/usr/bin/env bash
# make-corpus.sh BIN OUT: the fuzz targets' seed corpus, made by the programs in BIN at the
# smallest sizes they accept (small seeds fuzz fast), plus a few hand-written text meshes for
# what our writers never emit (ASCII PLY, OBJ with normals, quads and negative indices). Seeds
# must be accepted by their reader (tests/cli/fuzz.bats checks it).
# OUT/<target>/ gets the seeds; tests/fuzz/corpus/ holds the committed copy.
set -euo pipefail
bin=$1 out=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
for t in anime obj ply off mesh-sequence sdf-samples motion-samples field dictionary prior generated vdb checkpoint preset; do
  mkdir -p "$out/$t"
done
q=(--quiet --seed 1 --threads 1)
tiny=(--preset tiny)

"$bin/synth-animals" "${q[@]}" --out "$tmp/data" --identities 2 --motions 1 --frames 2 --vertices 200 --test-fraction 0 2>/dev/null
"$bin/synth-animals" "${q[@]}" --out "$tmp/data-h5" --identities 1 --motions 1 --frames 2 --vertices 200 --format h5 2>/dev/null
seqs=("$tmp"/data/*.anime)
cp "$tmp"/data-h5/*.h5 "$out/mesh-sequence/synth.h5"
# A tetrahedron, imported as a two-frame sequence and written in every mesh format: small seeds
# make the text and binary parsers' fuzzing fast.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' >"$tmp/in.obj"
for ext in anime h5 obj ply off; do
  "$bin/anim-import" --quiet "$tmp/in.obj" "$tmp/in.obj" -o "$tmp/tet.$ext"
done
cp "$tmp/tet.anime" "$out/anime/"
cp "$tmp/tet.h5" "$out/mesh-sequence/"
for ext in obj ply off; do cp "$tmp/tet.$ext" "$out/$ext/"; done
cat >"$out/obj/features.obj" <<'END'
# normals, texture coordinates, a quad, negative indices, a group
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
vt 0 0
vn 0 0 1
g body
f 1/1/1 2/1/1 3/1/1 4/1/1
f -1 -2 -3
END
cat >"$out/ply/ascii.ply" <<'END'
ply
format ascii 1.0
comment hand-written
element vertex 4
property float x
property float y
property float z
property uchar red
element face 2
property list uchar int vertex_indices
end_header
0 0 0 255
1 0 0 0
0 1 0 0
0 0 1 0
3 0 1 2
4 0 1 2 3
END
cat >"$out/off/quad.off" <<'END'
OFF
# a quad and a triangle
5 2 0
0 0 0
1 0 0
1 1 0
0 1 0
0 0 1
4 0 1 2 3
3 0 1 4
END

"$bin/mesh-sample" "${q[@]}" "${tiny[@]}" "${seqs[0]}" -o "$tmp/a.motion.h5" --points 20 --frames 2
"$bin/mesh-sample" "${q[@]}" "${tiny[@]}" "${seqs[1]}" -o "$tmp/b.motion.h5" --points 20 --frames 2
"$bin/sdf-bake" "${q[@]}" "${tiny[@]}" "${seqs[0]}" -o "$tmp/a.sdf.h5" --resolution 8 --uniform 20 --near 20 --grid "$tmp/a.vdb"
"$bin/sdf-bake" "${q[@]}" "${tiny[@]}" "${seqs[1]}" -o "$tmp/b.sdf.h5" --resolution 8 --uniform 20 --near 20 \
  --grid "$tmp/b.vdb"
cp "$tmp/a.motion.h5" "$out/motion-samples/"
cp "$tmp/a.sdf.h5" "$out/sdf-samples/"
cp "$tmp/a.vdb" "$tmp/b.vdb" "$out/vdb/"

small=(--width 8 --depth 2 --skip-layer 0 --frequencies 1 --code-dim 2 --batch-sequences 2)
"$bin/fit-shape" "${q[@]}" "${tiny[@]}" "${small[@]}" "$tmp"/[ab].sdf.h5 -o "$tmp/shape-field.h5" --epochs 1 \
  --points-per-sequence 16
"$bin/fit-motion" "${q[@]}" "${tiny[@]}" "${small[@]}" "$tmp"/[ab].motion.h5 --shape-field "$tmp/shape-field.h5" \
  -o "$tmp/motion-field.h5" --epochs 1 --points-per-sequence 8
cp "$tmp/shape-field.h5" "$tmp/motion-field.h5" "$out/field/"
# A checkpoint: a long training stopped by SIGTERM writes one and exits 4.
rc=0
timeout --preserve-status -s TERM 3 "$bin/fit-shape" "${q[@]}" "${tiny[@]}" "${small[@]}" "$tmp"/[ab].sdf.h5 -o "$tmp/long.h5" \
  --epochs 10000000 --points-per-sequence 16 --checkpoint "$tmp/shape.ckpt" 2>/dev/null || rc=$?
[ "$rc" = 4 ] || { echo "make-corpus: fit-shape under SIGTERM exited $rc, not 4" >&2; exit 1; }
cp "$tmp/shape.ckpt" "$out/checkpoint/"

dict=(--k 2 --r 1 --epochs 1 --batch-instances 2 --points-per-instance 8)
"$bin/svd-compress" "${q[@]}" "${tiny[@]}" "${dict[@]}" --field "$tmp/shape-field.h5" "$tmp"/[ab].sdf.h5 -o "$tmp/shape-dict.h5"
"$bin/svd-compress" "${q[@]}" "${tiny[@]}" "${dict[@]}" --field "$tmp/motion-field.h5" "$tmp"/[ab].motion.h5 \
  -o "$tmp/motion-dict.h5"
cp "$tmp/shape-dict.h5" "$tmp/motion-dict.h5" "$out/dictionary/"

prior=(--width 8 --blocks 1 --heads 1 --timesteps 4 --epochs 1 --batch 2)
"$bin/train-shape" "${q[@]}" "${tiny[@]}" "${prior[@]}" "$tmp/shape-dict.h5" -o "$tmp/shape-prior.h5"
"$bin/train-motion" "${q[@]}" "${tiny[@]}" "${prior[@]}" --window 2 --jitter-max-step 2 "$tmp/motion-dict.h5" --shape "$tmp/shape-dict.h5" \
  -o "$tmp/motion-prior.h5"
cp "$tmp/shape-prior.h5" "$tmp/motion-prior.h5" "$out/prior/"

"$bin/sample" "${q[@]}" "${tiny[@]}" --shape-prior "$tmp/shape-prior.h5" --motion-prior "$tmp/motion-prior.h5" \
  -o "$tmp/generated.h5" --count 1 --frames 2 --steps 2 --context 1
cp "$tmp/generated.h5" "$out/generated/"

for p in "$(dirname "$0")"/../../pipelines/presets/*.json; do cp "$p" "$out/preset/"; done
echo "make-corpus: $(find "$out" -type f | wc -l) seeds, $(du -sk "$out" | cut -f1) KiB in $out" >&2
