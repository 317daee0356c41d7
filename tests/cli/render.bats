#!/usr/bin/env bats
# render: contact sheets of sequences, meshes and level sets as PNG and OpenEXR.
load helpers

# png_size FILE: "W H" from the IHDR chunk, after checking the signature.
png_size() {
  python3 - "$1" <<'PY'
import struct, sys, zlib
b = open(sys.argv[1], "rb").read()
assert b[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
w, h = struct.unpack(">II", b[16:24])
# Walk the chunks and check every CRC.
pos = 8
while pos < len(b):
    n = struct.unpack(">I", b[pos:pos + 4])[0]
    assert zlib.crc32(b[pos + 4:pos + 8 + n]) == struct.unpack(">I", b[pos + 8 + n:pos + 12 + n])[0]
    pos += 12 + n
print(w, h)
PY
}

# exr_channels FILE: the channel names of an OpenEXR header, after checking the magic number.
exr_channels() {
  python3 - "$1" <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
assert struct.unpack("<I", b[:4])[0] == 20000630, "not an OpenEXR file"
pos = 8
names = []
while b[pos] != 0:
    end = b.index(b"\0", pos); name = b[pos:end].decode(); pos = end + 1
    end = b.index(b"\0", pos); typ = b[pos:end].decode(); pos = end + 1
    size = struct.unpack("<i", b[pos:pos + 4])[0]; pos += 4
    if typ == "chlist":
        q = pos
        while b[q] != 0:
            e = b.index(b"\0", q); names.append(b[q:e].decode()); q = e + 1 + 16
    pos += size
print(" ".join(sorted(names)))
PY
}

@test "render --help exits 0 and lists the views" {
  run render --help
  [ "$status" -eq 0 ]
  [[ "$output" == *"--frames"* ]]
  [[ "$output" == *"--exr"* ]]
  [[ "$output" == *"3q"* ]]
}

@test "render a contact sheet of two sequences: rows x frames cells, PNG and EXR" {
  synth-animals --out data --identities 2 --motions 1 --frames 16 --quiet
  run render data/animal00_walk.anime data/animal01_walk.anime -o sheet.png --frames 0:16:4 --size 64x48 --exr sheet.exr
  [ "$status" -eq 0 ]
  # 4 columns, 2 rows, 4-pixel gaps.
  [ "$(png_size sheet.png)" = "$((4 * 64 + 5 * 4)) $((2 * 48 + 3 * 4))" ]
  [ "$(exr_channels sheet.exr)" = "A B G R depth.Z normal.X normal.Y normal.Z" ]
}

@test "render --columns lays single meshes out as a gallery" {
  cp "$ASSIMP_MODELS/OFF/Cube.off" cube.off
  synth-animals --out data --identities 3 --motions 1 --frames 2 --quiet
  run render data/animal00_walk.anime data/animal01_walk.anime data/animal02_walk.anime cube.off --frames 0 \
    --columns 2 --shared-camera --size 40x30 -o gallery.png
  [ "$status" -eq 0 ]
  [ "$(png_size gallery.png)" = "$((2 * 40 + 3 * 4)) $((2 * 30 + 3 * 4))" ]
}

@test "render a single mesh and every view" {
  cp "$ASSIMP_MODELS/OFF/Cube.off" cube.off
  for v in front side top 3q; do
    run render cube.off -o "cube-$v.png" --view "$v" --size 32x32
    [ "$status" -eq 0 ]
    [ "$(png_size "cube-$v.png")" = "40 40" ]
  done
  # Different views give different pictures.
  ! cmp -s cube-front.png cube-3q.png
}

@test "render refuses bad sizes, views and inputs without leaving output" {
  cp "$ASSIMP_MODELS/OFF/Cube.off" cube.off
  run render cube.off -o x.png --size 10
  assert_error 2
  run render cube.off -o x.png --view sideways
  assert_error 2
  printf 'garbage' >bad.anime
  run render bad.anime -o x.png
  assert_error 3
  [[ "$output" == *"bad.anime"* ]]
  run render cube.off -o x.png --frames 3:9
  assert_error 3
  [ ! -e x.png ]
  render cube.off -o x.png --quiet
  run render cube.off -o x.png
  [ "$status" -ne 0 ]
  render cube.off -o x.png --force --quiet
}
