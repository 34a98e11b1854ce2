#!/usr/bin/env bash
# Parts on threads (issue 22): writes docs/BENCHMARKS_THREADS.md. In process (bench_scale
# --threads-rows, with Draco -cl 7 in the same run) on irregular tori of 100k and 1M quads;
# then the whole process, compress from binary PLY and decompress to binary PLY with
# --threads 1 and 2, taking turns, best of RUNS; and the serial fraction and 16-core estimate
# from the in-process 1- and 2-thread decode times.
# Usage: bash bench/run_threads.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
if ! dpkg -s libdraco-dev libmeshoptimizer-dev libzstd-dev >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get install -y -qq libdraco-dev libmeshoptimizer-dev libzstd-dev >/dev/null
fi
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DQZ_BUILD_BENCH=ON -DQZ_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target bench_scale quadzip_cli >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
./build-bench/bench/bench_scale --runs "$runs" --peers-up-to 2000000 --threads-rows irrtorus:130:130 irrtorus:408:408 \
  > "$work/inproc.tsv"
qz=./build-bench/quadzip
/usr/bin/python3 ../shared/tools/gen_quads.py irrtorus 408 408 --jitter 0.2 --shuffle --seed 3 -o "$work/t.obj" >/dev/null 2>&1
"$qz" -q compress -f "$work/t.obj" -o "$work/t0.qz" --part-faces 0
"$qz" -q decompress -f "$work/t0.qz" -o "$work/t.ply"
# The same mesh as a stream in parts decodes it (faces in compact runs): compress reads it part
# by part (tools/quadzip/ply_parts.h).
"$qz" -q compress -f "$work/t.obj" -o "$work/tp.qz"
"$qz" -q decompress -f "$work/tp.qz" -o "$work/tp.ply"
: > "$work/process.tsv"
# One timed run: the wall time from the clock in ms (time(1)'s %e counts in 10 ms steps, a
# tenth of a 0.13 s decompress), the peak RSS from time(1).
timed() {
  local what=$1 threads=$2 start end
  shift 2
  start=$(date +%s%N)
  /usr/bin/time -o "$work/rss" -f %M "$@"
  end=$(date +%s%N)
  printf '%s\t%s\t%s\t%s\n' "$what" "$threads" "$(( (end - start) / 1000000 ))" "$(cat "$work/rss")" >> "$work/process.tsv"
}
for r in $(seq "$runs"); do
  for t in 1 2; do
    # Outputs removed first: replacing a file makes the rename free its old blocks (8 ms for a
    # 29 MB PLY here), which is the file system's time, not the codec's.
    rm -f "$work/t$t.qz" "$work/back$t.ply"
    timed compress "$t" "$qz" -q compress -f "$work/t.ply" -o "$work/t$t.qz" -q 14 --threads "$t"
    timed decompress "$t" "$qz" -q decompress -f "$work/t1.qz" -o "$work/back$t.ply" --threads "$t"
    rm -f "$work/tp$t.qz"
    timed runs "$t" "$qz" -q compress -f "$work/tp.ply" -o "$work/tp$t.qz" -q 14 --threads "$t"
  done
done
cmp "$work/t1.qz" "$work/t2.qz"
cmp "$work/back1.ply" "$work/back2.ply"
cmp "$work/tp1.qz" "$work/tp2.qz"
bytes_runs=$(stat -c %s "$work/tp1.qz")
bytes_parts=$(stat -c %s "$work/t1.qz")
"$qz" -q compress -f "$work/t.ply" -o "$work/tw.qz" -q 14 --part-faces 0
bytes_whole=$(stat -c %s "$work/tw.qz")
parts=$("$qz" info --json "$work/t1.qz" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["parts"])')
# The 20M-quad section is measured by hand (minutes per run): kept from the previous file.
by_hand=$(sed -n '/^## 20M quads/,$p' docs/BENCHMARKS_THREADS.md 2>/dev/null || true)
/usr/bin/python3 - "$work/inproc.tsv" "$work/process.tsv" "$bytes_parts" "$bytes_whole" "$parts" "$runs" "$bytes_runs" > docs/BENCHMARKS_THREADS.md <<'PY'
import sys, subprocess
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])][1:]
proc = [l.rstrip("\n").split("\t") for l in open(sys.argv[2]) if "\t" in l]
bytes_parts, bytes_whole, parts, runs, bytes_runs = (int(a) for a in sys.argv[3:8])
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print("# Benchmarks: parts on threads\n")
print(f"Made by `bash bench/run_threads.sh {runs}` on {cpu}, {subprocess.getoutput('nproc')} cores (a shared "
      "machine: compare ratios within one run). Tori: `irrtorus M N` (6MN quads, shuffled), 14-bit positions.\n")
print("## In process (`bench_scale --threads-rows`, min of the runs)\n")
print("| mesh | quads | codec | bytes | encode ms | decode ms | decode peak MB |")
print("|---|---|---|---|---|---|---|")
by = {}
for r in rows:
    by[(r[0], r[3])] = r
    print(f"| {r[0]} | {r[2]} | {r[3]} | {r[4]} | {r[5]} | {r[7]} | {r[11]} |")
