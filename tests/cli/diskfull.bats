#!/usr/bin/env bats
# A full disk (a small tmpfs as the output folder) for every program that writes: exit 1 with one
# line naming the output and nothing left there, or (when the output fits) exit 0 with a complete
# file; never a signal, never a damaged file. Needs root (CI runs as root) for mount.
load helpers

setup_file() {
  [ "$(id -u)" = 0 ] || return 0
  require_program synth-animals sdf-bake mesh-sample fit-shape fit-motion svd-compress train-shape train-motion \
    sample extract evaluate render anim-import anim-info
  export F="$BATS_FILE_TMPDIR/fix"
  mkdir -p "$F"
  synth-animals --out "$F/data" --identities 2 --motions 1 --frames 6 --seed 3 -q
  for a in "$F"/data/*.anime; do
    n=$(basename "${a%.anime}")
    sdf-bake "$a" -o "$F/$n.sdf.h5" --preset tiny -q
    mesh-sample "$a" -o "$F/$n.motion.h5" --preset tiny --frames 6 -q
  done
  fit-shape "$F"/*.sdf.h5 -o "$F/shape-field.h5" --preset tiny --epochs 2 -q
  fit-motion "$F"/*.motion.h5 --shape-field "$F/shape-field.h5" -o "$F/motion-field.h5" --preset tiny --epochs 2 -q
  svd-compress --field "$F/shape-field.h5" "$F"/*.sdf.h5 -o "$F/shape-dict.h5" --preset tiny --epochs 1 -q
  svd-compress --field "$F/motion-field.h5" "$F"/*.motion.h5 -o "$F/motion-dict.h5" --preset tiny --epochs 1 -q
  train-shape "$F/shape-dict.h5" -o "$F/shape-prior.h5" --preset tiny --epochs 1 -q
  train-motion "$F/motion-dict.h5" --shape "$F/shape-dict.h5" -o "$F/motion-prior.h5" --preset tiny --epochs 1 -q
  sample --shape-prior "$F/shape-prior.h5" --motion-prior "$F/motion-prior.h5" --count 1 --frames 6 \
    -o "$F/generated.h5" --preset tiny -q
}

setup() {
  WORK=$(mktemp -d "${BATS_TMPDIR:-/tmp}/dnf-bats-XXXXXX")
  cd "$WORK"
  M="$WORK/full"
  mkdir -p "$M"
}

teardown() {
  cd /
  umount "$M" 2>/dev/null || true
  rm -rf "$WORK"
}

# check_full SIZE NAME OUTPUT-IN-M COMMAND...: runs COMMAND with a SIZE tmpfs at $M.
check_full() {
  local size=$1 name=$2 out=$3
  shift 3
  mount -t tmpfs -o size="$size" tmpfs "$M"
  run "$@"
  local left
  left=$(ls -A "$M")
  umount "$M"
  [ "$status" -lt 128 ] || fail "$name ($size): killed by signal $((status - 128)): $output"
  if [ "$status" -eq 0 ]; then
    [ -n "$left" ] || fail "$name ($size): exit 0 but no output"
    return 0
  fi
  [ "$status" -eq 1 ] || fail "$name ($size): exit $status, expected 0 or 1: $output"
  [ "$(grep -c 'error:' <<<"$output")" -eq 1 ] || fail "$name ($size): not one error line: $output"
  [[ "$output" == *"$out"* ]] || fail "$name ($size): the message does not name $out: $output"
  [[ "$output" == *"No space left"* || "$output" == *"cannot"* ]] || fail "$name ($size): $output"
  [ -z "$left" ] || fail "$name ($size): left behind in the output folder: $left"
  FAILED=$((FAILED + 1))
}

@test "every writer on a full disk: exit 1 naming the output and nothing left, or a complete output" {
  skip_unless_root "mount -t tmpfs"
  seq=$(ls "$F"/data/*.anime | head -n 1)
  for size in 8k 64k 1m; do
    FAILED=0
    check_full $size synth-animals "$M/data" synth-animals --out "$M/data" --identities 2 --motions 1 --frames 4 -q
    check_full $size anim-import "$M/f.anime" anim-import "$ASSIMP_MODELS/MD2/faerie.md2" -o "$M/f.anime" -q
    check_full $size mesh-sample "$M/m.h5" mesh-sample "$seq" -o "$M/m.h5" --preset tiny --frames 6 -q
    check_full $size "mesh-sample --mesh-out" "$M/seq.h5" mesh-sample "$seq" -o m2.h5 --mesh-out "$M/seq.h5" --preset tiny --frames 6 -q
    [ "$status" -eq 0 ] || [ ! -e m2.h5 ] || fail "mesh-sample left m2.h5 without its --mesh-out"
    rm -f m2.h5
    check_full $size sdf-bake "$M/s.h5" sdf-bake "$seq" -o "$M/s.h5" --preset tiny -q
    check_full $size "sdf-bake --grid" "$M/g.vdb" sdf-bake "$seq" -o s2.h5 --grid "$M/g.vdb" --preset tiny -q
    [ "$status" -eq 0 ] || [ ! -e s2.h5 ] || fail "sdf-bake left s2.h5 without its --grid"
    rm -f s2.h5
    check_full $size fit-shape "$M/f.h5" fit-shape "$F"/*.sdf.h5 -o "$M/f.h5" --preset tiny --epochs 1 -q
    check_full $size fit-motion "$M/m.h5" fit-motion "$F"/*.motion.h5 --shape-field "$F/shape-field.h5" -o "$M/m.h5" \
      --preset tiny --epochs 1 -q
    check_full $size "svd-compress shape" "$M/d.h5" svd-compress --field "$F/shape-field.h5" "$F"/*.sdf.h5 -o "$M/d.h5" \
      --preset tiny --epochs 1 -q
    check_full $size "svd-compress motion" "$M/d.h5" svd-compress --field "$F/motion-field.h5" "$F"/*.motion.h5 \
      -o "$M/d.h5" --preset tiny --epochs 1 -q
    check_full $size train-shape "$M/p.h5" train-shape "$F/shape-dict.h5" -o "$M/p.h5" --preset tiny --epochs 1 -q
    check_full $size train-motion "$M/p.h5" train-motion "$F/motion-dict.h5" --shape "$F/shape-dict.h5" -o "$M/p.h5" \
      --preset tiny --epochs 1 -q
    check_full $size sample "$M/g.h5" sample --shape-prior "$F/shape-prior.h5" --motion-prior "$F/motion-prior.h5" \
      --count 1 --frames 6 -o "$M/g.h5" --preset tiny -q
    check_full $size extract "$M/gen" extract "$F/generated.h5" --shape-dict "$F/shape-dict.h5" \
      --motion-dict "$F/motion-dict.h5" -o "$M/gen" --preset tiny -q
    check_full $size evaluate "$M/metrics.json" evaluate --generated "$F/data" --reference "$F/data" -o "$M/metrics.json" \
      --preset tiny -q
    check_full $size render "$M/p.png" render "$seq" -o "$M/p.png" --frames 0:6:2 -q
    check_full $size "render --exr" "$M/p.exr" render "$seq" -o p.png --exr "$M/p.exr" --frames 0:6:2 -q
    rm -f p.png
    # The smallest disk must make every program take its failure path.
    if [ $size = 8k ]; then [ "$FAILED" -ge 16 ] || fail "only $FAILED programs failed on an 8 KiB disk"; fi
  done
}

@test "a checkpoint that cannot be written on SIGTERM: exit 1 naming it, no temporary file left" {
  skip_unless_root "mount -t tmpfs"
  mount -t tmpfs -o size=8k tmpfs "$M"
  fit-shape "$F"/*.sdf.h5 -o out.h5 --checkpoint "$M/f.ckpt" --preset tiny --epochs 100000 2>log &
  pid=$!
  wait_for log "fit .*loss"
  kill -TERM $pid
  st=0
  wait $pid || st=$?
  [ "$st" -eq 1 ] || fail "exit $st: $(cat log)"
  grep -q "error: cannot write.*$M/f.ckpt" log || fail "$(cat log)"
  [ -z "$(ls -A "$M")" ] || fail "left: $(ls -A "$M")"
  [ ! -e out.h5 ]
}

@test "stdout that cannot be written is a failure (exit 1), not a success" {
  run bash -c 'anim-info --json "$1" > /dev/full' _ "$(ls "$F"/data/*.anime | head -n 1)"
  assert_error 1
  [[ "$output" == *"stdout"* ]]
}
