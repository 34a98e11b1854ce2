#!/usr/bin/env bash
# Builds bench_delaunay2d and writes docs/BENCHMARKS_DELAUNAY2D.md (method delaunay2d against
# Draco 1.5.5, and time against size up to MAX vertices). Usage: bash bench/run_delaunay2d.sh [MAX]
set -euo pipefail
cd "$(dirname "$0")/.."
max=${1:-1000000}
if ! dpkg -s libdraco-dev >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get install -y -qq libdraco-dev >/dev/null
fi
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DQZ_BUILD_BENCH=ON -DQZ_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target bench_delaunay2d >/dev/null
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')
{
  echo "# Benchmarks: method delaunay2d (format 4)"
  echo
  echo "Made by \`bash bench/run_delaunay2d.sh $max\` on $cpu, $(nproc) cores; timings are noisy on this"
  echo "shared machine (compare ratios within one run)."
  echo
  ./build-bench/bench/bench_delaunay2d "$max"
} > docs/BENCHMARKS_DELAUNAY2D.md
echo "wrote docs/BENCHMARKS_DELAUNAY2D.md"
