#!/usr/bin/env python3
"""Breaks one model of a report folder on purpose, to prove the report tests can fail:
rewrites REPORT/models/ID.glb and the ID.glb.js script that carries it to the page.

  glb_tamper.py MODE REPORT_DIR ID
  MODE: truncate   the file cut in half (not a readable glTF)
        frozen     every morph target zero: a valid file whose animal does not move
        invisible  every triangle (0, 0, 0): a valid file that draws nothing
        minmax     frame 0's POSITION max made smaller than the data (the validator's ACCESSOR_MAX_MISMATCH)
"""
import base64
import json
import struct
import sys


def chunks(b):
    jlen = struct.unpack_from("<I", b, 12)[0]
    g = json.loads(b[20:20 + jlen])
    blen = struct.unpack_from("<I", b, 20 + jlen)[0]
    return g, bytearray(b[28 + jlen:28 + jlen + blen])


def pack(g, binary):
    text = json.dumps(g).encode()
    text += b" " * (-len(text) % 4)
    binary = bytes(binary) + b"\0" * (-len(binary) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return (struct.pack("<III", 0x46546C67, 2, total) + struct.pack("<II", len(text), 0x4E4F534A) + text +
            struct.pack("<II", len(binary), 0x004E4942) + binary)


def zero_view(g, binary, accessor):
    v = g["bufferViews"][g["accessors"][accessor]["bufferView"]]
    start = v.get("byteOffset", 0)
    binary[start:start + v["byteLength"]] = bytes(v["byteLength"])


def main(mode, folder, model):
    path = f"{folder}/models/{model}.glb"
    b = open(path, "rb").read()
    if mode == "truncate":
        b = b[:len(b) // 2]
    else:
        g, binary = chunks(b)
        prim = g["meshes"][0]["primitives"][0]
        if mode == "frozen":
            for t in prim["targets"]:
                zero_view(g, binary, t["POSITION"])
                g["accessors"][t["POSITION"]]["min"] = [0, 0, 0]
                g["accessors"][t["POSITION"]]["max"] = [0, 0, 0]
        elif mode == "invisible":
            zero_view(g, binary, prim["indices"])
        elif mode == "minmax":
            a = g["accessors"][prim["attributes"]["POSITION"]]
            a["max"] = [m - 0.5 * (m - lo) for m, lo in zip(a["max"], a["min"])]
        else:
            sys.exit(f"glb_tamper.py: error: unknown mode {mode}")
        b = pack(g, binary)
    open(path, "wb").write(b)
    with open(path + ".js", "w") as js:
        js.write('(self.DNF_MODELS = self.DNF_MODELS || {})["%s"] = "%s";\n' % (model, base64.b64encode(b).decode()))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
