#!/usr/bin/python3
"""Extremes of degree, valence and repetition that real files have, each made at size N and 2N,
compressed and decompressed by the CLI: a linear codec takes about 2x as long at 2N, a
quadratic one 4x. Writes docs/BENCHMARKS_EXTREMES.md (bench/run_extremes.sh runs this).

  /usr/bin/python3 bench/extreme_meshes.py QUADZIP_CLI OUT.md [N]

Each was quadratic somewhere once (docs/JOURNAL.md, session 18): a 200,000-triangle fan took
5.9 s whole and 13.7 s in parts, one triangle 100,000 times 14 s, a 300,000-gon 42 s.
"""
import math
import os
import random
import subprocess
import sys
import tempfile
import time


def fan(n, rng):
    """n triangles round one vertex, in random order, jittered (so that it is cut into parts)."""
    verts = [(0.01, 0.02, 1.0)] + [((1 + 0.3 * rng.random()) * math.cos(2 * math.pi * i / n),
                                    (1 + 0.3 * rng.random()) * math.sin(2 * math.pi * i / n), 0.1 * rng.random())
                                   for i in range(n)]
    faces = [(0, 1 + i, 1 + (i + 1) % n) for i in range(n)]
    rng.shuffle(faces)
    return verts, faces


def quad_pole(n, rng):
    """n quads sharing one vertex, in random order."""
    verts = [(0.0, 0.0, 0.0)] + [((1 + 0.1 * rng.random()) * math.cos(math.pi * i / n),
                                  math.sin(math.pi * i / n), 0.1 * rng.random()) for i in range(2 * n)]
    faces = [(0, 1 + 2 * i, 2 + 2 * i, 1 + (2 * i + 2) % (2 * n)) for i in range(n)]
    rng.shuffle(faces)
    return verts, faces


def polygon(n, rng):
    """One polygon of n corners (a CAD disc)."""
    verts = [((1 + 0.01 * rng.random()) * math.cos(2 * math.pi * i / n), math.sin(2 * math.pi * i / n), 0.0)
             for i in range(n)]
    return verts, [tuple(range(n))]


def repeats(n, rng):
    """One triangle n times."""
    return [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)], [(0, 1, 2)] * n


def book(n, rng):
    """n triangles on one edge, alternately oriented (a non-manifold edge of n faces)."""
    verts = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)] + [(rng.random(), rng.random(), rng.random()) for _ in range(n)]
    return verts, [(0, 1, 2 + i) if i % 2 else (1, 0, 2 + i) for i in range(n)]


def bouquet(n, rng):
    """n separate triangles sharing only one vertex (a vertex of n fans)."""
    verts = [(0.0, 0.0, 0.0)] + [(rng.random(), rng.random(), rng.random()) for _ in range(2 * n)]
    return verts, [(0, 1 + 2 * i, 2 + 2 * i) for i in range(n)]


def write_obj(path, verts, faces):
    with open(path, "w") as f:
        f.writelines("v %.6f %.6f %.6f\n" % v for v in verts)
        f.writelines("f " + " ".join(str(i + 1) for i in face) + "\n" for face in faces)


def timed(args):
    """Best of 3 wall times of a CLI run, in seconds."""
    best = math.inf
    for _ in range(3):
        t = time.perf_counter()
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=600)
        best = min(best, time.perf_counter() - t)
    return best


def main():
    cli, out = sys.argv[1], sys.argv[2]
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 100000
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for make in (fan, quad_pole, polygon, repeats, book, bouquet):
            times = []
            for size in (n, 2 * n):
                obj, qz, back = (os.path.join(work, f"{make.__name__}{size}.{e}") for e in ("obj", "qz", "back.obj"))
                write_obj(obj, *make(size, random.Random(size)))
                enc = timed([cli, "-q", "compress", "-f", obj, "-o", qz])
                dec = timed([cli, "-q", "decompress", "-f", qz, "-o", back])
                times.append((enc, dec, os.path.getsize(qz)))
                print(f"{make.__name__} {size}: compress {enc:.3f} s, decompress {dec:.3f} s", file=sys.stderr)
            (e1, d1, b1), (e2, d2, b2) = times
            rows.append(f"| {make.__name__} | {make.__doc__.strip()} | {n} | {e1:.3f} | {e2:.3f} | {e2 / e1:.2f} "
                        f"| {d1:.3f} | {d2:.3f} | {d2 / d1:.2f} | {b1} | {b2} |")
    worst = max(max(float(r.split("|")[6]), float(r.split("|")[9])) for r in rows)
    with open(out, "w") as f:
        f.write("# Benchmarks: extremes of degree, valence and repetition\n\n")
        f.write("Made by `bash bench/run_extremes.sh` (bench/extreme_meshes.py): each mesh at N and 2N faces "
                "(the polygon: corners), lossless `compress` and `decompress` of the OBJ by the CLI, best of 3 wall "
                "times (the process included). A linear codec takes about 2x as long at 2N; quadratic, 4x. "
                "Target: every ratio at most 2.5.\n\n")
        f.write("| mesh | what | N | compress s (N) | (2N) | ratio | decompress s (N) | (2N) | ratio | bytes (N) | (2N) |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
        f.write("\n".join(rows) + "\n\n")
        f.write(f"**Worst ratio: {worst:.2f}** (target 2.5).\n")
    print(f"worst ratio {worst:.2f}", file=sys.stderr)


if __name__ == "__main__":
    main()
