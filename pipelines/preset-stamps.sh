#!/bin/sh
# preset-stamps.sh PRESET.json DIR SECTION...: writes DIR/SECTION.json, one preset section
# each, rewriting a file only when its section changed, so make reruns exactly the stages whose
# settings changed (a missing section is stored as null). NAME.PART=KEY,KEY... writes
# DIR/NAME.PART.json with only those keys of section NAME: for a stage that reads only them
# (NAME.PART= with no key: a stage that reads none, its stamp never changes).
set -eu
[ $# -ge 2 ] || { echo "usage: preset-stamps.sh PRESET.json DIR SECTION..." >&2; exit 2; }
preset=$1 dir=$2
shift 2
mkdir -p "$dir"
python3 - "$preset" "$dir" "$@" <<'PY'
import json, os, sys
preset, folder, sections = sys.argv[1], sys.argv[2], sys.argv[3:]
try:
    with open(preset) as f:
        data = json.load(f)
except (OSError, ValueError) as e:
    sys.exit(f"preset-stamps.sh: error: cannot read the preset ({preset}): {e}")
for s in sections:
    name, part, keys = s.partition("=")
    value = data.get(name.split(".")[0])
    if part and isinstance(value, dict):
        value = {k: value[k] for k in keys.split(",") if k in value}
    text = json.dumps(value, sort_keys=True, separators=(",", ":")) + "\n"
    path = os.path.join(folder, name + ".json")
    try:
        with open(path) as f:
            if f.read() == text:
                continue
    except OSError:
        pass
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
PY
