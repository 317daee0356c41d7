#!/usr/bin/env python3
"""Motion statistics of a .anime file for the Bats tests (no numpy needed).

Prints JSON: frames, vertices, triangles, disp_ratio (max vertex displacement from frame 0 over
frame 0's bounding-box diagonal), edge_median / edge_p95 (worst over frames of the median / 95th
percentile relative change of edge lengths between consecutive frames), frames_differ."""
import json
import math
import struct
import sys


def read_anime(path):
    b = open(path, "rb").read()
    nf, nv, nt = struct.unpack_from("<3i", b, 0)
    o = 12
    v0 = struct.unpack_from("<%df" % (3 * nv), b, o)
    o += 12 * nv
    faces = struct.unpack_from("<%di" % (3 * nt), b, o)
    o += 12 * nt
    frames = [list(v0)]
    for _ in range(nf - 1):
        off = struct.unpack_from("<%df" % (3 * nv), b, o)
        o += 12 * nv
        frames.append([a + d for a, d in zip(v0, off)])
    return nf, nv, nt, frames, faces


def main(path):
    nf, nv, nt, X, F = read_anime(path)
    lo = [min(X[0][k::3]) for k in range(3)]
    hi = [max(X[0][k::3]) for k in range(3)]
    diag = math.dist(lo, hi)
    disp = max(math.dist(X[t][3 * i:3 * i + 3], X[0][3 * i:3 * i + 3]) for t in range(nf) for i in range(nv))
    edges = set()
    for t in range(nt):
        a, b, c = F[3 * t:3 * t + 3]
        for u, v in ((a, b), (b, c), (c, a)):
            edges.add((min(u, v), max(u, v)))

    def length(t, u, v):
        return math.dist(X[t][3 * u:3 * u + 3], X[t][3 * v:3 * v + 3])

    med, p95 = 0.0, 0.0
    for t in range(1, nf):
        rel = sorted(abs(length(t, u, v) / max(length(t - 1, u, v), 1e-12) - 1) for u, v in edges)
        med = max(med, rel[len(rel) // 2])
        p95 = max(p95, rel[int(0.95 * len(rel))])
    differ = all(X[t] != X[t - 1] for t in range(1, nf))
    print(json.dumps({"frames": nf, "vertices": nv, "triangles": nt, "disp_ratio": disp / diag,
                      "edge_median": med, "edge_p95": p95, "frames_differ": differ}))


if __name__ == "__main__":
    main(sys.argv[1])
