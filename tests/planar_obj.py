#!/usr/bin/env python3
"""planar_obj.py KIND K SEED OUT.obj: small planar triangle meshes for the CLI tests and the
format-4 golden files (our own generator).

KIND: jgrid      K x K cells, jittered (< 1/4 cell, so every cell stays convex), random diagonals
      holes      the same with an L-shaped outline and a square hole
      terrain    jgrid with z = a smooth height field (2.5D) and one unused vertex
      clockwise  jgrid with every face listed clockwise
      quads      K x K quads (not triangles: delaunay2d refuses it)
Coordinates are written with 3 decimals.
"""
import math
import random
import sys

kind, k, seed, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
rng = random.Random(seed)
idx, pts = {}, []
for j in range(k + 1):
    for i in range(k + 1):
        inner = 0 < i < k and 0 < j < k
        dx = rng.uniform(-0.2, 0.2) if inner else 0.0
        dy = rng.uniform(-0.2, 0.2) if inner else 0.0
        idx[(i, j)] = len(pts)
        pts.append((i + dx, j + dy))
h = max(1, k // 4)
faces = []
for j in range(k):
    for i in range(k):
        if kind == "holes" and ((i >= k - h and j >= k - h) or (h <= i < h + 2 and h <= j < h + 2)):
            continue
        a, b, c, d = idx[(i, j)], idx[(i + 1, j)], idx[(i + 1, j + 1)], idx[(i, j + 1)]
        if kind == "quads":
            faces.append((a, b, c, d))
        elif rng.random() < 0.5:
            faces += [(a, b, d), (b, c, d)]
        else:
            faces += [(a, b, c), (a, c, d)]
used = sorted({v for f in faces for v in f})
remap = {v: n for n, v in enumerate(used)}
with open(out, "w") as fh:
    for v in used:
        x, y = pts[v]
        z = 2.0 * math.sin(x / 3.0) * math.cos(y / 4.0) if kind == "terrain" else 0.0
        fh.write("v %.3f %.3f %.3f\n" % (x, y, z))
    if kind == "terrain":
        fh.write("v 0.500 0.500 9.000\n")
    for f in faces:
        f = [remap[v] + 1 for v in f]
        if kind == "clockwise":
            f = f[::-1]
        fh.write("f " + " ".join(map(str, f)) + "\n")