print("\n**Ratios** (same run):\n")
print("| mesh | parts / whole bytes | decode 2 threads / 1 | encode 2 threads / 1 | decode 2 threads / draco -cl 7 | serial fraction (decode, measured) | largest part (of the work) | 16-core decode speed-up (estimate) | serial fraction from 2 threads (with the cores' contention) |")
print("|---|---|---|---|---|---|---|---|---|")
for mesh in dict.fromkeys(r[0] for r in rows):
    one, two, whole, draco = by[(mesh, "quadzip -q14")], by[(mesh, "quadzip -q14 parts t2")], by[(mesh, "quadzip -q14 whole")], by.get((mesh, "draco -cl 7"))
    timed = by[(mesh, "quadzip -q14 serial t1")]
    quads = int(one[2])
    d1, d2, e1, e2 = float(one[7]), float(two[7]), float(one[5]), float(two[5])
    # Measured (bench_scale's "serial t1" row): the time before any part decodes and after the
    # last, and the longest part, as shares of that one-thread decode in parts.
    total = float(timed[7])
    s, share = min(1.0, float(timed[5]) / total), min(1.0, float(timed[6]) / total)
    p = max(1, round((1 - s) / share)) if 0 < share < 1 else 1
    # On 16 threads the parallel part takes ceil(P / 16) rounds of the longest part.
    t16 = s + min(1.0 - s, -(-p // 16) * share)
    # Amdahl on 2 threads: d2 = d1 (s + (1 - s) / 2), so s = 2 d2 / d1 - 1 (this also counts the
    # two vCPUs slowing each other, which no serial code causes).
    s2 = max(0.0, 2 * d2 / d1 - 1)
    dr = f"{d2 / float(draco[7]):.2f}" if draco else "-"
    print(f"| {mesh} | {int(one[4]) / int(whole[4]):.4f} | {d2 / d1:.2f} | {e2 / e1:.2f} | {dr} | {s:.4f} | {share:.3f} | {1 / t16:.1f} (P = {p}) | {s2:.3f} |")
print("\nThe serial fraction s and the largest part's share w are measured on one thread "
      "(`bench_scale`'s `serial t1` row: `decode_parts()` into a sink that notes when it is told the totals, "
      "before any part decodes, and when each part is handed over; the longest gap between two is the largest part). "
      "The 16-core estimate: the parts taking ceil(P / 16) rounds of the largest, P = (1 - s) / w: "
      "t16 / t1 = s + ceil(P / 16) w. It leaves out what the cores' contention for memory costs: on this machine "
      "the 2-thread decode's own Amdahl fraction (last column) is that plus s. A decode into one mesh also copies "
      "each part into place under a lock while the next parts decode (about 1.5 % of the work at 1M quads), "
      "off the critical path while it is shorter than a round.\n")
print(f"## Whole process: PLY in, PLY out (1M quads, best and median of {runs}, taking turns)\n")
print(f"`gen_quads.py irrtorus 408 408 --jitter 0.2 --shuffle --seed 3` written as binary PLY by our decompress; "
      f"`compress -q 14` ({parts} parts, {bytes_parts} bytes; {bytes_parts / bytes_whole:.4f}x the {bytes_whole} bytes "
      "of `--part-faces 0`) and `decompress` to binary PLY; the outputs are byte-identical for both thread counts.\n")
print("| command | threads | wall ms (best / median) | peak RSS MB | wall 2 threads / 1 (best / median) |")
print("|---|---|---|---|---|")
walls, rss = {}, {}
for cmd, t, wall, peak in proc:
    walls.setdefault((cmd, t), []).append(float(wall))
    rss[(cmd, t)] = max(rss.get((cmd, t), 0), int(peak))
best = {k: min(v) for k, v in walls.items()}
median = {k: sorted(v)[len(v) // 2] for k, v in walls.items()}
names = {"compress": "compress", "decompress": "decompress", "runs": "compress, a PLY in parts order"}
for cmd in ("compress", "decompress", "runs"):
    for t in ("1", "2"):
        k, one = (cmd, t), (cmd, "1")
        ratio = f"{best[k] / best[one]:.2f} / {median[k] / median[one]:.2f}" if t == "2" else ""
        print(f"| {names[cmd]} | {t} | {best[k]:.0f} / {median[k]:.0f} | {rss[k] / 1024:.0f} | {ratio} |")
print(f"\nA PLY in parts order: the mesh compressed by default (in parts) and decompressed, so its faces "
      f"come in compact runs; compress reads and codes it run by run (`tools/quadzip/ply_parts.h`): "
      f"{bytes_runs} bytes at `-q 14`, {bytes_runs / bytes_parts:.4f}x the file above. "
      f"The PLY above is in the conquest order of the mesh coded whole, whose runs are thin rings: "
      f"it is parsed whole.")
PY
if [ -n "$by_hand" ]; then printf '\n%s\n' "$by_hand" >> docs/BENCHMARKS_THREADS.md; fi
echo "wrote docs/BENCHMARKS_THREADS.md"
