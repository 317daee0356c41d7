#!/usr/bin/env bats
# synth-animals: the built-in data set of animated animals.
load helpers

STATS="$BATS_TEST_DIRNAME/anime_stats.py"

@test "synth-animals --help exits 0 and names what it writes" {
  run synth-animals --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Writes:"* ]]
  [[ "$output" == *"manifest.tsv"* ]]
  [[ "$output" == *"--holdout-identities"* ]]
}

@test "synth-animals 4 identities x 2 motions: 8 closed, manifold, one-component sequences that anim-info reads" {
  run synth-animals --out data --identities 4 --motions 2 --frames 16 --seed 1
  [ "$status" -eq 0 ]
  [ "$(head -1 data/manifest.tsv)" = "$(printf 'file\tidentity\tbody_plan\tmotion\tsplit')" ]
  [ "$(tail -n +2 data/manifest.tsv | wc -l)" -eq 8 ]
  [ "$(ls data/*.anime | wc -l)" -eq 8 ]
  # Whole sequences are held out, and every identity keeps a training sequence.
  [ "$(cut -f5 data/manifest.tsv | grep -c test)" -ge 1 ]
  for id in animal00 animal01 animal02 animal03; do
    grep "^${id}_" data/manifest.tsv | cut -f5 | grep -q train
  done
  tail -n +2 data/manifest.tsv | while IFS=$'\t' read -r file identity plan motion split; do
    [ -f "data/$file" ]
    anim-info --json "data/$file" >info.json
    [ "$(json_get info.json '["frames"]')" = 16 ]
    [ "$(json_get info.json '["topology"]["closed"]')" = True ]
    [ "$(json_get info.json '["topology"]["manifold"]')" = True ]
    [ "$(json_get info.json '["topology"]["oriented"]')" = True ]
    [ "$(json_get info.json '["topology"]["components"]')" = 1 ]
    v=$(json_get info.json '["vertices"]')
    [ "$v" -ge 1000 ] && [ "$v" -le 8000 ]
  done
}

@test "synth-animals vertices move plausibly and edges barely stretch (skinning, not tearing)" {
  synth-animals --out data --identities 4 --motions 2 --frames 16 --seed 1 --quiet
  for f in data/*.anime; do
    python3 "$STATS" "$f" >stats.json
    cat stats.json
    python3 - stats.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert 0.02 < s["disp_ratio"] < 0.5, s
assert s["edge_median"] < 0.05, s
assert s["edge_p95"] < 0.35, s
assert s["frames_differ"], s
PY
  done
}

@test "synth-animals is deterministic: same seed, any thread count, same bytes; another seed differs" {
  synth-animals --out a --identities 3 --motions 2 --frames 6 --seed 7 --threads 1 --quiet
  synth-animals --out b --identities 3 --motions 2 --frames 6 --seed 7 --threads 2 --quiet
  synth-animals --out c --identities 3 --motions 2 --frames 6 --seed 8 --quiet
  for f in a/*; do cmp "$f" "b/$(basename "$f")"; done
  ! cmp -s a/animal00_walk.anime c/animal00_walk.anime
}

@test "synth-animals --holdout-identities puts whole identities in test" {
  run synth-animals --out data --identities 4 --motions 2 --frames 4 --seed 3 --holdout-identities 1 --test-fraction 0
  [ "$status" -eq 0 ]
  # Exactly one identity has only test sequences, the others only train.
  held=$(tail -n +2 data/manifest.tsv | awk -F'\t' '$5 == "test" {print $2}' | sort -u)
  [ "$(echo "$held" | wc -l)" -eq 1 ]
  [ "$(grep -c "	$held	" data/manifest.tsv)" -eq 2 ]
  [ "$(cut -f5 data/manifest.tsv | grep -c test)" -eq 2 ]
}

@test "synth-animals body plans, motion list and h5 output" {
  run synth-animals --out data --identities 2 --frames 4 --body-plans snake,biped --motion-list jump,tailwag --format h5
  [ "$status" -eq 0 ]
  [ "$(cut -f3 data/manifest.tsv | tail -n +2 | sort -u | tr '\n' ' ')" = "biped snake " ]
  [ -f data/animal00_jump.h5 ] && [ -f data/animal01_tailwag.h5 ]
  anim-info --json data/animal01_tailwag.h5 >info.json
  [ "$(json_get info.json '["attributes"]["body_plan"]')" = biped ]
  [ "$(json_get info.json '["attributes"]["motion"]')" = tailwag ]
}

@test "synth-animals refuses to overwrite without --force and rejects bad options" {
  synth-animals --out data --identities 1 --motions 1 --frames 2 --quiet
  cp data/animal00_walk.anime before.anime
  run synth-animals --out data --identities 1 --motions 1 --frames 2 --seed 9
  [ "$status" -ne 0 ]
  [[ "$output" == *"error:"* ]]
  cmp before.anime data/animal00_walk.anime
  run synth-animals --out data --identities 1 --motions 1 --frames 2 --seed 9 --force --quiet
  [ "$status" -eq 0 ]
  run synth-animals --out x --motions 0
  assert_error 2
  run synth-animals --out x --body-plans dog,unicorn
  assert_error 2
  [[ "$output" == *"unicorn"* ]]
  [ ! -e x/manifest.tsv ]
}
