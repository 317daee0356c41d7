#!/usr/bin/env bats
# Data parallel (torch.distributed c10d, Gloo) and bounded memory, for every training program on
# the tiny preset: 2 local ranks give the loss curve and weights of 1 rank with the same global
# batch; micro-batched steps equal whole steps; an interrupted 2-rank run resumes bit-identically;
# a rank that dies ends the others with exit 1 and a message within 60 s.
load helpers

COMPARE="$DNF_BIN/../tests/fixtures/h5-compare"

setup_file() {
  require_program synth-animals sdf-bake mesh-sample fit-shape fit-motion svd-compress train-shape train-motion
  export F="$BATS_FILE_TMPDIR/fix"
  mkdir -p "$F"
  synth-animals --out "$F/data" --identities 3 --motions 1 --frames 8 --seed 5 -q
  for a in "$F"/data/*.anime; do
    n=$(basename "${a%.anime}")
    sdf-bake "$a" -o "$F/$n.sdf.h5" --preset tiny -q
    mesh-sample "$a" -o "$F/$n.motion.h5" --preset tiny --frames 8 -q
  done
  fit-shape "$F"/*.sdf.h5 -o "$F/shape-field.h5" --preset tiny --epochs 3 -q
  fit-motion "$F"/*.motion.h5 --shape-field "$F/shape-field.h5" -o "$F/motion-field.h5" --preset tiny --epochs 3 -q
  svd-compress --field "$F/shape-field.h5" "$F"/*.sdf.h5 -o "$F/shape-dict.h5" --preset tiny --epochs 1 -q
  svd-compress --field "$F/motion-field.h5" "$F"/*.motion.h5 -o "$F/motion-dict.h5" --preset tiny --epochs 1 -q
}

# trainer NAME OUT EXTRA...: the command of one training program on the fixture (tiny, short;
# E=N sets the epochs). Float32 throughout: bfloat16 products depend on the matrix shapes, so only
# float32 can show that splitting a step changes nothing but the summation order.
trainer() {
  local name=$1 out=$2
  shift 2
  case $name in
    fit-shape) echo fit-shape "$F"/*.sdf.h5 -o "$out" --preset tiny --epochs "${E:-4}" --precision fp32 --threads 1 "$@" ;;
    fit-motion) echo fit-motion "$F"/*.motion.h5 --shape-field "$F/shape-field.h5" -o "$out" --preset tiny \
      --epochs "${E:-4}" --precision fp32 --threads 1 "$@" ;;
    svd-compress-shape) echo svd-compress --field "$F/shape-field.h5" "$F"/*.sdf.h5 -o "$out" --preset tiny \
      --epochs "${E:-3}" --precision fp32 --threads 1 "$@" ;;
    svd-compress-motion) echo svd-compress --field "$F/motion-field.h5" "$F"/*.motion.h5 -o "$out" --preset tiny \
      --epochs "${E:-2}" --precision fp32 --threads 1 "$@" ;;
    train-shape) echo train-shape "$F/shape-dict.h5" -o "$out" --preset tiny --epochs "${E:-3}" --threads 1 "$@" ;;
    train-motion) echo train-motion "$F/motion-dict.h5" --shape "$F/shape-dict.h5" -o "$out" --preset tiny \
      --epochs "${E:-2}" --threads 1 "$@" ;;
  esac
}

# Float32 summation order alone moves Adam's weights by up to ~1e-5 of their norm in 4 epochs
# (Adam divides by sqrt(v), so near-zero gradients amplify rounding); a different step (fit-shape
# with one sequence per step instead of all three) moves them by 0.25.
# The attention key biases (self and cross) are left out: it adds the same q.b to every logit of a query, which the
# softmax ignores, so its true gradient is zero and Adam turns pure rounding into steps of lr.
TOL=5e-5
SKIP=/k/bias
TRAINERS="fit-shape fit-motion svd-compress-shape svd-compress-motion train-shape train-motion"

@test "2 ranks (--nproc 2) give the loss curve and weights of 1 rank within 5e-5 relative" {
  for t in $TRAINERS; do
    $(trainer $t one.h5 -q) || fail "$t (1 rank) failed"
    run $(trainer $t two.h5 --nproc 2)
    [ "$status" -eq 0 ] || fail "$t (2 ranks): $output"
    [[ "$output" == *"2 ranks (nproc)"* ]] || fail "$t: no rank count in: $output"
    run "$COMPARE" one.h5 two.h5 "$TOL" "$SKIP"
    [ "$status" -eq 0 ] || fail "$t: $output"
    rm -f one.h5 two.h5
  done
}

@test "micro-batched steps (--chunk) equal whole steps within 5e-5 relative, and --memory picks a split" {
  for t in $TRAINERS; do
    $(trainer $t whole.h5 -q) || fail "$t failed"
    run $(trainer $t parts.h5 --chunk 97)
    [ "$status" -eq 0 ] || fail "$t: $output"
    [[ "$output" == *"micro-batch"*" of at most "* ]] || fail "$t: no chunking line: $output"
    [[ "$output" == *"peak memory"* ]] || fail "$t: no peak memory: $output"
    run "$COMPARE" whole.h5 parts.h5 "$TOL" "$SKIP"
    [ "$status" -eq 0 ] || fail "$t: $output"
    rm -f whole.h5 parts.h5
  done
  # A small budget splits the step by itself.
  run $(trainer fit-motion m.h5 --memory 0.0005)
  [ "$status" -eq 0 ] || fail "$output"
  [[ "$output" =~ in\ [0-9]+\ micro-batches ]] || fail "$output"
}

@test "an interrupted 2-rank run resumes bit-identically to an uninterrupted one" {
  for t in fit-shape train-shape; do
    $(E=400 trainer $t full.h5 --nproc 2 -q) || fail "$t failed"
    $(E=400 trainer $t part.h5 --nproc 2) 2>log &
    pid=$!
    wait_for log "loss"
    kill -TERM $pid
    st=0
    wait $pid || st=$?
    [ "$st" -eq 4 ] || fail "$t: exit $st: $(cat log)"
    [ -e part.h5.ckpt ]
    run $(E=400 trainer $t part.h5 --nproc 2 --resume -q)
    [ "$status" -eq 0 ] || fail "$t resume: $output"
    run "$COMPARE" full.h5 part.h5 0
    [ "$status" -eq 0 ] || fail "$t: not bit-identical: $output"
    rm -f full.h5 part.h5 log
  done
}

@test "a rank that dies ends the other ranks with exit 1 and a message within 60 s" {
  $(E=100000 trainer fit-shape k.h5 --nproc 2) 2>log &
  pid=$!
  wait_for log "loss"
  # The ranks are the launcher's children; kill rank 1.
  victim=$(pgrep -P $pid | sed -n 2p)
  [ -n "$victim" ] || fail "no rank processes under $pid"
  start=$SECONDS
  kill -KILL "$victim"
  st=0
  wait $pid || st=$?
  [ "$st" -eq 1 ] || fail "exit $st: $(cat log)"
  [ $((SECONDS - start)) -le 60 ] || fail "took $((SECONDS - start)) s"
  grep -q "rank 1 of 2 failed" log || fail "$(cat log)"
  [ -z "$(pgrep -P $pid)" ]
  [ ! -e k.h5 ]
}

@test "ranks started torchrun-style find each other; an unreachable master fails within the timeout" {
  port=$((30000 + RANDOM % 20000))
  for r in 0 1; do
    RANK=$r WORLD_SIZE=2 LOCAL_RANK=$r LOCAL_WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=$port \
      $(trainer fit-shape "env$r.h5" -q) &
    pids[$r]=$!
  done
  wait ${pids[0]}
  wait ${pids[1]}
  [ -e env0.h5 ] && [ ! -e env1.h5 ]  # only rank 0 writes
  $(trainer fit-shape one.h5 -q)
  run "$COMPARE" one.h5 env0.h5 1e-5
  [ "$status" -eq 0 ] || fail "$output"
  # A lone rank 1 whose master never comes.
  start=$SECONDS
  RANK=1 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=$((port + 1)) run $(trainer fit-shape x.h5 --dist-timeout 5)
  assert_error 1
  [[ "$output" == *"cannot reach the master"* ]] || fail "$output"
  [ $((SECONDS - start)) -le 60 ]
}
