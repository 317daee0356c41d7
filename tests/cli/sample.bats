#!/usr/bin/env bats
# sample: generated features from tiny priors.
load helpers

FIXTURE="$DNF_BIN/../tests/fixtures/make-features"

priors() {
  "$FIXTURE" shape.h5 motion.h5 3 8
  train-shape -q --preset tiny --epochs 2 shape.h5 -o sp.h5
  train-motion -q --preset tiny --epochs 1 motion.h5 --shape shape.h5 -o mp.h5
}

@test "sample --help names inputs and outputs" {
  run sample --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* && "$output" == *"--shape-prior"* && "$output" == *"--context"* ]]
}

@test "sample --frames 18 gives [N, 18, Dm] by out-painting" {
  priors
  run sample --preset tiny --shape-prior sp.h5 --motion-prior mp.h5 --count 3 --frames 18 --steps 5 -o gen.h5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [[ "$output" == *"4 window passes"* ]]
  run anim-info --json gen.h5
  echo "$output" >info.json
  [ "$(json_get info.json '["format"]')" = dnf.generated ]
  [ "$(json_get info.json '["datasets"]["motion_features"]["shape"]')" = "[3, 18, 7]" ]
  [ "$(json_get info.json '["datasets"]["shape_features"]["shape"]')" = "[3, 14]" ]
  [ "$(json_get info.json '["datasets"]["names"]["shape"]')" = "[3]" ]
}

@test "sample is deterministic for a seed and differs across seeds" {
  priors
  mkdir again && cp sp.h5 mp.h5 again/
  sample -q --preset tiny --shape-prior sp.h5 --motion-prior mp.h5 --count 2 --frames 8 --seed 3 --threads 1 -o a.h5
  (cd again && sample -q --preset tiny --shape-prior sp.h5 --motion-prior mp.h5 --count 2 --frames 8 --seed 3 --threads 1 -o a.h5)
  cmp a.h5 again/a.h5  # the command line is part of the file, so same names
  mkdir other && cp sp.h5 mp.h5 other/
  (cd other && sample -q --preset tiny --shape-prior sp.h5 --motion-prior mp.h5 --count 2 --frames 8 --seed 4 --threads 1 -o a.h5)
  run cmp -s a.h5 other/a.h5
  [ "$status" -ne 0 ]
}

@test "sample --shapes animates given shapes, --names picks them" {
  priors
  run sample --preset tiny --shapes shape.h5 --names seq2,seq0 --motion-prior mp.h5 --frames 10 -o gen.h5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  run anim-info --json gen.h5
  echo "$output" >info.json
  [ "$(json_get info.json '["datasets"]["motion_features"]["shape"]')" = "[2, 10, 7]" ]
  run sample --preset tiny --shapes shape.h5 --names nope --motion-prior mp.h5 -o gen2.h5
  assert_error 3
  [[ "$output" == *"nope"* ]]
  [ ! -e gen2.h5 ]
}

@test "sample: bad inputs exit 3 and write nothing" {
  priors
  run sample --preset tiny --shape-prior mp.h5 --motion-prior mp.h5 -o gen.h5
  assert_error 3
  [[ "$output" == *"mp.h5"* ]]
  run sample --preset tiny --shape-prior sp.h5 --motion-prior shape.h5 -o gen.h5
  assert_error 3
  [ ! -e gen.h5 ]
}

@test "sample: a context as long as the window is a usage error" {
  priors
  run sample --preset tiny --shape-prior sp.h5 --motion-prior mp.h5 --frames 12 --context 6 -o gen.h5
  assert_error 2
  [ ! -e gen.h5 ]
}

@test "sample --context-mode: auto follows the prior, clean needs a prior trained for it" {
  priors
  train-motion -q --preset tiny --epochs 1 --context-training 0 motion.h5 --shape shape.h5 -o mp0.h5
  run sample --preset tiny --shapes shape.h5 --motion-prior mp.h5 --frames 10 --steps 5 -o auto.h5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [[ "$output" == *"2 window passes each, clean context"* ]]
  run sample --preset tiny --shapes shape.h5 --motion-prior mp0.h5 --frames 10 --steps 5 -o auto0.h5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [[ "$output" == *"renoise context"* ]]
  run sample --preset tiny --shapes shape.h5 --motion-prior mp.h5 --frames 10 --steps 5 --context-mode renoise -o re.h5
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [[ "$output" == *"renoise context"* ]]
  run sample --preset tiny --shapes shape.h5 --motion-prior mp0.h5 --frames 10 --context-mode clean -o clean0.h5
  assert_error 2
  [[ "$output" == *"mp0.h5"* && "$output" == *"--context-training"* ]]
  [ ! -e clean0.h5 ]
  run sample --preset tiny --shapes shape.h5 --motion-prior mp.h5 --frames 10 --context-mode fresh -o bad.h5
  assert_error 2
  [ ! -e bad.h5 ]
}
