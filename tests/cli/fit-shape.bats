#!/usr/bin/env bats
# fit-shape: the shape auto-decoder on sdf-bake samples of synth-animals sequences (tiny preset).
load helpers

setup_file() {
  command -v synth-animals >/dev/null && command -v sdf-bake >/dev/null || return 0
  D="$BATS_FILE_TMPDIR/data"
  synth-animals --out "$D" --identities 3 --motions 1 --frames 2 --seed 7 -q
  for a in "$D"/*.anime; do
    sdf-bake "$a" -o "${a%.anime}.sdf.h5" --preset tiny -q
  done
}

need_data() {
  require_program synth-animals sdf-bake
  D="$BATS_FILE_TMPDIR/data"
  ls "$D"/*.sdf.h5 >/dev/null
}

# dataset_shape FILE NAME: the shape of a dataset as anim-info prints it, e.g. [3, 16].
dataset_shape() {
  anim-info --json "$1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["datasets"][sys.argv[1]]["shape"])' "$2"
}

@test "fit-shape --help says what it reads and writes" {
  run fit-shape --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"*"dnf.sdf-samples"* ]]
  [[ "$output" == *"--codes-only"* && "$output" == *"--resume"* && "$output" == *"--checkpoint-every"* ]]
}

@test "fit-shape tiny on synth-animals: field layout, codes, names, loss, config" {
  need_data
  run fit-shape "$D"/*.sdf.h5 -o shape.h5 --preset tiny --epochs 30 --seed 3
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  anim-info --json shape.h5 > info.json
  [ "$(json_get info.json '["format"]')" = dnf.shape-field ]
  [ "$(dataset_shape shape.h5 codes)" = "[3, 16]" ]
  [ "$(dataset_shape shape.h5 names)" = "[3]" ]
  [ "$(dataset_shape shape.h5 loss)" = "[30]" ]
  [ "$(dataset_shape shape.h5 network/layer0/weight_v)" = "[64, 43]" ]   # 16 + 3 + 6*4
  [ "$(dataset_shape shape.h5 network/layer3/weight_v)" = "[21, 64]" ]   # 64 - 43
  [ "$(dataset_shape shape.h5 network/layer4/weight_g)" = "[64]" ]
  [ "$(dataset_shape shape.h5 network/layer8/weight)" = "[1, 64]" ]
  [ "$(json_get info.json '["root_attributes"]["config"]["preset"]')" = tiny ]
  [ "$(json_get info.json '["root_attributes"]["config"]["epochs"]')" = 30 ]
  [ ! -e shape.h5.ckpt ]
}

@test "fit-shape --codes-only fits new codes with the network of --field" {
  need_data
  set -- "$D"/*.sdf.h5
  fit-shape "$1" "$2" -o field.h5 --preset tiny --epochs 10 -q
  run fit-shape "$3" --codes-only --field field.h5 -o new.h5 --preset tiny --epochs 10
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [ "$(dataset_shape new.h5 codes)" = "[1, 16]" ]
  run fit-shape "$3" --codes-only -o new2.h5 --preset tiny --epochs 2
  assert_error 2
}

@test "fit-shape: SIGINT/SIGTERM write a checkpoint and exit 4; --resume finishes" {
  need_data
  fit-shape "$D"/*.sdf.h5 -o t.h5 --preset tiny --epochs 100000 2>t.log &
  pid=$!
  wait_for t.log "fit .*loss"
  kill -TERM $pid
  st=0
  wait $pid || st=$?
  [ "$st" -eq 4 ]
  [ -e t.h5.ckpt ]
  fit-shape "$D"/*.sdf.h5 -o s.h5 --preset tiny --epochs 100000 2>s.log &
  pid=$!
  wait_for s.log "fit .*loss"
  kill -INT $pid
  st=0
  wait $pid || st=$?
  [ "$st" -eq 4 ]
  [ -e s.h5.ckpt ]
  [ ! -e s.h5 ]
  # Fewer epochs on resume: finishes the current epoch (if begun) and writes the output.
  run fit-shape "$D"/*.sdf.h5 -o s.h5 --preset tiny --resume --epochs 1
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [ -e s.h5 ]
  [ ! -e s.h5.ckpt ]
}

@test "fit-shape: SIGTERM right at start-up also writes a checkpoint and exits 4" {
  need_data
  fit-shape "$D"/*.sdf.h5 -o u.h5 --preset tiny --epochs 100000 -q &
  pid=$!
  wait_for_signal_handler $pid
  kill -TERM $pid
  st=0
  wait $pid || st=$?
  [ "$st" -eq 4 ] || fail "exit $st"
  [ -e u.h5.ckpt ]
  [ ! -e u.h5 ]
  run fit-shape "$D"/*.sdf.h5 -o u.h5 --preset tiny --epochs 2 --resume
  [ "$status" -eq 0 ] || fail "$output"
}

@test "fit-shape: a damaged checkpoint is refused with exit 3" {
  need_data
  fit-shape "$D"/*.sdf.h5 -o c.h5 --preset tiny --epochs 100000 2>c.log &
  pid=$!
  wait_for c.log "fit .*loss"
  kill -TERM $pid
  wait $pid || true
  [ -e c.h5.ckpt ]
  # 64 bytes flipped in the middle.
  python3 - c.h5.ckpt <<'PY'
import sys
p = sys.argv[1]
b = bytearray(open(p, "rb").read())
m = len(b) // 2
for i in range(m, m + 64):
    b[i] ^= 0xFF
open(p, "wb").write(b)
PY
  run fit-shape "$D"/*.sdf.h5 -o c.h5 --preset tiny --epochs 100000 --resume
  assert_error 3
  [[ "$output" == *"checkpoint damaged"* ]]
  [ ! -e c.h5 ]
  # Truncated (a quota cut it short).
  head -c 1000 c.h5.ckpt > t.ckpt && mv t.ckpt c.h5.ckpt
  run fit-shape "$D"/*.sdf.h5 -o c.h5 --preset tiny --epochs 100000 --resume
  assert_error 3
  [[ "$output" == *"truncated"* ]]
}

@test "fit-shape: bad inputs exit 3 without output; existing output needs --force" {
  need_data
  set -- "$D"/*.sdf.h5
  run fit-shape "$D"/*.anime -o out.h5 --preset tiny --epochs 1
  assert_error 3
  [ ! -e out.h5 ]
  run fit-shape "$1" "$1" -o out.h5 --preset tiny --epochs 1
  assert_error 3
  [[ "$output" == *"appears twice"* ]]
  run fit-shape "$1" -o out.h5 --preset tiny --epochs 1 --width 20
  assert_error 3
  [[ "$output" == *"must exceed"* ]]
  run fit-shape "$1" -o out.h5 --preset tiny --epochs 0
  assert_error 2
  [[ "$output" == *"--epochs 0"*"[1, "* ]]
  run fit-shape "$1" -o out.h5 --preset tiny --threads -1
  assert_error 2
  run fit-shape "$1" -o out.h5 --preset tiny --seed -1
  assert_error 2
  [ ! -e out.h5 ]
  run fit-shape "$1" -o out.h5 --resume --preset tiny --epochs 1
  assert_error 3
  [[ "$output" == *"no checkpoint"* ]]
  fit-shape "$1" -o out.h5 --preset tiny --epochs 1 -q
  run fit-shape "$1" -o out.h5 --preset tiny --epochs 1
  [ "$status" -ne 0 ]
  run fit-shape "$1" -o out.h5 --preset tiny --epochs 1 --force
  [ "$status" -eq 0 ]
}

@test "fit-shape output is read by svd-compress" {
  need_data
  require_program svd-compress
  fit-shape "$D"/*.sdf.h5 -o shape.h5 --preset tiny --epochs 5 -q
  run svd-compress --field shape.h5 "$D"/*.sdf.h5 -o dict.h5 --preset tiny
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
}
