#!/usr/bin/env bash
# Builds bench_scale and writes docs/BENCHMARKS_SCALE.md: quadzip, Draco 1.5.5 (-cl 7, -cl 10)
# and meshoptimizer 0.18 (+ zstd) on irregular tori from 9,600 quads up to BIG quads (quadzip
# alone above PEERS quads), and on corpus scans quadified once and twice.
# Usage: bash bench/run_scale.sh [CORPUS_DIR] [BIG_MN] [PEERS]
#   BIG_MN: M:N of the largest torus (6MN quads; default 1826:1826, about 20M quads).
set -euo pipefail
cd "$(dirname "$0")/.."
corpus=${1:-../shared/corpus}
big=${2:-1826:1826}
peers=${3:-2000000}
if ! dpkg -s libdraco-dev libmeshoptimizer-dev libzstd-dev >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get install -y -qq libdraco-dev libmeshoptimizer-dev libzstd-dev >/dev/null
fi
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DQZ_BUILD_BENCH=ON -DQZ_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target bench_scale >/dev/null
# SCALE_TSV=FILE: format an earlier run's output instead of running again.
tsv=${SCALE_TSV:-}
if [ -z "$tsv" ]; then
tsv=$(mktemp)
./build-bench/bench/bench_scale --runs 5 --peers-up-to "$peers" irrtorus:40:40 irrtorus:130:130 \
  "quadify1:$corpus/igl_face.obj" "quadify1:$corpus/alec_nefertiti.obj" "quadify2:$corpus/igl_face.obj" > "$tsv"
./build-bench/bench/bench_scale --runs 3 --peers-up-to "$peers" irrtorus:408:408 \
  "quadify2:$corpus/alec_nefertiti.obj" | tail -n +2 >> "$tsv"
./build-bench/bench/bench_scale --runs 1 --peers-up-to "$peers" irrtorus:913:913 "irrtorus:$big" | tail -n +2 >> "$tsv"
fi
mem=$(free -g | awk '/Mem:/ {print $2}')
python3 - "$tsv" "$0 $*" "$mem" > docs/BENCHMARKS_SCALE.md <<'PY'
import sys, subprocess, statistics
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])][1:]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print("# Benchmarks: speed and memory at scale\n")
print(f"Made by `bash {sys.argv[2].strip()}` on {cpu}, {subprocess.getoutput('nproc')} cores, "
      f"{sys.argv[3]} GiB (a shared machine: timings are noisy; "
      "compare ratios within one run). All in process (`bench/bench_scale.cpp`), 14-bit positions, "
      "no OBJ text: quadzip's default format; Draco 1.5.5 on the fan-triangulated mesh (its OBJ "
      "loader's triangles; `-preserve_polygons` only adds bytes); meshoptimizer 0.18 after vertex "
      "cache and fetch optimisation, positions in 16-bit lanes, index + vertex codecs, and the same "
      "under zstd -19. The process asks glibc for transparent huge pages, as the CLI does (all codecs share it). Times: min and median over the runs (5 below 1M quads, 3 at 1M, 1 above). "
      "Peak: heap high-water mark above the level before the call (counting operator new; zstd's "
      "own malloc is not counted), and the mesh's own arrays (float positions + uint32 corners). "
      "Tori: `irrtorus M N` of `gen_quads.py` rebuilt in process (random diagonals, 3 quads per "
      "triangle, shuffled vertices, faces and corners), 6MN quads.\n")
