#!/usr/bin/env bats
# report: the run's web page, checked in real clients: the Khronos glTF validator on every .glb,
# Blender importing the animations, headless Chromium opening the page from file:// and seeing
# moving animals; and each check shown to fail on a deliberately broken input.
load helpers

# One tiny pipeline run for the file (as pipeline.bats), report included.
setup_file() {
  export RUN="$BATS_FILE_TMPDIR/run"
  tiny_run "$RUN"
}

PAGE_CHECK="node $DNF_ROOT/tests/cli/report-page.js"
VALIDATE="node $DNF_ROOT/tests/cli/gltf-validate.js"
TAMPER="$DNF_ROOT/tests/cli/glb_tamper.py"

# A fresh copy of the run's report folder to break, in ./page; $first is its first generated model.
copy_report() {
  rm -rf page
  cp -r "$RUN/report" page
  first=$(basename "$(ls page/models/g-*.glb | head -n 1)" .glb)
}

# page_check_fails TEXT [OPTIONS]: the page check of ./page fails (exit 1, not a crash) saying TEXT.
page_check_fails() {
  run $PAGE_CHECK page/index.html "${@:2}"
  [ "$status" -eq 1 ] || { echo "exit $status: $output"; return 1; }
  [[ "$output" == *"$1"* ]] || { echo "no '$1' in: $output"; return 1; }
}

@test "report --help says what it reads and writes, with an example" {
  run report --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"Reads:"* && "$output" == *"Writes:"* && "$output" == *"Example:"* ]]
  [[ "$output" == *"--force"* && "$output" == *"--data"* ]]
}

