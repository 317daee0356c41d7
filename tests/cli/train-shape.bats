#!/usr/bin/env bats
# train-shape: the shape diffusion prior on tiny features.
load helpers

FIXTURE="$DNF_BIN/../tests/fixtures/make-features"

@test "train-shape --help names inputs and outputs" {
  run train-shape --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* && "$output" == *"Writes:"* && "$output" == *"--weight-decay"* ]]
}

@test "train-shape trains a tiny prior in seconds and stores model, layout and loss" {
  "$FIXTURE" shape.h5 motion.h5 3 8
  run train-shape --preset tiny --epochs 15 shape.h5 -o prior.h5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  run anim-info --json prior.h5
  [ "$status" -eq 0 ]
  echo "$output" >info.json
  [ "$(json_get info.json '["format"]')" = dnf.shape-prior ]
  [ "$(json_get info.json '["datasets"]["loss"]["shape"]')" = "[15]" ]
  [ "$(json_get info.json '["datasets"]["model/position"]["shape"]')" = "[4, 32]" ]
  [ "$(json_get info.json '["datasets"]["feature_mean"]["shape"]')" = "[14]" ]
  [[ "$(json_get info.json '["root_attributes"]["config"]["epochs"]')" = 15 ]]
  [ ! -e prior.h5.ckpt ]
}

@test "train-shape is deterministic for a seed" {
  "$FIXTURE" shape.h5 motion.h5 3 8
  mkdir again && cp shape.h5 again/
  train-shape -q --preset tiny --epochs 3 --threads 1 --seed 5 shape.h5 -o a.h5
  (cd again && train-shape -q --preset tiny --epochs 3 --threads 1 --seed 5 shape.h5 -o a.h5)
  cmp a.h5 again/a.h5  # the command line is part of the file, so same names
}

@test "train-shape rejects a motion-dict with exit 3 and writes nothing" {
  "$FIXTURE" shape.h5 motion.h5 3 8
  run train-shape --preset tiny --epochs 2 motion.h5 -o prior.h5
  assert_error 3
  [[ "$output" == *"motion.h5"* ]]
  [ ! -e prior.h5 ]
}

@test "train-shape rejects a file that is not HDF5 with exit 3" {
  echo nonsense >bad.h5
  run train-shape --preset tiny bad.h5 -o prior.h5
  assert_error 3
  [ ! -e prior.h5 ]
}

@test "train-shape refuses to overwrite without --force" {
  "$FIXTURE" shape.h5 motion.h5 3 8
  echo keep >prior.h5
  run train-shape --preset tiny --epochs 1 shape.h5 -o prior.h5
  [ "$status" -ne 0 ]
  [ "$(cat prior.h5)" = keep ]
}