print("| mesh | V | quads | codec | bytes | encode ms (min / median) | decode ms (min / median) | decode M faces/s | encode peak MB | decode peak MB | mesh arrays MB |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]} | {r[5]} / {r[6]} | {r[7]} / {r[8]} | {r[9]} | {r[10]} | {r[11]} | {r[12]} |")
by = {}
for r in rows: by.setdefault(r[0], {})[r[3]] = r
print("\n**Ratios per mesh** (same run; decode and encode by min time; speed-ups above 1 favour quadzip):\n")
print("| mesh | quads | qz / draco -cl 7 bytes | draco -cl 7 decode / qz | draco -cl 7 encode / qz | qz / meshopt+zstd bytes | qz decode / meshopt decode | qz decode peak / arrays | qz encode peak / arrays | ns per quad decode |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name, c in by.items():
    q = c["quadzip -q14"]; d = c.get("draco -cl 7"); mz = c.get("meshopt+zstd"); mo = c.get("meshopt")
    f = lambda a, b: f"{float(a) / float(b):.2f}" if a is not None and b is not None and float(b) > 0 else "-"
    print(f"| {name} | {q[2]} | {f(q[4], d[4] if d else None)} | {f(d[7] if d else None, q[7])} | {f(d[5] if d else None, q[5])} | "
          f"{f(q[4], mz[4] if mz else None)} | {f(q[7], mo[7] if mo else None)} | {f(q[11], q[12])} | {f(q[10], q[12])} | "
          f"{1e6 * float(q[7]) / float(q[2]):.0f} |")
PY
# Lossless (the CLI's default), quadzip alone: its memory in the same terms.
lossless=$(mktemp)
./build-bench/bench/bench_scale --runs 1 --peers-up-to 0 --quadzip-bits 0 irrtorus:408:408 \
  "quadify2:$corpus/alec_nefertiti.obj" "quadify2:$corpus/igl_face.obj" | tail -n +2 > "$lossless"
{
  echo
  echo "## Lossless (quadzip alone, one run)"
  echo
  echo "\`bench_scale --quadzip-bits 0\`: float32 positions bit for bit (the float or decimal-grid mode, whichever is"
  echo "smaller); the peers have no lossless mode to compare."
  echo
  echo "| mesh | quads | bytes | encode ms | decode ms | encode peak / arrays | decode peak / arrays |"
  echo "|---|---|---|---|---|---|---|"
  awk -F'\t' '{printf "| %s | %s | %s | %s | %s | %.2f | %.2f |\n", $1, $3, $5, $6, $8, $11 / $13, $12 / $13}' "$lossless"
} >> docs/BENCHMARKS_SCALE.md
rm -f "$lossless"
# Whole process, OBJ in and out: a 1M-quad irregular torus from gen_quads.py, 14-bit positions.
obj=$(mktemp --suffix=.obj)
python3 "$corpus/../tools/gen_quads.py" irrtorus 408 408 --jitter 0.2 --shuffle -o "$obj" 2>/dev/null
qz=./build/quadzip
[ -x "$qz" ] || { cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null && cmake --build build -j"$(nproc)" --target quadzip_cli >/dev/null; }
wall() { /usr/bin/time -f "%e %S" "$@" 2>&1 >/dev/null | tail -1; }
{
  echo
  echo "## Whole process: OBJ in, OBJ out (1M quads)"
  echo
  echo "\`gen_quads.py irrtorus 408 408 --jitter 0.2 --shuffle\` ($(du -m "$obj" | cut -f1) MB of OBJ, 998,784 quads); quadzip"
  echo "\`compress -q 14\` / \`decompress\` against \`draco_encoder -qp 14 -cl 7\` / \`draco_decoder\`, wall and"
  echo "system seconds of 3 runs each (min / median). The quadzip CLI asks glibc for transparent huge"
  echo "pages (\`tools/quadzip/memory_setup.h\`); \`QUADZIP_NO_HUGE_PAGES=1\` is the row without."
  echo
  echo "| command | wall s min / median | system s median |"
  echo "|---|---|---|"
  for cmd in "qz_c" "qz_c_nohp" "draco_c" "qz_d" "qz_d_nohp" "draco_d"; do
    out=()
    for i in 1 2 3; do
      case $cmd in
        qz_c) out+=("$(wall $qz -q compress -f -q 14 "$obj" -o /tmp/qz_scale.qz)") ;;
        qz_c_nohp) out+=("$(QUADZIP_NO_HUGE_PAGES=1 wall $qz -q compress -f -q 14 "$obj" -o /tmp/qz_scale.qz)") ;;
        draco_c) out+=("$(wall draco_encoder -i "$obj" -o /tmp/qz_scale.drc -qp 14 -cl 7)") ;;
        qz_d) out+=("$(wall $qz -q decompress -f /tmp/qz_scale.qz -o /tmp/qz_scale_back.obj)") ;;
        qz_d_nohp) out+=("$(QUADZIP_NO_HUGE_PAGES=1 wall $qz -q decompress -f /tmp/qz_scale.qz -o /tmp/qz_scale_back.obj)") ;;
        draco_d) out+=("$(wall draco_decoder -i /tmp/qz_scale.drc -o /tmp/qz_scale_back_d.obj)") ;;
      esac
    done
    printf '%s\n' "${out[@]}" | sort -n | awk -v name="$cmd" '{w[NR]=$1; s[NR]=$2} END {
      label["qz_c"]="quadzip compress -q 14"; label["qz_c_nohp"]="quadzip compress -q 14, QUADZIP_NO_HUGE_PAGES=1";
      label["draco_c"]="draco_encoder -qp 14 -cl 7"; label["qz_d"]="quadzip decompress";
      label["qz_d_nohp"]="quadzip decompress, QUADZIP_NO_HUGE_PAGES=1"; label["draco_d"]="draco_decoder";
      printf "| %s | %.2f / %.2f | %.2f |\n", label[name], w[1], w[2], s[2] }'
  done
  echo
  echo "Sizes: quadzip $(stat -c %s /tmp/qz_scale.qz) B, Draco $(stat -c %s /tmp/qz_scale.drc) B."
} >> docs/BENCHMARKS_SCALE.md
rm -f "$obj" /tmp/qz_scale.qz /tmp/qz_scale.drc /tmp/qz_scale_back.obj /tmp/qz_scale_back_d.obj
echo "wrote docs/BENCHMARKS_SCALE.md"
