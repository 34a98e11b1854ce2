#!/usr/bin/env bash
# Builds bench_connectivity and runs it on the pure-quad manifold meshes of ../shared/corpus,
# writing docs/BENCHMARKS.md. Usage: bash bench/run_connectivity.sh [CORPUS_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
corpus=${1:-../shared/corpus}
if ! dpkg -s libdraco-dev draco bzip2 >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get install -y -qq libdraco-dev draco bzip2 >/dev/null
fi
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DQZ_BUILD_BENCH=ON -DQZ_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target bench_connectivity bench_contexts bench_geometry >/dev/null
meshes=$(awk -F'\t' 'NR > 1 && $6 == $7 && $14 == "0" && $15 !~ /non_manifold_vertices|degenerate/ {print $1}' "$corpus/MANIFEST.tsv")
tsv=$(mktemp)
for m in $meshes; do ./build-bench/bench/bench_connectivity "$corpus/$m" | tail -n +2; done > "$tsv"
python3 - "$tsv" "$0 $*" > docs/BENCHMARKS.md <<'PY'
import statistics, sys, platform, subprocess
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print("# Benchmarks\n")
print("Method delaunay2d (format 4) has its own page: docs/BENCHMARKS_DELAUNAY2D.md (`bash bench/run_delaunay2d.sh`).\n")
# Every mesh against Draco and xz (issue 21's targets) has its own page too; its summary here.
try:
    every = [l.rstrip() for l in open("docs/BENCHMARKS_EVERY_MESH.md") if l.startswith("* **")]
except OSError:
    every = []
print("Every mesh (corpus and beyond) against Draco and `xz -9`, whole files and triangle geometry: "
      "docs/BENCHMARKS_EVERY_MESH.md (`bash bench/run_every_mesh.sh`)" + (", whose summary is:\n" if every else ".\n"))
for l in every: print(l)
if every: print()
print("## Connectivity: quadzip format 1 and 2, bzip2 of the thesis's codes, Draco 1.5.5\n")
print(f"Made by `bash {sys.argv[2].strip()}` on {cpu}, {subprocess.getoutput('nproc')} cores "
      "(timings are noisy on this shared machine; compare ratios within one run).\n")
print("Bytes are connectivity only: quadzip's connectivity section (counts, component roots, coded "
      "symbols; the 20-byte file header and section framing are not included, as Draco's "
      "connectivity bytes exclude its header); Draco's are what its Edgebreaker "
      "`EncodeConnectivity()` writes at `-cl 10` (valence coder), measured exactly in-process. "
      "`bzip2` is `bzip2 -9` of the thesis's ASCII `codes` file (`quadzip export-thesis`), which "
      "leaves out handles and borders. Decode times are in-process, best of 7; quadzip's full "
      "decode includes float32 positions and the final manifold validation, Draco's includes "
      "its 11-bit positions.\n")
print("| mesh | V | F | v1 B | v2 B | v2 bpv | bzip2 codes B | Draco tri B | Draco pp B | v2/Draco tri | v2/Draco pp | v2/bzip2 | v2 conn. decode ms | M faces/s | v2 decode ms | Draco tri decode ms | v2 encode ms | Draco tri encode ms |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print("| " + " | ".join([r[0], r[1], r[2], r[3], r[4], r[5], r[8], r[9], r[10], r[11], r[12], r[13], r[14], r[16], r[15], r[17], r[18], r[19]]) + " |")
tri = [float(r[11]) for r in rows]; pp = [float(r[12]) for r in rows]; bz = [float(r[13]) for r in rows]
big = [float(r[13]) for r in rows if int(r[2]) > 1000]
worst = max(rows, key=lambda r: float(r[11]))
print(f"\n**Summary ({len(rows)} meshes).** v2 / Draco triangulated: median {statistics.median(tri):.3f}, "
      f"worst {max(tri):.3f} ({worst[0]}), best {min(tri):.3f}. v2 / Draco -preserve_polygons: median "
      f"{statistics.median(pp):.3f}, worst {max(pp):.3f}. v2 / bzip2 of the codes on meshes of more than "
      f"1000 faces: worst {max(big):.3f}. Totals: v2 {sum(int(r[4]) for r in rows)} B, v1 "
      f"{sum(int(r[3]) for r in rows)} B, Draco tri {sum(int(r[9]) for r in rows)} B, Draco pp "
      f"{sum(int(r[10]) for r in rows)} B.")
print(f"\nDecode speed: v2 connectivity decode at {statistics.median(float(r[16]) for r in rows):.1f} M faces/s "
      f"(median); quadzip's whole lossless decode (format 13, exact float positions) takes a median "
      f"{statistics.median(float(r[15]) / float(r[17]) for r in rows):.2f}x the time of Draco's decode at 11 bits (see the geometry section for equal-precision times).")
PY
paths=$(for m in $meshes; do echo "$corpus/$m"; done)
./build-bench/bench/bench_contexts $paths > "$tsv.ctx"
python3 - "$tsv.ctx" >> docs/BENCHMARKS.md <<'PY'
import sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])]
head, rows = rows[0], rows[1:]
print("\n## What each opcode context is worth (format 2, connectivity section bytes)\n")
print("Each column adds a context to the one before (`bench_contexts`, real range-coder output): "
      "`no_context` codes every binarised decision with one adaptive bit; `bits_so_far` gives "
      "each decision of the opcode tree its own bit; then the degree so far of w0, of w1, of "
      "both, and finally of w2 / w3 once the N / P decision identified them (the format's "
      "model).\n")
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))
for r in rows:
    print("| " + " | ".join(r) + " |")
