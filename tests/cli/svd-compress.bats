#!/usr/bin/env bats
# svd-compress: SVD dictionaries of tiny shape and motion fields fitted to synth-animals
# sequences; feature shapes, token layout, quality report; bad inputs exit 3 with no output.
load helpers

setup_file() {
  for p in synth-animals sdf-bake mesh-sample fit-shape fit-motion; do command -v $p >/dev/null || return 0; done
  D="$BATS_FILE_TMPDIR/data"
  synth-animals --out "$D" --identities 3 --motions 1 --frames 4 --seed 7 -q
  for a in "$D"/*.anime; do
    sdf-bake "$a" -o "${a%.anime}.sdf.h5" --preset tiny -q
    mesh-sample "$a" -o "${a%.anime}.flow.h5" --preset tiny --frames 4 -q
  done
  fit-shape "$D"/*.sdf.h5 -o "$D/shape.h5" --preset tiny --epochs 10 -q
  fit-motion "$D"/*.flow.h5 --shape-field "$D/shape.h5" -o "$D/motion.h5" --preset tiny --epochs 5 -q
}

need_data() {
  for p in synth-animals sdf-bake mesh-sample fit-shape fit-motion; do
    require_program $p
  done
  D="$BATS_FILE_TMPDIR/data"
  [ -e "$D/motion.h5" ]
}

dataset_shape() {
  anim-info --json "$1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["datasets"][sys.argv[1]]["shape"])' "$2"
}

@test "svd-compress --help says what it reads and writes" {
  run svd-compress --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"*"dnf.shape-field"*"dnf.motion-field"* ]]
  [[ "$output" == *"Writes:"*"dnf.shape-dict"* ]]
  for o in --field --k --r --epochs --lr --residual-init-std --points-per-instance --path --report --resume --preset; do
    [[ "$output" == *"$o"* ]] || { echo "missing $o"; return 1; }
  done
}

@test "svd-compress tiny shape field: features, token layout, quality, in seconds" {
  need_data
  SECONDS=0
  run svd-compress --field "$D/shape.h5" "$D"/*.sdf.h5 -o shape-dict.h5 --preset tiny --report report.json
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [ "$SECONDS" -lt 30 ]
  [[ "$output" == *"energy kept per layer"* && "$output" == *"before"*"after"* ]]
  # How far the fine-tuning moved the coefficients: a positive mean, at most the largest.
  [[ "$output" =~ "coefficients' squared distance from their start: mean "([0-9.e+-]+)", largest "([0-9.e+-]+) ]]
  python3 -c 'import sys; m, l = map(float, sys.argv[1:]); assert 0 < m <= l, (m, l)' "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"
  anim-info --json shape-dict.h5 > info.json
  [ "$(json_get info.json '["format"]')" = dnf.shape-dict ]
  # tiny: code 16, width 64, input 16 + 27 = 43, k 48, r 32 -> [16, 43+32, 80, 80, 21+32, 80, 80, 80, 80, 1+32]
  [ "$(json_get report.json '["token_lengths"]')" = "[16, 75, 80, 80, 53, 80, 80, 80, 80, 33]" ]
  [ "$(dataset_shape shape-dict.h5 features)" = "[3, 657]" ]
  [ "$(dataset_shape shape-dict.h5 codes)" = "[3, 16]" ]
  [ "$(dataset_shape shape-dict.h5 names)" = "[3]" ]
  [ "$(dataset_shape shape-dict.h5 dictionary/layer0/U)" = "[64, 43]" ]
  [ "$(dataset_shape shape-dict.h5 dictionary/layer3/Vt)" = "[21, 64]" ]
  [ "$(dataset_shape shape-dict.h5 dictionary/layer8/Ru)" = "[1, 32]" ]
  [ "$(dataset_shape shape-dict.h5 quality/after)" = "[3]" ]
  [ "$(dataset_shape shape-dict.h5 energy)" = "[9]" ]
  [ "$(json_get report.json '["quality"]["metric"]')" = sdf_l1_clamped ]
  python3 -c 'import json,sys; q=json.load(open(sys.argv[1]))["quality"]; assert 0 < q["after"] < 0.2 and 0 < q["field"] < 0.2, q' report.json
  [ "$(json_get info.json '["attributes"]["config"]["k"]')" = 48 ]
}

@test "svd-compress tiny motion field: features [I, F, D] and shape codes; overrides reach motion_dict" {
  need_data
  run svd-compress --field "$D/motion.h5" "$D"/*.flow.h5 -o motion-dict.h5 --preset tiny --k 16 --epochs 2 --report report.json
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  anim-info --json motion-dict.h5 > info.json
  [ "$(json_get info.json '["format"]')" = dnf.motion-dict ]
  [ "$(json_get info.json '["attributes"]["config"]["k"]')" = 16 ]
  [ "$(json_get info.json '["attributes"]["config"]["loss"]')" = l1 ]
  # code 8; input 16 + 8 + 27 = 51; k 16, r 32 -> [8, 48, 48, 48, 13+32, 48, 48, 48, 48, 3+32]
  [ "$(json_get report.json '["token_lengths"]')" = "[8, 48, 48, 48, 45, 48, 48, 48, 48, 35]" ]
  [ "$(dataset_shape motion-dict.h5 features)" = "[3, 4, 424]" ]
  [ "$(dataset_shape motion-dict.h5 shape_codes)" = "[3, 16]" ]
  [ "$(dataset_shape motion-dict.h5 quality/after)" = "[3, 4]" ]
  [ "$(json_get report.json '["quality"]["metric"]')" = position_l1 ]
  [ "$(json_get report.json '["epochs"]')" = 2 ]
}

@test "svd-compress is deterministic for a seed" {
  need_data
  mkdir a b  # the same command line in both (it is stored in the file)
  (cd a && svd-compress --field "$D/shape.h5" "$D"/*.sdf.h5 -o x.h5 --preset tiny --epochs 2 --seed 4 --threads 1 -q)
  (cd b && svd-compress --field "$D/shape.h5" "$D"/*.sdf.h5 -o x.h5 --preset tiny --epochs 2 --seed 4 --threads 1 -q)
  # Only the HDF5 object timestamps may differ: one byte in each of the ~53 objects.
  [ "$(cmp -l a/x.h5 b/x.h5 | wc -l)" -le 64 ]
}

@test "svd-compress rejects bad inputs with exit 3 and writes nothing" {
  need_data
  a=("$D"/*.sdf.h5)
  run svd-compress --field "${a[0]}" "${a[@]}" -o out.h5 --preset tiny
  assert_error 3
  [[ "$output" == *"not a field file"* ]]
  run svd-compress --field "$D/shape.h5" "$D"/*.flow.h5 -o out.h5 --preset tiny
  assert_error 3
  run svd-compress --field "$D/motion.h5" "$D"/*.sdf.h5 -o out.h5 --preset tiny
  assert_error 3
  echo "not hdf5" > junk.h5
  run svd-compress --field junk.h5 "${a[@]}" -o out.h5 --preset tiny
  assert_error 3
  run svd-compress --field "$D/shape.h5" "${a[0]}" "${a[0]}" -o out.h5 --preset tiny
  assert_error 3
  [[ "$output" == *"appears twice"* ]]
  [ ! -e out.h5 ]
  run svd-compress --field "$D/shape.h5" "${a[@]}" -o out.h5 --preset tiny --k 0
  assert_error 2
  [ ! -e out.h5 ]
}

@test "svd-compress refuses to overwrite without --force" {
  need_data
  touch exists.h5
  run svd-compress --field "$D/shape.h5" "$D"/*.sdf.h5 -o exists.h5 --preset tiny --epochs 1
  [ "$status" -ne 0 ]
  [ ! -s exists.h5 ]
  run svd-compress --field "$D/shape.h5" "$D"/*.sdf.h5 -o exists.h5 --preset tiny --epochs 1 --force -q
  [ "$status" -eq 0 ]
  [ -s exists.h5 ]
}