@test "the pipeline wrote the report and logged every stage's time" {
  [ -s "$RUN/report/index.html" ]
  [ -s "$RUN/report/viewer.js" ]
  n_gen=$(ls "$RUN"/generated/*.glb | wc -l)
  [ "$(ls "$RUN"/report/models/g-*.glb | wc -l)" -eq "$n_gen" ]
  [ "$(ls "$RUN"/report/models/g-*.glb.js | wc -l)" -eq "$n_gen" ]
  [ "$(ls "$RUN"/report/models/t-*.glb | wc -l)" -ge 1 ]
  page="$RUN/report/index.html"
  # Metrics, one curve per training stage, the commands.
  for k in MMD-CD COV-CD 1-NNA-CD "Copy report" fit-shape fit-motion svd-compress train-shape train-motion \
           "--preset tiny" "Preset: <b>tiny</b>"; do
    grep -qF -- "$k" "$page" || { echo "page lacks $k"; return 1; }
  done
  [ "$(grep -o '<polyline class="curve"' "$page" | wc -l)" -ge 6 ]
  [ "$(grep -o 'Quality: code-only field' "$page" | wc -l)" -eq 2 ]
  # Only relative references in the page.
  run grep -oE '(src|href)="[^"#]*"' "$page"
  [[ "$output" != *'="/'* && "$output" != *'file:'* && "$output" != *'http'* ]] || { echo "$output"; return 1; }
  # stage<TAB>target<TAB>seconds for every stage.
  times="$RUN/logs/stage-times.tsv"
  for stage in synth-animals manifest.sh sdf-bake mesh-sample fit-shape fit-motion svd-compress train-shape \
               train-motion sample extract evaluate render report; do
    grep -qP "^$stage\t[^\t]+\t[0-9]+\.[0-9]{3}$" "$times" || { echo "no time for $stage"; cat "$times"; return 1; }
  done
  [ "$(grep -c $'^svd-compress\t' "$times")" -eq 2 ]
  grep -q '<section id="times">' "$page"
  grep -qF 'priors/motion-prior.h5</code>' "$page"
}

@test "report on a copied run folder: relative paths, --data, --force, no overwrite" {
  mkdir moved
  cp -r "$RUN"/{generated,fields,dict,priors,metrics.json,logs} moved/
  # The manifest's absolute paths are gone on another machine: --data finds the sequences by name.
  sed "s|$RUN/data/|/cluster/scratch/data/|" "$RUN/manifest.tsv" >moved/manifest.tsv
  run report moved --quiet
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  grep -q 'training sequence(s) of manifest.tsv not found' moved/report/index.html
  [ -z "$(ls moved/report/models/t-* 2>/dev/null)" ]
  run report moved -o moved/report --data "$RUN/data" --quiet
  [ "$status" -eq 1 ]
  [[ "$output" == *"report: error: output exists"*"moved/report"* ]]
  run report moved -o moved/report --data "$RUN/data" --force --quiet
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [ "$(ls moved/report/models/t-*.glb | wc -l)" -ge 1 ]
  run grep -c 'not found' moved/report/index.html
  [ "$output" = 0 ]
  [ -z "$(ls -d moved/report.* 2>/dev/null)" ]
}

@test "missing optional inputs give a page that says so" {
  mkdir early
  cp -r "$RUN"/{fields,manifest.tsv,data} early/
  run report early -o early-report
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [[ "$output" == *"note(s) on missing inputs"* ]]
  for k in "No metrics.json" "No generated/manifest.tsv yet" "No logs/stage-times.tsv"; do
    grep -qF "$k" early-report/index.html || { echo "page lacks: $k"; return 1; }
  done
  grep -q 'fit-shape' early-report/index.html
}

@test "bad input: one error line, exit 2 or 3, nothing written" {
  run report "$RUN" -o "$RUN"
  assert_error 2
  run report "$RUN" -o out --fps 0
  assert_error 2
  run report nowhere -o out
  assert_error 3
  [[ "$output" == *"(nowhere)"* ]]
  mkdir empty
  run report empty -o out
  assert_error 3
  mkdir broken
  cp -r "$RUN"/{generated,manifest.tsv,data} broken/
  echo '{"format": "dnf.metrics", "MMD-CD": ' >broken/metrics.json
  run report broken -o out
  assert_error 3
  [[ "$output" == *"not valid JSON (broken/metrics.json)"* ]]
  rm broken/metrics.json
  glb=$(ls broken/generated/*.glb | head -n 1)
  head -c 100 "$RUN/generated/$(basename "$glb")" >"$glb"
  run report broken -o out
  assert_error 3
  [[ "$output" == *"$glb"* ]]
  [ "$(echo "$output" | wc -l)" -eq 1 ]
  [ ! -e out ]
  [ -z "$(ls -d out.* 2>/dev/null)" ]
  mkdir mine
  echo keep >mine/notes.txt
  run report "$RUN" -o mine --force
  assert_error 1
  [ "$(cat mine/notes.txt)" = keep ]
}

@test "every .glb of the run and of the report passes the Khronos glTF validator" {
  run $VALIDATE "$RUN"/generated/*.glb "$RUN"/report/models/*.glb
  [ "$status" -eq 0 ] || { echo "$output"; return 1; }
  [ "$(grep -c ': 0 errors, 0 warnings' <<<"$output")" -eq "$(ls "$RUN"/generated/*.glb "$RUN"/report/models/*.glb | wc -l)" ]
  # The validator does see a broken file.
  copy_report
  python3 "$TAMPER" minmax page "$first"
  run $VALIDATE "page/models/$first.glb"
  [ "$status" -eq 1 ]
  [[ "$output" == *"ACCESSOR_MAX_MISMATCH"* ]]
}

# blender_check FILE: imports a .glb with Blender's glTF importer and prints
# "<shape keys> <first frame> <last frame>" of its one mesh.
blender_check() {
  GLB="$1" blender -b --factory-startup --python-exit-code 1 --python-expr "$(cat <<'PY'
import os, sys
import numpy
numpy.bool = bool  # Debian's Blender 3.4 importer still uses np.bool, gone in numpy 1.24
import bpy
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=os.environ["GLB"])
meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
assert len(meshes) == 1, [o.name for o in bpy.context.scene.objects]
keys = meshes[0].data.shape_keys
action = keys.animation_data.action if keys and keys.animation_data else None
assert action is not None, "no shape-key animation"
start, end = action.frame_range
# Shape key k (frame k of the sequence) is fully on at the k-th keyframe and nowhere else.
step = (end - start) / (len(keys.key_blocks) - 1)
for k, block in enumerate(keys.key_blocks[1:], start=1):
    curve = action.fcurves.find('key_blocks["%s"].value' % block.name)
    on = [p.co[0] for p in curve.keyframe_points if p.co[1] > 0.5]
    assert len(on) == 1 and abs(on[0] - (start + k * step)) < 1e-3, (block.name, on)
print("BLENDER", len(keys.key_blocks), round(start, 3), round(end, 3), bpy.context.scene.render.fps)
PY
)" 2>&1 | tee blender.log | grep '^BLENDER' | cut -d' ' -f2-
}

@test "Blender imports the .glb: one shape key per frame and the animation's frame range" {
  for glb in "$(ls "$RUN"/generated/*.glb | head -n 1)" "$(ls "$RUN"/report/models/t-*.glb | head -n 1)"; do
    read -r frames duration < <(python3 - "$glb" <<'PY'
import json, struct, sys
b = open(sys.argv[1], "rb").read()
g = json.loads(b[20:20 + struct.unpack_from("<I", b, 12)[0]])
a = g["accessors"][g["animations"][0]["samplers"][0]["input"]]
print(a["count"], a["max"][0])
PY
)
    result=$(blender_check "$glb") || true
    [ -n "$result" ] || { echo "Blender failed on $glb:"; tail -n 20 blender.log; return 1; }
    read -r keys start end fps <<<"$result"
    # Basis (frame 0) + one key per later frame; keyframes at seconds x scene fps, from frame 0.
    [ "$keys" -eq "$frames" ] || { echo "$glb: $keys shape keys for $frames frames"; return 1; }
    python3 -c "import sys; s, e, d, f = map(float, sys.argv[1:]); assert abs(s) < 1e-3 and abs(e - d * f) < 1e-2, (s, e, d * f)" \
      "$start" "$end" "$duration" "$fps"
  done
  # And it notices a broken file.
  copy_report
  python3 "$TAMPER" truncate page "$first"
  [ -z "$(blender_check "page/models/$first.glb")" ]
}

@test "Chromium opens the page from file:// and every cell shows a moving animal" {
  run $PAGE_CHECK "$RUN/report/index.html" --screenshot page.png
  echo "$output"
  [ "$status" -eq 0 ]
  [ "$(grep -c '^cell ' <<<"$output")" -eq "$(grep -o 'data-model=' "$RUN/report/index.html" | wc -l)" ]
  [ "$(head -c 8 page.png | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]
}

@test "the page check fails on a missing or broken model, and without the viewer" {
  copy_report
  rm "page/models/$first.glb.js"
  page_check_fails "model script did not load"
  [[ "$output" == *"FAIL: console error"*"ERR_FILE_NOT_FOUND"* ]]
  for broken in "truncate:$first: cannot read the .glb" "frozen:FAIL: the animal of cell $first does not move" \
                "invisible:FAIL: cell $first shows no animal"; do
    copy_report
    python3 "$TAMPER" "${broken%%:*}" page "$first"
    page_check_fails "${broken#*:}"
  done
  [ "$(grep -c '^FAIL' <<<"$output")" -eq 1 ]  # the other cells still pass
  copy_report
  rm page/viewer.js
  page_check_fails "the viewer did not start" --timeout 10
}