print("| **total** | " + " | ".join(str(sum(int(r[i]) for r in rows)) for i in range(1, len(head))) + " |")
PY
poly=$(awk -F'\t' 'NR > 1 && $6 != $7 && $14 == "0" && $15 !~ /non_manifold_vertices|degenerate|inconsistently/ {print $1}' "$corpus/MANIFEST.tsv")
./build-bench/bench/bench_connectivity $(for m in $poly; do echo "$corpus/$m"; done) | tail -n +2 > "$tsv.poly"
python3 - "$tsv.poly" >> docs/BENCHMARKS.md <<'PY'
import statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
print("\n## Connectivity of polygon meshes (triangles, n-gons, quad-dominant)\n")
print("The manifold corpus meshes that are not pure quads (format 13, whose two-way split targets pay on triangles; format 1 codes quads only). "
      "Draco as above.\n")
print("| mesh | V | F | qz B | bpv | Draco tri B | Draco pp B | qz / Draco tri | qz / Draco pp |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r[0]} | {r[1]} | {r[2]} | {r[4]} | {r[5]} | {r[9]} | {r[10]} | {r[11]} | {r[12]} |")
tri = [float(r[11]) for r in rows]
print(f"\nqz / Draco triangulated: median {statistics.median(tri):.3f}, worst {max(tri):.3f}.")
PY
geo=$(awk -F'\t' 'NR > 1 && $5 >= 500 && $6 == $7 && $14 == "0" && $15 !~ /non_manifold_vertices|degenerate/ {print $1}' "$corpus/MANIFEST.tsv")
./build-bench/bench/bench_geometry $(for m in $geo; do echo "$corpus/$m"; done) > "$tsv.geo"
python3 - "$tsv.geo" >> docs/BENCHMARKS.md <<'PY'
import statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])][1:]
print("\n## Geometry and whole files: format 13 against Draco 1.5.5 and xz\n")
print("Corpus meshes with at least 500 vertices, positions only (Draco is given a positions-only "
      "OBJ of the same mesh; its geometry bytes are everything its encoder writes after the "
      "connectivity). `-cl 10`, same `-qp`. Lossless: quadzip picks raw, predicted float32 or "
      "decimal grid per mesh; `xz -9` compresses the whole OBJ text. Times in-process, best of 7 "
      "(decode) or 5 (encode).\n")
for bits in ("14", "11"):
    r = [x for x in rows if x[2] == bits]
    print(f"### {bits} bits\n")
    print("| mesh | V | qz geometry B | bpv | Draco tri geometry B | Draco tri total B | Draco pp total B | qz total B | geometry / Draco tri | total / Draco tri | total / Draco pp | qz decode ms | Draco decode ms | qz encode ms | Draco encode ms |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for x in r:
        print(f"| {x[0]} | {x[1]} | {x[3]} | {x[5]} | {x[6]} | {x[7]} | {x[9]} | {x[4]} | {x[10]} | {x[11]} | {x[12]} | {x[14]} | {x[16]} | {x[13]} | {x[15]} |")
    g = [float(x[10]) for x in r]; t = [float(x[11]) for x in r]; p = [float(x[12]) for x in r]
    sp = [float(x[17]) for x in r]
    print(f"\n**{bits} bits:** geometry / Draco tri median {statistics.median(g):.3f} (worst {max(g):.3f}); "
          f"total / Draco tri median {statistics.median(t):.3f}; total / Draco pp median "
          f"{statistics.median(p):.3f}, worst {max(p):.3f}; Draco decode time / ours median "
          f"{statistics.median(sp):.2f} (quadzip is *slower* where this is below 1).\n")
r = [x for x in rows if x[2] == "lossless"]
print("### Lossless\n")
print("| mesh | V | mode | qz geometry B | bpv | qz total B | xz -9 of the OBJ B | total / xz | qz decode ms | qz encode ms |")
print("|---|---|---|---|---|---|---|---|---|---|")
for x in r:
    print(f"| {x[0]} | {x[1]} | {x[6]} | {x[3]} | {x[5]} | {x[4]} | {x[7]} | {x[11]} | {x[14]} | {x[13]} |")
print(f"\n**Lossless:** total / xz median {statistics.median(float(x[11]) for x in r):.3f}, worst {max(float(x[11]) for x in r):.3f}.")
PY
echo "wrote docs/BENCHMARKS.md"
