#!/usr/bin/env bats
# The README's unix-pipe examples, run exactly as written there.
load helpers

readme_pipes() {
  grep -E '^build/bin/.*\| *build/bin/' "$DNF_ROOT/README.md"
}

@test "the README shows at least two pipelines" {
  [ "$(readme_pipes | wc -l)" -ge 2 ]
}

@test "every README pipeline runs and produces valid output" {
  [ -f "$ASSIMP_MODELS/MD2/faerie.md2" ] || fail "assimp-testmodels is not installed (make deps installs it)"
  while IFS= read -r line; do
    cmd=${line//build\/bin\//$DNF_BIN/}
    run bash -o pipefail -c "$cmd"
    [ "$status" -eq 0 ] || { echo "failed ($status): $line"; echo "$output"; return 1; }
  done < <(readme_pipes)
  # First example: an sdf-samples file for the faerie.
  anim-info --json faerie.sdf.h5 >sdf.json
  [ "$(json_get sdf.json '["format"]')" = dnf.sdf-samples ]
  # Second example ends in anim-info describing the motion samples of 16 frames.
  run bash -o pipefail -c "$(readme_pipes | sed -n 2p | sed "s#build/bin/#$DNF_BIN/#g")"
  [[ "$output" == *"dnf.motion-samples"* ]]
  [[ "$output" == *"points: float32 [16,"* ]]
}
