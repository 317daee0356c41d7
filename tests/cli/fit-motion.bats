#!/usr/bin/env bats
# fit-motion: the motion auto-decoder on mesh-sample correspondences of synth-animals
# sequences, with the shape codes of a fit-shape field (tiny preset).
load helpers

setup_file() {
  command -v synth-animals >/dev/null && command -v sdf-bake >/dev/null && command -v mesh-sample >/dev/null || return 0
  D="$BATS_FILE_TMPDIR/data"
  synth-animals --out "$D" --identities 3 --motions 1 --frames 8 --seed 7 -q
  for a in "$D"/*.anime; do
    sdf-bake "$a" -o "${a%.anime}.sdf.h5" --preset tiny -q
    mesh-sample "$a" -o "${a%.anime}.flow.h5" --preset tiny --frames 8 -q
  done
  fit-shape "$D"/*.sdf.h5 -o "$D/shape.h5" --preset tiny --epochs 5 -q
}

need_data() {
  command -v synth-animals >/dev/null && command -v sdf-bake >/dev/null && command -v mesh-sample >/dev/null ||
    fail "synth-animals, sdf-bake or mesh-sample is not built"
  D="$BATS_FILE_TMPDIR/data"
  [ -e "$D/shape.h5" ]
}

dataset_shape() {
  anim-info --json "$1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["datasets"][sys.argv[1]]["shape"])' "$2"
}

@test "fit-motion --help says what it reads and writes" {
  run fit-motion --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"*"dnf.motion-samples"* ]]
  [[ "$output" == *"--shape-field"* && "$output" == *"--codes-only"* && "$output" == *"--resume"* ]]
}

@test "fit-motion tiny on synth-animals: codes [I, F, L], shape codes, network layout" {
  need_data
  run fit-motion "$D"/*.flow.h5 --shape-field "$D/shape.h5" -o motion.h5 --preset tiny --epochs 20
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  anim-info --json motion.h5 > info.json
  [ "$(json_get info.json '["format"]')" = dnf.motion-field ]
  [ "$(dataset_shape motion.h5 codes)" = "[3, 8, 8]" ]
  [ "$(dataset_shape motion.h5 shape_codes)" = "[3, 16]" ]
  [ "$(dataset_shape motion.h5 loss)" = "[20]" ]
  [ "$(dataset_shape motion.h5 network/layer0/weight_v)" = "[64, 51]" ]   # 16 + 8 + 27
  [ "$(dataset_shape motion.h5 network/layer3/weight_v)" = "[13, 64]" ]   # 64 - 51
  [ "$(dataset_shape motion.h5 network/layer8/weight)" = "[3, 64]" ]
  [ "$(json_get info.json '["root_attributes"]["config"]["loss"]')" = l1 ]
}

@test "fit-motion --codes-only fits motion codes against a frozen field" {
  need_data
  set -- "$D"/*.flow.h5
  fit-motion "$1" "$2" --shape-field "$D/shape.h5" -o field.h5 --preset tiny --epochs 5 -q
  run fit-motion "$3" --codes-only --field field.h5 --shape-field "$D/shape.h5" -o new.h5 --preset tiny --epochs 5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [ "$(dataset_shape new.h5 codes)" = "[1, 8, 8]" ]
}

@test "fit-motion: mismatched shape codes exit 3 with a message and no output" {
  need_data
  set -- "$D"/*.sdf.h5
  # A shape field that lacks the other sequences.
  fit-shape "$1" -o one.h5 --preset tiny --epochs 2 -q
  run fit-motion "$D"/*.flow.h5 --shape-field one.h5 -o out.h5 --preset tiny --epochs 1
  assert_error 3
  [[ "$output" == *"has no shape code"* ]]
  [ ! -e out.h5 ]
  # A motion field trained with 16-value shape codes, used with 8-value ones.
  fit-shape "$D"/*.sdf.h5 -o small.h5 --preset tiny --epochs 2 --code-dim 8 -q
  fit-motion "$D"/*.flow.h5 --shape-field "$D/shape.h5" -o field.h5 --preset tiny --epochs 2 -q
  run fit-motion "$D"/*.flow.h5 --codes-only --field field.h5 --shape-field small.h5 -o out.h5 --preset tiny --epochs 1
  assert_error 3
  [[ "$output" == *"shape codes of size 16"* ]]
  [ ! -e out.h5 ]
}

@test "fit-motion: wrong input formats exit 3" {
  need_data
  run fit-motion "$D"/*.sdf.h5 --shape-field "$D/shape.h5" -o out.h5 --preset tiny --epochs 1
  assert_error 3
  run fit-motion "$D"/*.flow.h5 --shape-field "$D"/animal00_walk.flow.h5 -o out.h5 --preset tiny --epochs 1
  assert_error 3
  [ ! -e out.h5 ]
  run fit-motion "$D"/*.flow.h5 -o out.h5 --preset tiny
  assert_error 2
}

@test "fit-motion output is read by svd-compress" {
  need_data
  require_program svd-compress
  fit-motion "$D"/*.flow.h5 --shape-field "$D/shape.h5" -o motion.h5 --preset tiny --epochs 3 -q
  run svd-compress --field motion.h5 "$D"/*.flow.h5 -o dict.h5 --preset tiny
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
}
