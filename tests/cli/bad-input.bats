#!/usr/bin/env bats
# Inputs that are not files: a folder where a program reads a file is bad input (exit 3) with one
# line naming it, and nothing is written (the size of a folder had been read as 2^63 bytes, and the
# allocation failed as "out of memory", exit 1).
load helpers

# check_folder WHAT COMMAND...: COMMAND (where the folder "in.x" stands for a file) exits 3 with
# one error line naming in.x, and leaves no out.* behind.
check_folder() {
  local what=$1
  shift
  run "$@"
  [ "$status" -eq 3 ] || fail "$what: exit $status, expected 3: $output"
  [ "$(grep -c 'error:' <<<"$output")" -eq 1 ] || fail "$what: not one error line: $output"
  [[ "$output" == *"a folder, not a file ("*"in."* ]] || fail "$what: the message does not name the folder: $output"
  [ -z "$(ls -d out* 2>/dev/null)" ] || fail "$what: left $(ls -d out*)"
}

@test "a folder given as an input file: exit 3 naming it, for every program that reads files" {
  require_program anim-info anim-import mesh-sample sdf-bake render fit-shape fit-motion svd-compress train-shape \
    train-motion sample extract
  for ext in anime obj ply off h5 vdb glb json; do mkdir "in.$ext"; done
  check_folder anim-info anim-info in.anime
  check_folder "anim-info --json" anim-info --json in.h5
  check_folder anim-import anim-import in.obj in.obj -o out.anime -q
  check_folder "anim-import glb" anim-import in.glb -o out.anime -q
  check_folder "mesh-sample anime" mesh-sample in.anime -o out.h5 --preset tiny -q
  check_folder "mesh-sample ply" mesh-sample in.ply -o out.h5 --preset tiny -q
  check_folder "sdf-bake off" sdf-bake in.off -o out.h5 --preset tiny -q
  check_folder "render vdb" render in.vdb -o out.png -q
  check_folder fit-shape fit-shape in.h5 -o out.h5 --preset tiny -q
  check_folder fit-motion fit-motion in.h5 --shape-field in.h5 -o out.h5 --preset tiny -q
  check_folder svd-compress svd-compress --field in.h5 in.h5 -o out.h5 --preset tiny -q
  check_folder train-shape train-shape in.h5 -o out.h5 --preset tiny -q
  check_folder train-motion train-motion in.h5 --shape in.h5 -o out.h5 --preset tiny -q
  check_folder sample sample --shape-prior in.h5 --motion-prior in.h5 -o out.h5 --preset tiny -q
  check_folder extract extract in.h5 --shape-dict in.h5 --motion-dict in.h5 -o out --preset tiny -q
  check_folder "a preset" mesh-sample in.anime -o out.h5 --preset "$PWD/in.json" -q
}

@test "pipes and named pipes are read to their end" {
  require_program synth-animals anim-info
  synth-animals --out data --identities 1 --motions 1 --frames 3 -q
  a=$(ls data/*.anime | head -n 1)
  anim-info --json "$a" >direct.json
  run anim-info --json <(cat "$a")
  [ "$status" -eq 0 ] || fail "process substitution: $output"
  [ "$(json_get direct.json '["frames"]')" = "$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["frames"])' "$output")" ]
  mkfifo fifo
  # The writer gives up after 10 s (a reader that never opened the pipe must not hang the test).
  timeout 10 bash -c 'cat "$1" >fifo' _ "$a" &
  run anim-info --json fifo
  wait || true
  [ "$status" -eq 0 ] || fail "named pipe: $output"
}

@test "nan and inf for a floating-point option, and anim-import's --fps and --weld-tolerance out of range: exit 2 naming the option" {
  require_program fit-shape evaluate synth-animals anim-import
  printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >t.obj
  for v in nan inf -inf; do
    run fit-shape in.h5 -o out.h5 --memory "$v" -q
    assert_error 2 && [[ "$output" == *"--memory"* ]] || fail "--memory $v: $output"
    run evaluate --generated a --reference b -o out.json --confidence "$v" -q
    assert_error 2 && [[ "$output" == *"--confidence"* ]] || fail "--confidence $v: $output"
    run synth-animals --out out --test-fraction "$v" -q
    assert_error 2 && [[ "$output" == *"--test-fraction"* ]] || fail "--test-fraction $v: $output"
  done
  for v in 0 -1 nan 1e30; do
    run anim-import t.obj t.obj -o out.anime --fps "$v" -q
    assert_error 2 && [[ "$output" == *"--fps"* ]] || fail "--fps $v: $output"
  done
  for v in -1 1.5 nan; do
    run anim-import t.obj t.obj -o out.anime --weld-tolerance "$v" -q
    assert_error 2 && [[ "$output" == *"--weld-tolerance"* ]] || fail "--weld-tolerance $v: $output"
  done
  [ -z "$(ls -d out* 2>/dev/null)" ] || fail "left $(ls -d out*)"
  run anim-import t.obj t.obj -o out.anime --fps 12.5 --weld-tolerance 0 -q
  [ "$status" -eq 0 ] || fail "valid values refused: $output"
}
