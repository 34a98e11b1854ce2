#!/usr/bin/env bash
# Every mesh against what a user has today (issue 21's targets): quadzip at
# `-q 14 --quantize-uv 12 --quantize-normal 10` against the smaller of Draco 1.5.5's
# `draco_encoder -qp 14 -qt 12 -qn 10 -cl 10` with and without -preserve_polygons (whole files,
# attributes included), and lossless quadzip against `xz -9` of the input file; then, for the
# triangle-only meshes, positions alone against Draco's geometry bytes (bench_geometry, -cl 10).
# Writes docs/BENCHMARKS_EVERY_MESH.md.
# Usage: bash bench/run_every_mesh.sh [CORPUS_DIR] [MORE_MESH_FILES_OR_DIRS...]
#   (meshes beyond the corpus: OBJ or PLY files, e.g. a checkout's test data)
set -euo pipefail
cd "$(dirname "$0")/.."
corpus=${1:-../shared/corpus}
shift || true
if ! dpkg -s libdraco-dev draco xz-utils >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get install -y -qq libdraco-dev draco xz-utils >/dev/null
fi
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DQZ_BUILD_BENCH=ON -DQZ_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target quadzip_cli bench_geometry >/dev/null
QZ=build-bench/quadzip
files=$(ls "$corpus"/*.obj)
for extra in "$@"; do
  if [ -d "$extra" ]; then files="$files $(ls "$extra"/*.obj "$extra"/*.ply 2>/dev/null || true)"; else files="$files $extra"; fi
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tsv="$work/rows.tsv"
tri=()
for f in $files; do
  name=$(basename "$f")
  src=corpus; case "$f" in "$corpus"/*) ;; *) src=other ;; esac
  degrees=$("$QZ" info "$f" 2>/dev/null | sed -n 's/^  face degrees: //p')
  vertices=$("$QZ" info "$f" 2>/dev/null | sed -n 's/^  vertices \([0-9]*\).*/\1/p')
  [ -z "$degrees" ] && continue
  if [[ "$degrees" =~ ^3:[0-9]+$ ]]; then tri+=("$f"); fi
  lossy=$("$QZ" -q compress -f -q 14 --quantize-uv 12 --quantize-normal 10 --quantize-color 8 "$f" -o "$work/a.qz" 2>/dev/null && stat -c %s "$work/a.qz" || echo 0)
  lossless=$("$QZ" -q compress -f "$f" -o "$work/b.qz" 2>/dev/null && stat -c %s "$work/b.qz" || echo 0)
  coding=$("$QZ" info --json "$work/b.qz" 2>/dev/null | python3 -c 'import json,sys; d=json.load(sys.stdin); print("face list" if d.get("connectivity_coding") else "in parts" if d.get("parts") else "")' || true)
  draco=""
  # Draco's OBJ reader drops `v x y z r g b` colours: such a mesh goes to it as a PLY of byte
  # colours (what quadzip's --quantize-color 8 keeps), so that both files carry them.
  inputs=("$f" "$f")
  if [[ "$f" == *.obj ]] && grep -qm1 -E '^v( +[^ ]+){6}' "$f"; then
    python3 - "$f" "$work/rgb.ply" <<'PLY' && inputs=("$work/rgb.ply" "$work/rgb.ply")
import sys
# Per-vertex normals where every corner of a vertex has the same one (the PLY has no corners);
# a mesh with texture coordinates, or normals split per corner, stays an OBJ for Draco.
vs, ns, fs = [], [], []
for line in open(sys.argv[1]):
    p = line.split()
    if p and p[0] == "v": vs.append([float(x) for x in p[1:7]])
    elif p and p[0] == "vn": ns.append(p[1:4])
    elif p and p[0] == "f": fs.append([c.split("/") for c in p[1:]])
idx = lambda i, n: int(i) - 1 if int(i) > 0 else n + int(i)
normal = {}
for f in fs:
    for c in f:
        if len(c) > 1 and c[1]: sys.exit(1)  # texture coordinates
        if len(c) > 2 and c[2] and normal.setdefault(idx(c[0], len(vs)), idx(c[2], len(ns))) != idx(c[2], len(ns)): sys.exit(1)
with_normals = len(normal) == len(vs)
unit = all(c <= 1 for v in vs for c in v[3:])
byte = lambda c: max(0, min(255, round(c * 255 if unit else c)))
with open(sys.argv[2], "w") as o:
    o.write("ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n" % len(vs))
    if with_normals: o.write("property float nx\nproperty float ny\nproperty float nz\n")
    o.write("property uchar red\nproperty uchar green\nproperty uchar blue\nelement face %d\n"
            "property list uchar int vertex_indices\nend_header\n" % len(fs))
    for i, v in enumerate(vs):
        n = " ".join(ns[normal[i]]) + " " if with_normals else ""
        o.write("%r %r %r %s%d %d %d\n" % (v[0], v[1], v[2], n, byte(v[3]), byte(v[4]), byte(v[5])))
    for f in fs: o.write("%d %s\n" % (len(f), " ".join(str(idx(c[0], len(vs))) for c in f)))
PLY
  fi
  for i in 0 1; do
    pp=""; [ "$i" = 1 ] && pp="-preserve_polygons"
    # shellcheck disable=SC2086
    if draco_encoder -i "${inputs[$i]}" -o "$work/d.drc" -qp 14 -qt 12 -qn 10 -cl 10 $pp >/dev/null 2>&1; then
      s=$(stat -c %s "$work/d.drc"); if [ -z "$draco" ] || [ "$s" -lt "$draco" ]; then draco=$s; cp "$work/d.drc" "$work/best.drc"; fi
    fi
  done
  # What Draco's file decodes to: it welds split vertices and drops unreferenced ones, which
  # quadzip restores (a like-for-like comparison needs to know).
  kept=""
  if [ -n "$draco" ] && draco_decoder -i "$work/best.drc" -o "$work/best.obj" >/dev/null 2>&1; then
    dv=$(grep -c '^v ' "$work/best.obj" || true)
    [ "$dv" != "$vertices" ] && kept="$dv of $vertices"
  fi
  # A triangle mesh whose unused vertices Draco drops: its geometry is compared like for like
  # too, on a copy without them ("<name>_referenced" below).
  if [ -n "$kept" ] && [[ "$degrees" =~ ^3:[0-9]+$ ]] && [[ "$f" == *.obj ]]; then
    stem=$(basename "$f" .obj)
    python3 - "$f" "$work/${stem}_referenced.obj" <<'REF' && tri+=("$work/${stem}_referenced.obj")
import sys
vs, fs = [], []
for line in open(sys.argv[1]):
    p = line.split()
    if p and p[0] == "v": vs.append(line)
    elif p and p[0] == "f": fs.append([int(c.split("/")[0]) for c in p[1:]])
used = sorted({i if i > 0 else len(vs) + 1 + i for f in fs for i in f})
if len(used) == len(vs): sys.exit(1)
new = {old: k + 1 for k, old in enumerate(used)}
with open(sys.argv[2], "w") as o:
    o.writelines(vs[i - 1] for i in used)
    o.writelines("f " + " ".join(str(new[i if i > 0 else len(vs) + 1 + i]) for i in f) + "\n" for f in fs)
REF
  fi
  xz=$(xz -9 -c "$f" | wc -c)
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$src" "$degrees" "$lossy" "${draco:-0}" "$lossless" "$xz" "$coding" "$kept" >> "$tsv"
done
[ ${#tri[@]} -gt 0 ] && build-bench/bench/bench_geometry "${tri[@]}" > "$work/geo.tsv" 2>/dev/null
python3 - "$tsv" "$work/geo.tsv" "$0 $*" > docs/BENCHMARKS_EVERY_MESH.md <<'PY'
import statistics, sys, os
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
geo = [l.rstrip("\n").split("\t") for l in open(sys.argv[2])][1:] if os.path.exists(sys.argv[2]) else []
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print("# Benchmarks: every mesh against Draco and xz\n")
print(f"Made by `bash bench/run_every_mesh.sh` on {cpu}. Whole files: quadzip "
      "`-q 14 --quantize-uv 12 --quantize-normal 10 --quantize-color 8` against the smaller of `draco_encoder -qp 14 -qt 12 -qn 10 "
      "-cl 10` with and without `-preserve_polygons` (Draco 1.5.5; attributes included on both sides), and lossless "
      "quadzip against `xz -9` of the input file. *other*: meshes not in `../shared/corpus` (given on the command line). "
      "Coding: how quadzip's lossless stream carries the faces when not as one conquest. Draco's OBJ reader drops "
      "`v x y z r g b` vertex colours: such meshes go to Draco as a PLY of byte colours (the same values quadzip's "
      "`--quantize-color 8` keeps), so that both files carry them. "
      "Draco V: the vertices Draco's file decodes to, where not the input's (it welds vertices split per face or "
      "seam and drops those no face uses; quadzip restores both).\n")
print("| mesh | source | face degrees | qz -q14 B | Draco B | qz / Draco | Draco V | qz lossless B | xz -9 B | lossless / xz | coding |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
rd, rx = [], []
for r in rows:
    name, src, deg, lossy, draco, ll, xz, coding, kept = (r + [""] * 9)[:9]
    lossy, draco, ll, xz = int(lossy), int(draco), int(ll), int(xz)
    a = lossy / draco if draco and lossy else None
    b = ll / xz if ll else None
    if a: rd.append((a, name, src))
    if b: rx.append((b, name, src))
    print(f"| {name} | {src} | {deg} | {lossy} | {draco or 'failed'} | {a:.3f} | {kept} |" if a else f"| {name} | {src} | {deg} | {lossy} | {draco or 'failed'} | - | {kept} |", end="")
    print(f" {ll} | {xz} | {b:.3f} | {coding} |" if b else f" {ll} | {xz} | - | {coding} |")
def summary(xs, what, target_max, target_median):
    if not xs: return
    v = [x[0] for x in xs]
    worst = max(xs)
    over = [x[1] for x in xs if x[0] > target_max]
    print(f"* **{what}**: {len(v)} meshes, median {statistics.median(v):.3f} (target {target_median}), worst "
          f"{worst[0]:.3f} ({worst[1]}; target {target_max}); above {target_max}: {len(over)}"
          + (f" ({', '.join(over)})" if over else "") + ".")
print("\n**Summary.**\n")
summary(rd, "qz -q14 / smaller Draco", 1.0, 0.85)
for src in ("corpus", "other"):
    summary([x for x in rd if x[2] == src], f"qz -q14 / smaller Draco, {src} meshes", 1.0, 0.85)
summary(rx, "lossless / xz -9", 1.0, 0.5)
for src in ("corpus", "other"):
    summary([x for x in rx if x[2] == src], f"lossless / xz -9, {src} meshes", 1.0, 0.5)
if geo:
    print("\n## Triangle-only meshes: positions against Draco's geometry bytes (14 bits, -cl 10)\n")
    print("Positions-only meshes in process (`bench_geometry`): Draco's geometry bytes are all it writes after its connectivity. "
          "*name*_referenced: the mesh without the vertices no face uses, which Draco drops and quadzip keeps (like for "
          "like: the same vertices on both sides); the summary counts it in place of *name*.\n")
    print("| mesh | V | qz geometry B | Draco geometry B | qz / Draco | qz decode ms | Draco decode ms |")
    print("|---|---|---|---|---|---|---|")
    g = []
    for r in geo:
        if r[2] != "14": continue
        ratio = float(r[10]); g.append((ratio, r[0], ""))
        print(f"| {r[0]} | {r[1]} | {r[3]} | {r[6]} | {ratio:.3f} | {r[14]} | {r[16]} |")
    print()
    like = {n[: -len("_referenced")]: (x, n, e) for x, n, e in g if n.endswith("_referenced")}
    g = [like.get(n, (x, n, e)) for x, n, e in g if not n.endswith("_referenced")]
    summary(g, "triangle-only geometry / Draco's", 0.95, 0.95)
PY
echo "wrote docs/BENCHMARKS_EVERY_MESH.md"
