#!/usr/bin/env bats
# train-motion: the motion diffusion prior on windows of tiny features.
load helpers

FIXTURE="$DNF_BIN/../tests/fixtures/make-features"

@test "train-motion --help names inputs and outputs" {
  run train-motion --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* && "$output" == *"--condition"* && "$output" == *"--reverse"* ]]
}

@test "train-motion trains a tiny prior in seconds (tokens and latent conditions)" {
  "$FIXTURE" shape.h5 motion.h5 3 8
  run train-motion --preset tiny --epochs 3 motion.h5 --shape shape.h5 -o prior.h5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  # 3 sequences x 3 windows of 6 in 8 frames x 2 (reversed)
  [[ "$output" == *"18 windows"* ]]
  run anim-info --json prior.h5
  echo "$output" >info.json
  [ "$(json_get info.json '["format"]')" = dnf.motion-prior ]
  [ "$(json_get info.json '["datasets"]["loss"]["shape"]')" = "[3]" ]
  [ "$(json_get info.json '["datasets"]["model/frame"]["shape"]')" = "[6, 7]" ]
  [ "$(json_get info.json '["datasets"]["condition_mean"]["shape"]')" = "[14]" ]
  run train-motion --preset tiny --epochs 2 --condition latent --reverse false motion.h5 --shape shape.h5 -o latent.h5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [[ "$output" == *"9 windows"* ]]
  run anim-info --json latent.h5
  echo "$output" >info.json
  [ "$(json_get info.json '["datasets"]["condition_mean"]["shape"]')" = "[6]" ]
}

@test "train-motion: sequences shorter than the window exit 3" {
  "$FIXTURE" shape.h5 motion.h5 3 4
  run train-motion --preset tiny motion.h5 --shape shape.h5 -o prior.h5
  assert_error 3
  [[ "$output" == *"window"* ]]
  [ ! -e prior.h5 ]
}

@test "train-motion: a shape-dict lacking a sequence exits 3" {
  "$FIXTURE" shape2.h5 unused.h5 2 8
  "$FIXTURE" shape.h5 motion.h5 3 8
  run train-motion --preset tiny motion.h5 --shape shape2.h5 -o prior.h5
  assert_error 3
  [[ "$output" == *"seq2"* ]]
  [ ! -e prior.h5 ]
}

@test "train-motion without --shape is a usage error" {
  "$FIXTURE" shape.h5 motion.h5 3 8
  run train-motion --preset tiny motion.h5 -o prior.h5
  assert_error 2
}
